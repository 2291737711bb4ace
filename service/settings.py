"""Service settings, from the environment (prefix XRL_), read through a cached `get_settings()`."""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache
from pathlib import Path
from typing import Literal

from pydantic import Field, field_validator
from pydantic_settings import BaseSettings, SettingsConfigDict

from service.schemas.explain import MAX_BATCH_STATES

LOOPBACK = ("127.0.0.1", "localhost", "::1")


@dataclass(frozen=True)
class SampleLimits:
    """The budgets of an image agent's sample observations; the defaults are those of the
    settings XRL_MAX_SAMPLES and XRL_MAX_SAMPLE_BYTES."""

    max_samples: int = 8
    max_sample_bytes: int = 1024 * 1024


@dataclass(frozen=True)
class ModelLimits:
    """The budgets of a network upload; the defaults are those of the settings
    XRL_MAX_MODEL_BYTES, XRL_MAX_MODEL_NODES and XRL_MAX_NETWORK_PARAMETERS."""

    max_bytes: int = 64 * 1024 * 1024
    max_nodes: int = 10_000
    max_parameters: int = 50_000_000
    max_elements: int = 16_000_000
    """XRL_MAX_NETWORK_ELEMENTS: every value of the graph together, for one observation."""


@dataclass(frozen=True)
class RunLimits:
    """What one forward pass of an ONNX model may take; the defaults are those of the settings
    XRL_NETWORK_RUN_TIMEOUT_S and XRL_NETWORK_RUN_ELEMENTS."""

    timeout_s: float = 10.0
    max_elements: int = 64_000_000


def async_storage(uri: str) -> str:
    """The `limits` storage URI `uri` (XRL_RATE_LIMIT_STORAGE) with its scheme's async variant:
    the rate limits are checked on the event loop."""
    return uri if uri.startswith("async+") else "async+" + uri


def default_database_url() -> str:
    return f"sqlite:///{Path('data') / 'xrl.db'}"


