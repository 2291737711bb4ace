"""Rate limiting per key: 429 with Retry-After, callers apart, health checks never limited;
one table of buckets for all the processes that attach it, which no dead process can block."""

from __future__ import annotations

import os
import subprocess
import sys
import textwrap
import time

import pytest
from fastapi.testclient import TestClient

from service.app import create_app
from service.runtime.ratelimit import Buckets


@pytest.fixture(params=["local", "shared file"])
def buckets(request, tmp_path):
    if request.param == "local":
        return Buckets.local(slots=8)
    path = Buckets.make_shared_file(slots=8)
    request.addfinalizer(lambda: os.unlink(path))
    return Buckets.attach(path)


def test_a_bucket_refills_at_the_rate(buckets):
    assert buckets.take("a", rate=1.0, burst=2, now=0.0) == 0.0
    assert buckets.take("a", rate=1.0, burst=2, now=0.0) == 0.0
    assert buckets.take("a", rate=1.0, burst=2, now=0.0) == 1.0  # empty: one second to the next
    assert buckets.take("a", rate=1.0, burst=2, now=0.5) == 0.5
    assert buckets.take("a", rate=1.0, burst=2, now=1.0) == 0.0
    assert buckets.take("b", rate=1.0, burst=2, now=1.0) == 0.0  # another caller, its own


def test_a_full_table_replaces_the_caller_that_waited_longest(buckets):
    assert buckets.slots == 8
    for t in range(8):  # eight callers fill the eight slots, each emptying its bucket
        assert buckets.take(f"caller {t}", rate=1e-9, burst=1, now=float(t)) == 0.0
        assert buckets.take(f"caller {t}", rate=1e-9, burst=1, now=float(t)) > 0
    # A ninth takes the slot of caller 0, the stalest, and starts with a full bucket ...
    assert buckets.take("caller 8", rate=1e-9, burst=1, now=8.0) == 0.0
    assert buckets.take("caller 8", rate=1e-9, burst=1, now=8.0) > 0
    # ... and so does caller 0 when it comes back (replacing caller 1); caller 7 is still kept.
    assert buckets.take("caller 0", rate=1e-9, burst=1, now=9.0) == 0.0
    assert buckets.take("caller 7", rate=1e-9, burst=1, now=9.0) > 0
    assert buckets.take("caller 1", rate=1e-9, burst=1, now=9.0) == 0.0


def run_python(code: str, timeout: float = 60) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-c", textwrap.dedent(code)], capture_output=True,
                          text=True, timeout=timeout)


def test_processes_that_attach_one_table_share_one_limit(tmp_path):
    path = Buckets.make_shared_file()
    try:
        # Four processes take from one caller's bucket of 1,000 at once, 600 tries each: the
        # lock loses no update, so exactly 1,000 tries succeed between them.
        start = time.time() + 3  # all four started and imported: they take together
        code = f"""
            import time
            from service.runtime.ratelimit import Buckets
            b = Buckets.attach({path!r})
            time.sleep(max(0.0, {start!r} - time.time()))
            print(sum(b.take("key:robot", rate=1e-9, burst=1000, now=1.0) == 0.0
                      for _ in range(600)))
        """
        procs = [subprocess.Popen([sys.executable, "-c", textwrap.dedent(code)],
                                  stdout=subprocess.PIPE, text=True) for _ in range(4)]
        taken = [int(p.communicate(timeout=60)[0]) for p in procs]
        assert sum(taken) == 1000, taken
        assert sum(t > 0 for t in taken) >= 2, taken  # they did share the bucket

        # A process killed while it holds the lock does not block the others.
        killed = run_python(f"""
            import os, signal
            from service.runtime.ratelimit import Buckets
            b = Buckets.attach({path!r})
            b.lock.__enter__()
            os.kill(os.getpid(), signal.SIGKILL)
        """)
        assert killed.returncode == -9
        after = run_python(f"""
            from service.runtime.ratelimit import Buckets
            print(Buckets.attach({path!r}).take("key:other", rate=1.0, burst=5, now=2.0))
        """, timeout=20)
        assert after.returncode == 0 and after.stdout.strip() == "0.0", after.stderr
    finally:
        os.unlink(path)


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
