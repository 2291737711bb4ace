"""Rate limiting per key: 429 with Retry-After, callers apart, health checks never limited;
one table of counters for all the processes that open it, which no dead process can block."""

from __future__ import annotations

import asyncio
import os
import subprocess
import sys
import textwrap
import time

import pytest
from fastapi.testclient import TestClient

from service.app import create_app
from service.runtime.ratelimit import Limiter, SharedFileStorage, make_storage, per_minute_item


@pytest.fixture(params=["memory", "shared file"])
def storage(request, tmp_path):
    if request.param == "memory":
        return make_storage("memory://")
    path = SharedFileStorage.make_file(slots=64)
    request.addfinalizer(lambda: os.unlink(path))
    return SharedFileStorage(f"xrl-file://{path}")


def test_a_minute_allowance_comes_in_bursts_of_a_sixth(storage):
    limiter, item = Limiter(storage), per_minute_item(60)
    assert (item.amount, item.get_expiry()) == (10, 10)

    async def waits(caller: str, n: int) -> list[float]:
        return [await limiter.wait(item, caller, take=True) for _ in range(n)]

    a = asyncio.run(waits("a", 12))
    assert a[:10] == [0.0] * 10 and 0 < a[10] <= 10 and 0 < a[11] <= 10
    assert asyncio.run(waits("b", 1)) == [0.0]  # another caller, its own
    # Fewer than six a minute: one in a longer window, so that the rate holds.
    assert (per_minute_item(2).amount, per_minute_item(2).get_expiry()) == (1, 30)


def test_a_full_table_replaces_the_key_that_expires_first(tmp_path):
    path = SharedFileStorage.make_file(slots=8)
    try:
        table = SharedFileStorage(f"xrl-file://{path}")

        async def fill() -> None:
            for t in range(8):  # eight keys fill the eight slots, key 0 expiring first
                assert await table.incr(f"key {t}", expiry=100 + t) == 1
            assert await table.incr("key 8", expiry=100) == 1  # takes key 0's slot
            assert await table.get("key 0") == 0
            assert [await table.get(f"key {t}") for t in range(1, 9)] == [1] * 8
            assert await table.incr("key 8", expiry=100) == 2

        asyncio.run(fill())
    finally:
        os.unlink(path)


def run_python(code: str, timeout: float = 60) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-c", textwrap.dedent(code)], capture_output=True,
                          text=True, timeout=timeout)


def test_processes_that_open_one_table_share_one_limit(tmp_path):
    path = SharedFileStorage.make_file()
    try:
        # Four processes take from one caller's allowance of 1,000 at once, 600 tries each:
        # the lock loses no update, so exactly 1,000 tries succeed between them.
        start = time.time() + 3  # all four started and imported: they take together
        code = f"""
            import asyncio, time
            from service.runtime.ratelimit import SharedFileStorage
            table = SharedFileStorage("xrl-file://{path}")
            async def tries():
                return sum([await table.acquire_sliding_window_entry("robot", 1000, 10**6)
                            for _ in range(600)])
            time.sleep(max(0.0, {start!r} - time.time()))
            print(asyncio.run(tries()))
        """
        procs = [subprocess.Popen([sys.executable, "-c", textwrap.dedent(code)],
                                  stdout=subprocess.PIPE, text=True) for _ in range(4)]
        taken = [int(p.communicate(timeout=60)[0]) for p in procs]
        assert sum(taken) == 1000, taken
        assert sum(t > 0 for t in taken) >= 2, taken  # they did share the allowance

        # A process killed while it holds the lock does not block the others.
        killed = run_python(f"""
            import os, signal
            from service.runtime.ratelimit import SharedFileStorage
            SharedFileStorage("xrl-file://{path}").locked().__enter__()
            os.kill(os.getpid(), signal.SIGKILL)
        """)
        assert killed.returncode == -9
        after = run_python(f"""
            import asyncio
            from service.runtime.ratelimit import SharedFileStorage
            table = SharedFileStorage("xrl-file://{path}")
            print(asyncio.run(table.acquire_sliding_window_entry("other", 5, 60)))
        """, timeout=20)
        assert after.returncode == 0 and after.stdout.strip() == "True", after.stderr
    finally:
        os.unlink(path)


def test_an_unknown_storage_is_refused_with_the_known_ones():
    from pydantic import ValidationError

    from service.settings import Settings

    with pytest.raises(ValidationError, match="unknown rate limit storage 'foo'; one of .*redis"):
        Settings(rate_limit_storage="foo://x")


def test_callers_over_the_limit_get_429_with_retry_after(settings):
    app = create_app(settings.model_copy(update={"rate_limit_per_minute": 60.0,
                                                 "api_keys": "key-a,key-b"}))
    with TestClient(app) as client:
        a = {"Authorization": "Bearer key-a"}
        b = {"Authorization": "Bearer key-b"}
        codes = [client.get("/v1/agents", headers=a).status_code for _ in range(12)]
        assert codes[:10] == [200] * 10  # a burst of a tenth of a minute's allowance
        assert codes[-1] == 429
        limited = client.get("/v1/agents", headers=a)
        assert limited.status_code == 429
        assert int(limited.headers["retry-after"]) >= 1
        assert "XRL_RATE_LIMIT_PER_MINUTE" in limited.json()["detail"]
        # Another key has its own allowance; health checks are never limited.
        assert client.get("/v1/agents", headers=b).status_code == 200
        assert all(client.get("/healthz").status_code == 200 for _ in range(20))


def test_no_limit_by_default(client):
    assert all(client.get("/v1/agents").status_code == 200 for _ in range(50))


def test_a_key_is_verified_once_per_request(settings, monkeypatch):
    # The rate limit (before routing) and the route's key check (before the body) both need
    # the caller's key: it is hashed and compared with every key once, whoever asks first.
    from service.runtime import ratelimit

    calls = []
    real = ratelimit.verified_key

    def counted(headers, keys):
        calls.append(1)
        return real(headers, keys)

    monkeypatch.setattr(ratelimit, "verified_key", counted)
    for per_minute in (0.0, 600.0):  # the rate limit off, and on
        app = create_app(settings.model_copy(update={"rate_limit_per_minute": per_minute,
                                                     "api_keys": "key-a"}))
        with TestClient(app) as client:
            for headers, status in (({"Authorization": "Bearer key-a"}, 200),
                                    ({"Authorization": "Bearer wrong"}, 401), ({}, 200)):
                calls.clear()
                r = client.get("/v1/agents", headers=headers)
                assert r.status_code == status, r.text
                assert len(calls) == 1, (per_minute, headers, len(calls))
            calls.clear()  # a write refused for its key before its body is read
            r = client.post("/v1/agents", content=b"{not json", headers={
                "Authorization": "Bearer wrong", "Content-Type": "application/json"})
            assert r.status_code == 401 and len(calls) == 1, (r.status_code, len(calls))