class Settings(BaseSettings):
    """Everything the service reads from its environment."""

    model_config = SettingsConfigDict(env_prefix="XRL_", extra="ignore")

    database_url: str = Field(default_factory=default_database_url)
    """SQLAlchemy URL; a SQLite file under data/ by default (WAL mode), PostgreSQL works too."""
    api_keys: str = ""
    """Comma-separated bearer keys, each with every role on every agent (service.keys).
    No key here nor in XRL_API_KEYS_FILE: local mode, 127.0.0.1 only."""
    api_keys_file: str = ""
    """A TOML file of named keys scoped to roles and agents (service.keys), read at start."""
    read_requires_key: bool = False
    """Also require a key for reading and /explain (open by default)."""
    max_body_bytes: int = 16 * 1024 * 1024
    """Requests with a larger body are refused with 413 before they are parsed."""
    max_explain_body_bytes: int = 1024 * 1024
    """The body limit of /explain and /explain/batch, far below the uploads': their bodies
    are parsed on the event loop of a worker that other clients are waiting on."""
    body_idle_timeout_s: float = 10.0
    """A request whose body stops arriving for this long is answered 408 and closed."""
    explain_cache_size: int = 10_000
    """Answers of /explain kept per worker for discrete agents (0: none). Each is keyed by the
    agent, version and memory stamp as well as the request, so a change is never hidden."""
    max_batch_states: int = Field(default=MAX_BATCH_STATES, ge=1, le=MAX_BATCH_STATES)
    """Most states one /explain/batch call may ask about (at most the schema's 10,000)."""
    max_batch_observation_bytes: int = 64 * 1024 * 1024
    """Most bytes the observations of one /explain/batch call take decoded (states x numbers
    per observation x 8): a batch of small PNGs cannot take a worker's memory."""
    max_batch_answer_bytes: int = 32 * 1024 * 1024
    """Most bytes one /explain/batch answer may take, as estimated before it is computed from
    its states and compared actions: a small request cannot ask for a huge answer."""
    max_answer_bytes_in_flight: int = 256 * 1024 * 1024
    """Bytes of /explain/batch answers a worker may be computing or sending at once (as
    estimated before each is computed); past it a batch gets 503 with Retry-After."""
    send_timeout_s: float = Field(default=60.0, gt=0)
    """A connection whose client takes nothing of a response for this long (its buffers full)
    is aborted, and the answer's memory freed."""
    explain_cache_bytes: int = 64 * 1024 * 1024
    """Bytes of made answers (and their keys) kept per worker, beside XRL_EXPLAIN_CACHE_SIZE."""
    network_batch_size: int = Field(default=32, ge=1)
    """Most /explain questions about a Q-network that, waiting together in a worker, share one
    forward pass (service.batching); 1 answers each alone (bit-for-bit the same answers)."""
    max_network_parameters: int = ModelLimits.max_parameters
    """Largest Q-network (in parameters) a version may declare or an ONNX model may hold."""
    max_model_bytes: int = ModelLimits.max_bytes
    """Largest ONNX file a network version may upload. The network upload's body may be this
    plus XRL_MAX_BODY_BYTES (room for its form fields), whatever XRL_MAX_BODY_BYTES is."""
    max_model_nodes: int = ModelLimits.max_nodes
    """Most operator nodes (subgraphs' included) an uploaded ONNX graph may have."""
    max_samples: int = Field(default=SampleLimits.max_samples, ge=0, le=64)
    """Most sample observations an image agent's registration may carry (at most the
    schema's 64)."""
    max_sample_bytes: int = Field(default=SampleLimits.max_sample_bytes, ge=1)
    """Largest sample observation, as its PNG file's bytes (decoded it is the agent's
    observation shape, already bounded)."""
    network_runtime: Literal["onnx", "torch"] = "onnx"
    """What Q-networks compute on: ONNX Runtime; "torch" serves the known architectures with
    torch, only as the benchmark's same-run baseline."""
    auto_migrate: bool = False
    """Upgrade the database to the newest schema at start-up (the demo does)."""
    rate_limit_per_minute: float = 0.0
    """Requests a minute per API key (or address without one); 0 turns the limit off."""
    rate_limit_storage: str = ""
    """Where the rate limits' counters (and failed authentications') are kept: a `limits`
    storage URI that a fleet of servers shares, e.g. `redis://redis:6379` (memcached://,
    mongodb://, memory:// and the others `limits` knows work too, with their client installed);
    empty: a table that the workers of one `xrl serve` share (XRL_RATE_LIMIT_DIR)."""
    rate_limit_dir: str = ""
    """Folder of the rate-limit table that the workers of `xrl serve --workers N` share (a
    file `xrl-ratelimit-*`, made at start and removed at stop); empty: the system's temporary
    folder (TMPDIR)."""
    live_dir: str = ""
    """Folder of the latest answer per agent, shared by the workers (service.live); empty:
    `live/` next to a SQLite database file, else `data/live`."""
    live_writes_per_second: float = 10.0
    """Most writes a second of one agent's latest answer, per worker; the last of a burst is
    always written."""
    auth_failures_per_minute: float = Field(default=60.0, gt=0)
    """Requests with a missing or wrong API key an address may make a minute (bursts of a
    tenth of it) before it gets 429 on any request that needs a key: no key guessing."""
    forwarded_allow_ips: str = ""
    """Comma-separated addresses of reverse proxies whose X-Forwarded-For is believed (the
    client address that rate limits and logs use); empty believes none."""
    max_connections: int = Field(default=1000, ge=1)
    """Open connections per worker; more are answered 503 and closed at once (uvicorn's
    limit_concurrency, and a cap at accept): a flood cannot use up the file descriptors."""
    max_connections_per_address: int = Field(default=256, ge=0)
    """Open connections per worker from one client address (0: no cap); behind a reverse
    proxy every connection comes from its address: set 0 and let the proxy cap them."""
    header_timeout_s: float = Field(default=10.0, gt=0)
    """A connection whose request line and headers have not all arrived this long after it
    opened (or after its last response) is closed: slow-header clients cannot pile up."""
    http_protocol: Literal["httptools", "h11"] = "httptools"
    """uvicorn's HTTP/1.1 parser under the connection limits (service.runtime.protocol):
    httptools (C), or h11 (pure Python, about half as fast; bench/http_load.py compares)."""
    keep_alive_timeout_s: float = Field(default=5.0, gt=0)
    """An idle keep-alive connection is closed after this long (uvicorn's timeout_keep_alive)."""
    log_format: str = "text"
    """`xrl serve`'s logs: "text", or "json" (one object a line, with request ids)."""
    access_log: bool = True
    """A log line per request (method, path, status, server time, request id), written by a
    thread of its own, off the event loop."""
    max_statements_per_episode: int = Field(default=10_000, ge=1)
    """Most statements one episode of an agent may hold: steps run below it (each recorded
    once), and as many without a step (counted as they are committed); past it, a 422."""
    max_statements_per_key_per_minute: int = Field(default=10_000, ge=1)
    """Most statements one API key may record a minute (sliding window; 429 with Retry-After
    past it): the rows a key can add are bounded, whatever its episode ids."""
    statement_ttl_s: float = Field(default=7 * 24 * 3600, gt=0)
    """How long a statement /explain made for an `episode_id` waits for that episode; after
    that it counts as unresolved (never as a failure)."""
    statement_expiry_interval_s: float = Field(default=600.0, ge=0)
    """How often each worker folds the expired statements into their versions' unresolved
    counts and deletes their rows (0: never; `xrl db expire-statements` does it on demand)."""

    # --- ONNX models: what an upload's graph and a forward pass may take (issue 24) ---
    max_network_elements: int = Field(default=ModelLimits.max_elements, ge=1)
    """Most elements (numbers) an uploaded ONNX graph's values may have together for one
    observation, as its shapes are inferred at upload: the memory one observation costs."""
    network_run_timeout_s: float = Field(default=RunLimits.timeout_s, gt=0)
    """A forward pass of a Q-network that takes longer is stopped (ONNX Runtime's
    RunOptions.terminate, set by a watchdog) and its request answered 422."""
    network_run_elements: int = Field(default=RunLimits.max_elements, ge=1)
    """Most elements one forward pass may hold: a batch of observations is computed in chunks
    of as many rows as fit (at least one), so a large batch's memory stays bounded."""

    @property
    def run_limits(self) -> RunLimits:
        return RunLimits(self.network_run_timeout_s, self.network_run_elements)

    # What a web page or a slow client could send (service.runtime.sameorigin, protocol).
    allowed_hosts: str = ""
    """Comma-separated host names the Host header may name besides localhost, 127.0.0.1, ::1
    and the address the server was reached at (`*`: any). Empty: in local mode only those,
    so a web page cannot reach the server through a DNS name rebound to 127.0.0.1; with API
    keys any host (the keys guard the writes), unless names are set here."""
    allowed_origins: str = ""
    """Comma-separated origins (`https://robots.example:8443`) besides the server's own whose
    web pages may send POST, PUT, PATCH and DELETE; any other `Origin`, or
    `Sec-Fetch-Site: cross-site`, is refused with 403. Robots send no Origin and are not
    affected."""
    body_timeout_s: float = Field(default=60.0, gt=0)
    """A request's whole body must arrive within this many seconds of its headers, however
    steadily it trickles in; else 408 and the connection is closed."""

    @property
    def host_names(self) -> frozenset[str] | None:
        """The names the Host header may carry besides the loopback ones; None: any."""
        names = frozenset(h.strip().lower() for h in self.allowed_hosts.split(",") if h.strip())
        if "*" in names or (not names and not self.local_mode):
            return None
        return names

    @property
    def origins(self) -> frozenset[str]:
        return frozenset(o.strip().lower().rstrip("/") for o in self.allowed_origins.split(",")
                         if o.strip())

    @field_validator("rate_limit_storage")
    @classmethod
    def _known_storage(cls, uri: str) -> str:
        from limits.storage import SCHEMES

        if uri and async_storage(uri).partition("://")[0] not in SCHEMES:
            known = sorted(s.removeprefix("async+") for s in SCHEMES if s.startswith("async+"))
            raise ValueError(f"unknown rate limit storage {uri.partition('://')[0]!r}; one of "
                             f"{', '.join(known)}")
        return uri

    @field_validator("network_runtime")
    @classmethod
    def _runtime_installed(cls, runtime: str) -> str:
        from xrl_core.extras import MissingExtra, require

        if runtime == "torch":
            try:
                require("the torch runtime", "torch", "safetensors")
            except MissingExtra as e:
                raise ValueError(str(e)) from None
        return runtime

    @property
    def local_mode(self) -> bool:
        """No key configured: the app's KeyRing (service.keys) is empty."""
        return not any(k.strip() for k in self.api_keys.split(",")) and not self.api_keys_file

    @property
    def sample_limits(self) -> SampleLimits:
        return SampleLimits(self.max_samples, self.max_sample_bytes)

    @property
    def model_limits(self) -> ModelLimits:
        return ModelLimits(self.max_model_bytes, self.max_model_nodes,
                           self.max_network_parameters, self.max_network_elements)


@lru_cache
def get_settings() -> Settings:
    return Settings()
