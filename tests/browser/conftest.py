"""Fixtures of the browser tests: a real `xrl serve --demo` (two workers) and headless Chromium.

Chromium comes from Debian's packages (`apt-get install chromium`; .ci/run installs it),
driven by Playwright from PyPI with `executable_path`, since `playwright install` cannot
download a browser here. Without that binary the tests are skipped, saying why (under
CI=true they fail: tests/syskit.py).
"""

from __future__ import annotations

import os
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import pytest
from serverkit import ServerProcess
from syskit import need_binary

ROOT = Path(__file__).resolve().parents[2]
CHROMIUM = os.environ.get("XRL_CHROMIUM", "/usr/bin/chromium")
CHROMIUM_ARGS = ["--headless", "--no-sandbox", "--disable-gpu", "--disable-background-networking",
                 "--disable-component-update", "--disable-sync", "--no-first-run"]



class Served:
    """The running service (`xrl serve --demo`, two workers): its URL, and a way to restart
    it on the same data."""

    def __init__(self, folder: Path) -> None:
        self.server = ServerProcess(
            f"sqlite:///{folder / 'xrl.db'}", folder / "server.log", demo=True, workers=2,
            env={"XRL_LIVE_DIR": str(folder / "live"), "XRL_TEST_DATABASE_URL": None})
        self.url = self.server.ready()  # the demo registers and exports its agents first

    def restart(self) -> None:
        """Stop and start again on the same port and data (one worker: a quicker start)."""
        self.server.stop()
        self.server.start(demo=True, workers=1)
        self.server.ready()


@pytest.fixture(scope="module")
def served(tmp_path_factory: pytest.TempPathFactory) -> Iterator[Served]:
    s = Served(tmp_path_factory.mktemp("served"))
    try:
        yield s
    finally:
        s.server.stop()


@pytest.fixture(scope="module")
def browser() -> Iterator[Any]:
    """Chromium for one module: Playwright's sync API holds an event loop on this thread
    while it runs, which other tests' `asyncio.run` must not find."""
    chromium = need_binary(CHROMIUM, apt="chromium")
    from playwright.sync_api import sync_playwright

    with sync_playwright() as p:
        b = p.chromium.launch(executable_path=chromium, args=CHROMIUM_ARGS)
        yield b
        b.close()


@pytest.fixture
def page(browser: Any) -> Iterator[Any]:
    context = browser.new_context(viewport={"width": 1000, "height": 900})
    context.set_default_timeout(30_000)  # a wait, not a timing: generous on a busy machine
    pg = context.new_page()
    errors: list[str] = []
    pg.on("pageerror", lambda e: errors.append(str(e)))
    pg.js_errors = errors
    yield pg
    context.close()
    assert not errors, errors
