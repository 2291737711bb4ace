"""A real `xrl serve --demo` in a subprocess on a free port, for tests that talk HTTP to it."""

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


class DemoServer:
    """`xrl serve --demo` on `database_url` (local mode: no API keys), started at once, its
    output in `log`; `ready` waits for it, so a test can do its own slow set-up meanwhile."""

    def __init__(self, database_url: str, log: Path):
        port = free_port()
        env = {**os.environ, "XRL_DATABASE_URL": database_url, "XRL_API_KEYS": ""}
        self.url = f"http://127.0.0.1:{port}"
        self.log = log
        with open(log, "w") as out:  # the child keeps its own copy of the file
            self.proc = subprocess.Popen(
                [sys.executable, "-m", "service.cli", "serve", "--demo", "--port", str(port)],
                cwd=ROOT, env=env, stdout=out, stderr=subprocess.STDOUT, text=True)

    def ready(self, timeout_s: float = 240) -> str:
        """The base URL, once /readyz answers 200."""
        deadline = time.monotonic() + timeout_s
        while True:
            if self.proc.poll() is not None:
                raise RuntimeError(f"server exited: {self.log.read_text()}")
            try:
                if httpx.get(f"{self.url}/readyz", timeout=1).status_code == 200:
                    return self.url
            except httpx.HTTPError:
                pass
            if time.monotonic() > deadline:
                raise RuntimeError(f"server did not become ready in {timeout_s:.0f} s: "
                                   f"{self.log.read_text()}")
            time.sleep(0.1)

    def stop(self) -> None:
        self.proc.terminate()
        try:
            self.proc.wait(timeout=10)
        except subprocess.TimeoutExpired:
            self.proc.kill()
            self.proc.wait()


@contextmanager
def demo_server(database_url: str, log: Path, ready_s: float = 240) -> Iterator[str]:
    """The base URL of a ready DemoServer, stopped afterwards."""
    server = DemoServer(database_url, log)
    try:
        yield server.ready(ready_s)
    finally:
        server.stop()
