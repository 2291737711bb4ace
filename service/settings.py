"""Service settings, from the environment (prefix XRL_), read through a cached `get_settings()`."""

from __future__ import annotations

from functools import lru_cache
from pathlib import Path
from typing import Literal

from pydantic import Field
from pydantic_settings import BaseSettings, SettingsConfigDict

LOOPBACK = ("127.0.0.1", "localhost", "::1")


def default_database_url() -> str:
    return f"sqlite:///{Path('data') / 'xrl.db'}"


class Settings(BaseSettings):
    """Everything the service reads from its environment."""

    model_config = SettingsConfigDict(env_prefix="XRL_", extra="ignore")

    database_url: str = Field(default_factory=default_database_url)
    """SQLAlchemy URL; a SQLite file under data/ by default (WAL mode), PostgreSQL works too."""
    api_keys: str = ""
    """Comma-separated bearer keys for write endpoints. Empty: local mode, 127.0.0.1 only."""
    read_requires_key: bool = False
    """Also require a key for reading and /explain (open by default)."""
    max_body_bytes: int = 16 * 1024 * 1024
    """Requests with a larger body are refused with 413 before they are parsed."""
    body_idle_timeout_s: float = 10.0
    """A request whose body stops arriving for this long is answered 408 and closed."""
    explain_cache_size: int = 10_000
    """Answers of /explain kept per worker for discrete agents (0: none). Each is keyed by the
    agent, version and memory stamp as well as the request, so a change is never hidden."""
    max_batch_states: int = 100_000
    """Most states one /explain/batch call may ask about."""
    network_batch_size: int = Field(default=32, ge=1)
    """Most /explain questions about a Q-network that, waiting together in a worker, share one
    forward pass (service.batching); 1 answers each alone (bit-for-bit the same answers)."""
    max_network_parameters: int = 50_000_000
    """Largest Q-network (in parameters) a version may declare or an ONNX model may hold."""
    max_model_bytes: int = 64 * 1024 * 1024
    """Largest ONNX file a network version may upload."""
    max_model_nodes: int = 10_000
    """Most operator nodes (subgraphs' included) an uploaded ONNX graph may have."""
    network_runtime: Literal["onnx", "torch"] = "onnx"
    """What Q-networks compute on: ONNX Runtime; "torch" serves the known architectures with
    torch, only as the benchmark's same-run baseline."""
    auto_migrate: bool = False
    """Upgrade the database to the newest schema at start-up (the demo does)."""
    rate_limit_per_minute: float = 0.0
    """Requests a minute per API key (or address without one); 0 turns the limit off."""
    log_format: str = "text"
    """`xrl serve`'s logs: "text", or "json" (one object a line, with request ids)."""
    access_log: bool = True
    """A log line per request (method, path, status, server time, request id), written by a
    thread of its own, off the event loop."""

    @property
    def keys(self) -> tuple[str, ...]:
        return tuple(k.strip() for k in self.api_keys.split(",") if k.strip())

    @property
    def local_mode(self) -> bool:
        return not self.keys


@lru_cache
def get_settings() -> Settings:
    return Settings()
