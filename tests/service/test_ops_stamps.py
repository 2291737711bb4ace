"""How /explain learns that an agent changed, without a stamp query per request.

On PostgreSQL the stamp rows of requests waiting together come from one query, sent after
they arrived; on SQLite the kept connection asks SQLite whether anything was committed since
(PRAGMA data_version) and reads the rows again only then. Either way, a change committed
before a request is seen by that request. These tests run on the suite's database: SQLite,
and PostgreSQL in CI's second pass.
"""

from __future__ import annotations

import asyncio

from sqlalchemy import update

from service import db
from service.explain.cache import AgentCache
from service.models import Agent


def bump(engine, name: str) -> None:
    with engine.begin() as conn:
        conn.execute(update(Agent).where(Agent.name == name).values(stamp=Agent.stamp + 1))


def test_a_change_committed_before_a_request_is_seen_by_it(client, demo, database_url):
    engine = db.make_engine(database_url)
    cache = AgentCache(engine)
    name = "navigation-deterministic"

    async def scenario() -> list[int]:
        seen = [(await cache.stamps(name))[1]]
        for _ in range(3):
            # A request whose stamp read is under way, a commit, then the next request.
            under_way = asyncio.create_task(cache.stamps(name))
            await asyncio.sleep(0)
            bump(engine, name)
            seen.append((await cache.stamps(name))[1])
            await under_way
        assert await cache.stamps("no-such-agent") is None
        bump(engine, name)  # nothing asked between: still seen
        seen.append((await cache.stamps(name))[1])
        return seen

    seen = asyncio.run(scenario())
    assert seen == list(range(seen[0], seen[0] + 5))
    engine.dispose()


def test_requests_waiting_together_share_one_read(client, demo, database_url):
    engine = db.make_engine(database_url)
    cache = AgentCache(engine)
    names = ["navigation-deterministic", "navigation-stochastic", "no-such-agent"]

    async def many() -> list:
        return await asyncio.gather(*(cache.stamps(names[i % 3]) for i in range(60)))

    rows = asyncio.run(many())
    assert [r is None for r in rows[2::3]] == [True] * 20
    assert {r[0] for r in rows[0::3]} != {r[0] for r in rows[1::3]}  # each agent its own row
    if cache.coalesced is not None:  # PostgreSQL: one query for the first, one for the rest
        assert cache.coalesced.queries <= 2
    engine.dispose()


def test_explain_sees_a_new_version_at_once(client, demo):
    """Through the app: the fast /explain path reads the stamps as above."""
    body = {"agent": "navigation-deterministic", "state": 0}
    before = client.post("/explain", json=body)
    assert before.status_code == 200
    q = [[0.0, 0.0, 1.0]] * 7  # 'stay' best everywhere (the demo's actions: left, right, stay)
    r = client.post("/v1/agents/navigation-deterministic/versions",
                    json={"q_table": q, "aliases": ["production"]})
    assert r.status_code == 201, r.text
    after = client.post("/explain", json=body)
    assert after.status_code == 200 and after.json()["version"] == r.json()["number"]
