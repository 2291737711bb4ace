"""Fixtures of the browser tests: a real `xrl serve --demo` (two workers) and headless Chromium.

Chromium comes from Debian's packages (`apt-get install chromium`; .ci/run installs it),
driven by Playwright from PyPI with `executable_path`, since `playwright install` cannot
download a browser here. Without that binary the tests are skipped, saying why.
"""

from __future__ import annotations

import os
import subprocess
import sys
import time
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import httpx
import pytest
from serverkit import free_port

ROOT = Path(__file__).resolve().parents[2]
CHROMIUM = os.environ.get("XRL_CHROMIUM", "/usr/bin/chromium")
CHROMIUM_ARGS = ["--headless", "--no-sandbox", "--disable-gpu", "--disable-background-networking",
                 "--disable-component-update", "--disable-sync", "--no-first-run"]



def start(folder: Path, port: int, workers: int = 2) -> subprocess.Popen[str]:
    env = {**os.environ, "XRL_DATABASE_URL": f"sqlite:///{folder / 'xrl.db'}",
           "XRL_API_KEYS": "", "XRL_LIVE_DIR": str(folder / "live")}
    env.pop("XRL_TEST_DATABASE_URL", None)
    log = open(folder / "server.log", "a")  # noqa: SIM115  (closed when the process ends)
    proc = subprocess.Popen(
        [sys.executable, "-m", "service.cli", "serve", "--demo", "--port", str(port),
         "--workers", str(workers)],
        cwd=ROOT, env=env, stdout=log, stderr=subprocess.STDOUT, text=True)
    log.close()
    base = f"http://127.0.0.1:{port}"
    deadline = time.monotonic() + 240  # the demo registers and exports its agents first
    while True:
        if proc.poll() is not None:
            raise RuntimeError((folder / "server.log").read_text())
        try:
            if httpx.get(f"{base}/readyz", timeout=1).status_code == 200:
                return proc
        except httpx.HTTPError:
            pass
        if time.monotonic() > deadline:
            raise RuntimeError("server did not become ready in 240 s")
        time.sleep(0.1)


def stop(proc: subprocess.Popen[str]) -> None:
    proc.terminate()
    try:
        proc.wait(timeout=20)
    except subprocess.TimeoutExpired:
        proc.kill()
        proc.wait()


class Served:
    """The running service: its URL, and a way to restart it on the same data."""

    def __init__(self, folder: Path) -> None:
        self.folder = folder
        self.port = free_port()
        self.url = f"http://127.0.0.1:{self.port}"
        self.proc = start(folder, self.port)

    def restart(self) -> None:
        """Stop and start again on the same port and data (one worker: a quicker start)."""
        stop(self.proc)
        self.proc = start(self.folder, self.port, workers=1)


@pytest.fixture(scope="module")
def served(tmp_path_factory: pytest.TempPathFactory) -> Iterator[Served]:
    s = Served(tmp_path_factory.mktemp("served"))
    try:
        yield s
    finally:
        stop(s.proc)


@pytest.fixture(scope="module")
def browser() -> Iterator[Any]:
    """Chromium for one module: Playwright's sync API holds an event loop on this thread
    while it runs, which other tests' `asyncio.run` must not find."""
    if not Path(CHROMIUM).exists():
        pytest.skip(f"no Chromium at {CHROMIUM}: apt-get install chromium (see .ci/run)")
    from playwright.sync_api import sync_playwright

    with sync_playwright() as p:
        b = p.chromium.launch(executable_path=CHROMIUM, args=CHROMIUM_ARGS)
        yield b
        b.close()


@pytest.fixture
def page(browser: Any) -> Iterator[Any]:
    context = browser.new_context(viewport={"width": 1000, "height": 900})
    context.set_default_timeout(8000)
    pg = context.new_page()
    errors: list[str] = []
    pg.on("pageerror", lambda e: errors.append(str(e)))
    pg.js_errors = errors
    yield pg
    context.close()
    assert not errors, errors
