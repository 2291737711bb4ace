"""Prometheus metrics, request ids and structured JSON logs.

Metrics are process-wide. With several workers, `xrl serve` points PROMETHEUS_MULTIPROC_DIR
at a fresh folder before they start, and `/metrics` then sums every worker's values.
"""

from __future__ import annotations

import atexit
import contextvars
import functools
import logging
import logging.handlers
import os
import queue
import re
import sys
import time
import uuid
from typing import Any

from prometheus_client import (
    CONTENT_TYPE_LATEST,
    CollectorRegistry,
    Counter,
    Gauge,
    Histogram,
    generate_latest,
    multiprocess,
)
from pythonjsonlogger.json import JsonFormatter as LibraryJsonFormatter
from starlette.types import ASGIApp, Message, Receive, Scope, Send

_VALID_ID = re.compile(r"^[A-Za-z0-9._:-]{1,128}$")
request_id: contextvars.ContextVar[str] = contextvars.ContextVar("request_id", default="-")

_LATENCY_BUCKETS = (0.0005, 0.001, 0.0025, 0.005, 0.01, 0.025, 0.05, 0.1, 0.25, 0.5, 1.0,
                    2.5, 5.0, 10.0)
REQUESTS = Counter("xrl_http_requests", "HTTP requests by route and status.",
                   ["method", "route", "status"])
REQUEST_SECONDS = Histogram("xrl_http_request_duration_seconds",
                            "Server time per HTTP request, by route.", ["method", "route"],
                            buckets=_LATENCY_BUCKETS)
EXPLAIN_SECONDS = Histogram("xrl_explain_duration_seconds",
                            "Time to compute explanations, by the method the sentences used.",
                            ["method"], buckets=_LATENCY_BUCKETS)
CACHE = Counter("xrl_agent_cache", "Loaded-agent cache lookups.", ["result"])
ANSWERS = Counter("xrl_explain_answer_cache", "/explain answers found already made, or not.",
                  ["result"])
EPISODES = Counter("xrl_episodes_ingested", "Episodes reported, by outcome.", ["status"])
# Calibration: statements recorded and resolved; each method's error, per agent.
STATEMENTS = Counter("xrl_calibration_statements", "Statements /explain made for named "
                     "episodes, recorded and resolved.", ["status"])
CALIBRATION_ECE = Gauge("xrl_calibration_ece", "Expected calibration error of each method's "
                        "stated probabilities against reported outcomes, as last read.",
                        ["agent", "version", "method", "source"], multiprocess_mode="mostrecent")
CALIBRATION_BRIER = Gauge("xrl_calibration_brier", "Brier score of each method's stated "
                          "probabilities against reported outcomes, as last read.",
                          ["agent", "version", "method", "source"],
                          multiprocess_mode="mostrecent")
CONNECTIONS_REFUSED = Counter("xrl_connections_refused",
                              "Connections closed by the limits of service.runtime.protocol.",
                              ["reason"])
NETWORK_BATCH = Histogram("xrl_explain_network_batch_size",
                          "/explain questions about a Q-network answered by one forward pass.",
                          buckets=(1, 2, 4, 8, 16, 32, 64))


def metrics_body() -> tuple[bytes, str]:
    """The Prometheus exposition of this process, or of all workers in multiprocess mode."""
    if os.environ.get("PROMETHEUS_MULTIPROC_DIR"):
        registry = CollectorRegistry()
        multiprocess.MultiProcessCollector(registry)
        return generate_latest(registry), CONTENT_TYPE_LATEST
    return generate_latest(), CONTENT_TYPE_LATEST


_METHODS = frozenset({"GET", "HEAD", "POST", "PUT", "PATCH", "DELETE", "OPTIONS"})


@functools.lru_cache(maxsize=1024)
def child(metric: Any, *labels: str) -> Any:
    """`metric.labels(*labels)`, kept: `labels()` looks the child up under a lock every time,
    a good part of a cached answer's cost. Label values are routes, statuses and method
    names, a few dozen in all."""
    return metric.labels(*labels)


_RECORD_FIELDS = ("method", "path", "route", "status", "duration_ms", "client")


class JsonFormatter(LibraryJsonFormatter):
    """One JSON object per line (python-json-logger's formatter, the standard library's json:
    every control and non-ASCII character escaped), with the request id of the request being
    served and, for the access log, the request's fields."""

    def add_fields(self, log_data: dict[str, Any], record: logging.LogRecord,
                   message_dict: dict[str, Any]) -> None:
        log_data["ts"] = (time.strftime("%Y-%m-%dT%H:%M:%S", time.gmtime(record.created))
                          + f".{int(record.msecs):03d}Z")
        log_data["level"] = record.levelname.lower()
        log_data["logger"] = record.name
        log_data["msg"] = record.message
        log_data["request_id"] = getattr(record, "request_id", None) or request_id.get()
        log_data["pid"] = record.process or _ids.pid  # which worker process
        fields = record.__dict__
        for key in _RECORD_FIELDS:
            if key in fields:
                log_data[key] = fields[key]
        if "exc_info" in message_dict:
            log_data["exc"] = message_dict["exc_info"]

    def serialize_log_record(self, log_data: dict[str, Any]) -> str:
        return _masked(super().serialize_log_record(log_data))


