"""A real `xrl serve` in a subprocess on a free port, for the tests that talk HTTP to it: the one
way tests start a server (tests/load/loadkit.py and tests/browser/conftest.py build on it)."""

from __future__ import annotations

import os
import socket
import subprocess
import sys
import time
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path

import httpx

ROOT = Path(__file__).resolve().parents[1]


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return int(s.getsockname()[1])


class ServerProcess:
    """`xrl serve` on `database_url` in a subprocess, started at once, its output appended to
    `log`; `ready` waits for /readyz, so a test can do its own slow set-up meanwhile.

    `demo` registers the demo agents first; `keys` are its API keys (none: local mode);
    `env` adds to (or, with None values, removes from) the environment it inherits."""

    def __init__(self, database_url: str, log: Path, *, demo: bool = False, workers: int = 1,
                 keys: str = "", env: dict[str, str | None] | None = None,
                 cwd: Path = ROOT, port: int | None = None):
        self.database_url, self.log, self.cwd = database_url, log, cwd
        self.port = port or free_port()
        self.url = f"http://127.0.0.1:{self.port}"
        self.env = {k: v for k, v in {**os.environ, "XRL_DATABASE_URL": database_url,
                                      "XRL_API_KEYS": keys, **(env or {})}.items()
                    if v is not None}
        self.start(demo, workers)

    def start(self, demo: bool = False, workers: int = 1) -> None:
        with open(self.log, "a") as out:  # the child keeps its own copy of the file
            self.proc = subprocess.Popen(
                [sys.executable, "-m", "service.cli", "serve", "--port", str(self.port),
                 "--workers", str(workers), *(["--demo"] if demo else [])],
                cwd=self.cwd, env=self.env, stdout=out, stderr=subprocess.STDOUT, text=True)

    def output(self) -> str:
        return self.log.read_text()

    def ready(self, timeout_s: float = 240) -> str:
        """The base URL, once /readyz answers 200."""
        deadline = time.monotonic() + timeout_s
        while True:
            if self.proc.poll() is not None:
                raise RuntimeError(f"server exited: {self.output()}")
            try:
                if httpx.get(f"{self.url}/readyz", timeout=1).status_code == 200:
                    return self.url
            except httpx.HTTPError:
                pass
            if time.monotonic() > deadline:
                raise RuntimeError(f"server did not become ready in {timeout_s:.0f} s: "
                                   f"{self.output()}")
            time.sleep(0.1)

    def stop(self, timeout_s: float = 20) -> None:
        self.proc.terminate()
        try:
            self.proc.wait(timeout=timeout_s)
        except subprocess.TimeoutExpired:
            self.proc.kill()
            self.proc.wait()


@contextmanager
def demo_server(database_url: str, log: Path, ready_s: float = 240) -> Iterator[str]:
    """The base URL of a ready `xrl serve --demo` in local mode (no API keys), stopped
    afterwards."""
    server = ServerProcess(database_url, log, demo=True)
    try:
        yield server.ready(ready_s)
    finally:
        server.stop()
