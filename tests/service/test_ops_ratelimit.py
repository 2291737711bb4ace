"""Rate limiting per key: 429 with Retry-After, callers apart, health checks never limited."""

from __future__ import annotations

from fastapi.testclient import TestClient

from service.main import create_app
from service.ratelimit import TokenBucket


def test_token_bucket_refills_at_the_rate():
    bucket = TokenBucket(burst=2, now=0.0)
    assert bucket.take(rate=1.0, burst=2, now=0.0) == 0.0
    assert bucket.take(rate=1.0, burst=2, now=0.0) == 0.0
    assert bucket.take(rate=1.0, burst=2, now=0.0) == 1.0  # empty: one second to the next
    assert bucket.take(rate=1.0, burst=2, now=1.0) == 0.0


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