_ESCAPES = {c: f"\\x{c:02x}" for c in (*range(0x20), *range(0x7f, 0xa0))}
_ESCAPES.update({0x2028: "\\u2028", 0x2029: "\\u2029", ord("\\"): "\\\\",
                 ord('"'): '\\"'})


def printable(text: str) -> str:
    """`text` with every control character (C0, DEL, C1, the Unicode line and paragraph
    separators) written as an escape, and backslashes and double quotes escaped too: what a
    client sends (a path with `%0a`, ESC or NUL in it, decoded) cannot start a line of its own
    in the text log, move a terminal's cursor, or end the quoted request early."""
    return text.translate(_ESCAPES)


class TextFormatter(logging.Formatter):
    """One line per record; an access-log line says the request in a few words, every part a
    client chose escaped (`printable`). JSON lines need nothing more: json escapes."""

    def __init__(self) -> None:
        super().__init__("%(asctime)s %(levelname)s %(name)s: %(message)s")

    def format(self, record: logging.LogRecord) -> str:
        if record.name == "xrl.access" and hasattr(record, "status"):
            r = record.__dict__
            record.msg = (f'{printable(str(r.get("client") or "-"))} '
                          f'"{printable(str(r["method"]))} {printable(str(r["path"]))}" '
                          f'{r["status"]} {r["duration_ms"]} ms '
                          f'{printable(str(r.get("request_id", "")))}')
            record.args = None
            return super().format(record)
        return _masked(super().format(record))  # no database password reaches a log


class FloodGate(logging.Filter):
    """At most `burst` records of one kind (logger and message template) every `window_s`
    seconds; then one line saying how many were left out. A flood of clients makes a flood
    of identical warnings (asyncio's "Too many open files", uvicorn's "Invalid HTTP
    request"), which would fill the disk and stall the writer. The access log is left whole:
    one line a request, bounded by the requests a worker can answer."""

    def __init__(self, burst: int = 20, window_s: float = 10.0):
        super().__init__()
        self.burst, self.window_s = burst, window_s
        self._seen: dict[tuple[str, str], list[float]] = {}  # kind -> [window start, count]

    def filter(self, record: logging.LogRecord) -> bool:
        if record.name == "xrl.access":
            return True
        kind = (record.name, str(record.msg)[:200])
        now = record.created
        seen = self._seen.get(kind)
        if seen is None or now - seen[0] >= self.window_s:
            left_out = int(seen[1]) - self.burst if seen is not None else 0
            if len(self._seen) >= 1000:
                self._seen.clear()
            self._seen[kind] = [now, 1]
            if left_out > 0:
                record.msg = f"{record.msg} [{left_out} more like it in {self.window_s:g} s " \
                             "left out of the log]"
            return True
        seen[1] += 1
        return seen[1] <= self.burst


def _masked(line: str) -> str:
    from service.db import mask_passwords

    return mask_passwords(line) if "@" in line or "password" in line.lower() else line


class _Ids:
    """This process's id and its request ids: a random prefix and a counter, made without a
    system call per request (uuid4 reads the kernel's random source each time; on the
    sandboxed hosts we run on a system call costs about 10 us)."""

    def __init__(self) -> None:
        self.reset()
        os.register_at_fork(after_in_child=self.reset)

    def reset(self) -> None:
        self.pid = os.getpid()
        self.prefix = uuid.uuid4().hex[:16]
        self.count = 0

    def next(self) -> str:
        self.count += 1
        return f"{self.prefix}{self.count:016x}"


_ids = _Ids()


class _Enqueue(logging.handlers.QueueHandler):
    """Hands records to the listener's thread as they are, with the request id of the request
    being served: formatting and writing happen there, not on the event loop (the standard
    QueueHandler formats in `prepare`, on the caller's thread)."""

    def prepare(self, record: logging.LogRecord) -> logging.LogRecord:
        if not hasattr(record, "request_id"):
            record.request_id = request_id.get()
        return record


class _Stderr(logging.StreamHandler):
    """Writes to whatever sys.stderr is when it writes (a test runner swaps it), as the
    standard library's own last-resort handler does; a stderr closed or gone is ignored."""

    def __init__(self) -> None:
        super().__init__()

    @property
    def stream(self) -> Any:
        return sys.stderr

    @stream.setter
    def stream(self, _value: Any) -> None:
        pass

    def handleError(self, record: logging.LogRecord) -> None:
        pass  # nothing left to tell


