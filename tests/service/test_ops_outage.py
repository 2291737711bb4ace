"""The database unreachable: a clear 503 with Retry-After, and recovery on its own."""

from __future__ import annotations

import os
import shutil
import socket
import threading
from pathlib import Path

import pytest
from dbkit import empty_database
from fastapi.testclient import TestClient
from sqlalchemy.engine import make_url

from service import db
from service.app import create_app
from service.demo import ensure_demo_agents
from service.settings import Settings


class Proxy:
    """A TCP proxy to the database that can be cut and restored, like a network outage."""

    def __init__(self, host: str, port: int):
        self.target = (host, port)
        self.listener = socket.create_server(("127.0.0.1", 0))
        self.port = self.listener.getsockname()[1]
        self.up = True
        self.conns: list[socket.socket] = []
        threading.Thread(target=self._accept, daemon=True).start()

    def _accept(self) -> None:
        while True:
            try:
                client, _ = self.listener.accept()
            except OSError:
                return
            if not self.up:
                client.close()
                continue
            upstream = socket.create_connection(self.target)
            self.conns += [client, upstream]
            for a, b in ((client, upstream), (upstream, client)):
                threading.Thread(target=self._pipe, args=(a, b), daemon=True).start()

    @staticmethod
    def _pipe(src: socket.socket, dst: socket.socket) -> None:
        try:
            while data := src.recv(65536):
                dst.sendall(data)
        except OSError:
            pass
        finally:
            for s in (src, dst):
                try:
                    s.shutdown(socket.SHUT_RDWR)
                except OSError:
                    pass

    def cut(self) -> None:
        self.up = False
        for c in self.conns:
            try:
                c.shutdown(socket.SHUT_RDWR)
            except OSError:
                pass
        self.conns = []

    def restore(self) -> None:
        self.up = True


@pytest.fixture
def outage(tmp_path: Path):
    """(database URL for the app, cut(), restore()) on SQLite or through a PostgreSQL proxy."""
    if os.environ.get("XRL_TEST_DATABASE_URL", "").startswith("postgresql"):
        url = empty_database(tmp_path)
        u = make_url(url)
        proxy = Proxy(u.host or "127.0.0.1", u.port or 5432)
        yield (u.set(host="127.0.0.1", port=proxy.port).render_as_string(hide_password=False),
               proxy.cut, proxy.restore)
        proxy.listener.close()
        return
    folder = tmp_path / "db"
    url = f"sqlite:///{folder / 'xrl.db'}"
    db.upgrade(url)
    # SQLite cannot open a file whose folder has gone: the same symptom as a lost volume.
    yield (url, lambda: shutil.move(folder, tmp_path / "away"),
           lambda: shutil.move(tmp_path / "away", folder))


def test_unreachable_database_gives_503_with_retry_after_then_recovers(outage):
    url, cut, restore = outage
    app = create_app(Settings(database_url=url))
    with TestClient(app, raise_server_exceptions=False) as client:
        with app.state.sessions() as session:
            ensure_demo_agents(session)
        body = {"agent": "navigation-deterministic", "state": 0}
        assert client.post("/explain", json=body).status_code == 200
        cut()
        for request in (lambda: client.get("/v1/agents"),
                        lambda: client.post("/explain", json={**body, "state": 1}),
                        lambda: client.get("/readyz")):
            r = request()
            assert r.status_code == 503, r.text
            assert "database" in r.json()["detail"]
        assert int(client.get("/v1/agents").headers["retry-after"]) >= 1
        assert client.get("/healthz").status_code == 200  # alive, just not ready
        restore()
        assert client.get("/readyz").status_code == 200
        assert client.get("/v1/agents").status_code == 200
        assert client.post("/explain", json=body).status_code == 200
