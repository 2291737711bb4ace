"""The latest explanation asked about each agent, shared by every worker through small files.

`xrl serve` runs several worker processes, and a robot's /explain may reach any of them while
a person watches `/agents/{name}/live` through another, and the service may restart between
the two. So each worker writes the latest answer per agent to a file of its own name in one
folder (`Settings.live_dir`), atomically (a temporary file, then `os.replace`), at most
`per_second` times a second per agent: a burst of asks costs one write now and one of the
burst's last answer once the interval has passed, so the board always ends on the latest.
Readers tag what they read by its checksum, so a browser asks "changed?" cheaply.

A robot asking through /explain/batch asks its states in order, so the latest question is the
batch's last: the board notes what makes that one answer's /explain body (the batch's answer
is a value: its last row, worded and encoded only when the writer writes it).
"""

from __future__ import annotations

import math
import os
import re
import threading
import time
import zlib
from collections.abc import Callable
from datetime import UTC, datetime
from pathlib import Path

from service.schemas import NAME_PATTERN

_NAME = re.compile(NAME_PATTERN)
IDLE_S = 2.0
"""A writer thread with nothing to write for this long ends."""
Content = bytes | Callable[[], bytes]
"""An answer's body, or what makes it when it is written."""


def live_folder(database_url: str, live_dir: str = "") -> Path:
    """`live_dir` if set; else `live/` next to a SQLite database file; else `data/live`."""
    if live_dir:
        return Path(live_dir)
    prefix = "sqlite:///"
    if database_url.startswith(prefix) and len(database_url) > len(prefix):
        return Path(database_url[len(prefix):].split("?")[0]).parent / "live"
    return Path("data") / "live"


class LiveBoard:
    """Writes the latest /explain answer of each agent; reads it back for the live view.

    `record` runs on the event loop and only notes the answer (about a microsecond); a
    writer thread of the worker writes the files, since one write can take milliseconds on
    a busy disk, and an explanation must not wait for the live view.
    """

    def __init__(self, folder: Path, per_second: float = 10.0, parents: bool = True) -> None:
        """`parents=False`: `folder` sits in a folder that must already be there (the SQLite
        database's): if it has gone (a lost volume), it is not made again, so the database
        file is not recreated empty in it either."""
        self.folder = folder
        self.parents = parents
        self.interval = 1.0 / per_second if per_second > 0 else 0.0
        self._lock = threading.Condition()
        self._latest: dict[str, tuple[Content, float]] = {}
        self._due: dict[str, float] = {}
        self._last: dict[str, float] = {}
        self._writer: threading.Thread | None = None
        self._made = False
        self.writes = 0

    def record(self, agent: str, content: Content) -> None:
        """Note an answer just given (or what makes it); the writer writes it, or a later
        one, soon."""
        with self._lock:
            self._latest[agent] = (content, time.time())
            if agent not in self._due:
                self._due[agent] = max(time.monotonic(),
                                       self._last.get(agent, -math.inf) + self.interval)
                if self._writer is None:
                    self._writer = threading.Thread(target=self._run, name="xrl-live",
                                                    daemon=True)
                    self._writer.start()
                self._lock.notify()

    def flush(self, timeout: float = 5.0) -> bool:
        """Wait until every noted answer is written (tests; shutdown)."""
        deadline = time.monotonic() + timeout
        with self._lock:
            while self._due or self._busy:
                left = deadline - time.monotonic()
                if left <= 0:
                    return False
                self._lock.wait(min(left, 0.01))
        return True

    _busy = False

    def _run(self) -> None:
        while True:
            with self._lock:
                if not self._due:
                    self._lock.wait(IDLE_S)
                    if not self._due:  # idle: the next record starts another writer
                        self._writer = None
                        return
                    continue
                agent, due = min(self._due.items(), key=lambda x: x[1])
                delay = due - time.monotonic()
                if delay > 0:
                    self._lock.wait(delay)
                    continue
                del self._due[agent]
                content, asked = self._latest.pop(agent)
                self._last[agent] = time.monotonic()
                self._busy = True
            try:
                self._write(agent, content, asked)
            finally:
                with self._lock:
                    self._busy = False
                    self._lock.notify_all()

    def _write(self, agent: str, content: Content, asked: float) -> None:
        if not _NAME.match(agent):
            return
        try:
            if callable(content):
                content = content()
            if not self._made:
                self.folder.mkdir(parents=self.parents, exist_ok=True)
                self._made = True
            stamp = datetime.fromtimestamp(asked, UTC).isoformat().encode()
            path = self.folder / f"{agent}.json"
            tmp = self.folder / f".{agent}.{os.getpid()}.tmp"
            tmp.write_bytes(b'{"agent": "' + agent.encode() + b'", "asked_at": "' + stamp
                            + b'", "answer": ' + content + b"}")
            os.replace(tmp, path)
            self.writes += 1
        except (OSError, ValueError, KeyError):
            pass  # the live view is a convenience: never fail an explanation because of it

    def latest(self, agent: str) -> tuple[str, bytes] | None:
        """(an ETag, the body) of the agent's latest answer, or None before the first."""
        if not _NAME.match(agent):
            return None
        try:
            body = (self.folder / f"{agent}.json").read_bytes()
        except OSError:
            return None
        # From the content: file times are too coarse to tell two quick writes apart.
        return f'"{zlib.crc32(body):08x}{len(body):x}"', body