class _Listener(logging.handlers.QueueListener):
    """The standard QueueListener, looking at its queue every `interval` seconds rather than
    waiting on it (its documented `dequeue` hook): a record put on a queue a thread waits on
    wakes that thread, which then takes the interpreter from the event loop for every
    request (a tight loop of /healthz measured 0.8-1.0 ms a request slower that way, in
    process on this project's 2-core host); looked at, the records of a burst are written
    together, between requests."""

    interval = 0.05

    def __init__(self, records: queue.SimpleQueue[logging.LogRecord],
                 handler: logging.Handler):
        super().__init__(records, handler)
        self.records = records

    def dequeue(self, block: bool) -> logging.LogRecord:
        while True:
            try:
                return self.records.get_nowait()
            except queue.Empty:
                if not block:
                    raise
                time.sleep(self.interval)


_listener: _Listener | None = None


def _stop_listener() -> None:
    """Stop the listener, once it wrote what is still queued."""
    global _listener
    if _listener is not None:
        _listener.stop()
        _listener = None


atexit.register(_stop_listener)  # what is still queued is written before the process ends


def configure_logging(fmt: str = "json", level: str = "info", access_log: bool = True) -> None:
    """Send the service's, uvicorn's and SQLAlchemy's logs through one handler: JSON lines with
    request ids, or text, formatted and written by the standard library's QueueListener on a
    thread of its own (a QueueHandler puts each record on its queue). Every worker process
    calls it (service.runtime.serving): a spawned process starts with no logging set up.

    The access log is ours (one line per request from `RequestContext`, with its request id),
    in both formats; uvicorn's is off. `access_log=False` (XRL_ACCESS_LOG) leaves it out.
    Records leave out what no line shows (the caller's frame, thread and process names), as
    the logging HOWTO's "Optimization" section describes; the pid is this process's."""
    global _listener
    _stop_listener()
    logging._srcfile = None  # no frame walk per record
    logging.logThreads = False
    logging.logProcesses = False
    logging.logMultiprocessing = False
    records: queue.SimpleQueue[logging.LogRecord] = queue.SimpleQueue()
    out = _Stderr()
    out.setFormatter(JsonFormatter() if fmt == "json" else TextFormatter())
    _listener = _Listener(records, out)
    _listener.start()
    root = logging.getLogger()
    enqueue = _Enqueue(records)
    enqueue.addFilter(FloodGate())
    root.handlers = [enqueue]
    root.setLevel(level.upper())
    for name in ("uvicorn", "uvicorn.error", "uvicorn.access"):
        logging.getLogger(name).handlers = []
        logging.getLogger(name).propagate = True
    logging.getLogger("uvicorn.access").disabled = True
    logging.getLogger("xrl.access").disabled = not access_log


access_log = logging.getLogger("xrl.access")


class RequestContext:
    """A request id on every request and response, a metric and a JSON access-log line each.

    A client's own `X-Request-ID` is kept when it is a sane token (so ids can follow a request
    through a robot's logs and ours); otherwise a new one is made.
    """

    def __init__(self, app: ASGIApp):
        self.app = app

    async def __call__(self, scope: Scope, receive: Receive, send: Send) -> None:
        if scope["type"] != "http":
            await self.app(scope, receive, send)
            return
        rid = ""
        for name, value in scope["headers"]:
            if name == b"x-request-id":
                candidate = value.decode("latin-1")
                if _VALID_ID.match(candidate):
                    rid = candidate
                break
        rid = rid or _ids.next()
        token = request_id.set(rid)
        start = time.perf_counter()
        status = 500

        async def send_with_id(message: Message) -> None:
            nonlocal status
            if message["type"] == "http.response.start":
                status = message["status"]
                headers = list(message.get("headers", []))
                headers.append((b"x-request-id", rid.encode()))
                message = {**message, "headers": headers}
            await send(message)

        try:
            await self.app(scope, receive, send_with_id)
        finally:
            elapsed = time.perf_counter() - start
            route = scope.get("route")
            template = getattr(route, "path", None) or "unmatched"
            method = scope["method"]
            label = method if method in _METHODS else "OTHER"  # clients may send any token
            child(REQUESTS, label, template, str(status)).inc()
            child(REQUEST_SECONDS, label, template).observe(elapsed)
            client = scope.get("client")
            access_log.info("request", extra={
                "request_id": rid, "method": method, "path": scope["path"], "route": template,
                "status": status, "duration_ms": round(elapsed * 1000, 3),
                "client": client[0] if client else None})
            request_id.reset(token)
