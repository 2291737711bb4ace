"""Issue 12: one client's writes or bad input never fail another client's request. An agent
deleted and made again in a loop while others explain it and report episodes gives 404s,
never a 500 or a 503; NUL characters in agent names fail only the requests that send them."""

from __future__ import annotations

import threading
import time
from collections import Counter

import httpx
from loadkit import AUTH

NAV = {"name": "nav", "goal": "finishing the task", "r_t": 1.0, "gamma": 0.9,
       "observation": {"type": "discrete", "n": 7},
       "actions": [{"id": a, "phrase": f"do {a}"} for a in ("left", "right", "stay")]}
Q = [[0.1, 0.2, 0.3]] * 7
ROUNDS = 10
"""Times the agent is made and deleted under the others, and their answers of each kind."""
ASKS = 300
"""Requests of the NUL names, and of the good ones, sent meanwhile."""


def _loop(stop: threading.Event, codes: Counter, fn) -> None:
    with httpx.Client(timeout=60) as c:
        while not stop.is_set():
            try:
                for code in fn(c):
                    codes[code] += 1
            except httpx.HTTPError:
                codes["transport"] += 1


def _run_until(threads: list[threading.Thread], stop: threading.Event, enough,
               timeout_s: float = 180) -> None:
    """Run `threads` until `enough()` holds (polled), then stop them."""
    for t in threads:
        t.start()
    deadline = time.monotonic() + timeout_s
    try:
        while not enough():
            assert time.monotonic() < deadline, "the loops did not get that far"
            time.sleep(0.05)
    finally:
        stop.set()
        for t in threads:
            t.join(timeout=120)


def test_deleting_an_agent_while_others_use_it_never_gives_a_500(server):
    url = server.url
    stop = threading.Event()
    churn: Counter = Counter()
    users: Counter = Counter()
    episode = iter(range(10**9))

    def recreate(c: httpx.Client) -> list[int]:
        out = [c.post(f"{url}/v1/agents", json=NAV, headers=AUTH).status_code]
        for _ in range(2):
            out.append(c.post(f"{url}/v1/agents/nav/versions", headers=AUTH,
                              json={"q_table": Q, "t_total": [[1] * 3] * 7,
                                    "t_success": [[0] * 3] * 7,
                                    "aliases": ["production"]}).status_code)
        out.append(c.delete(f"{url}/v1/agents/nav", headers=AUTH).status_code)
        return out

    def explain(c: httpx.Client) -> list[int]:
        return [c.post(f"{url}/explain", json={"agent": "nav", "state": 1}).status_code,
                c.post(f"{url}/explain/batch", json={"agent": "nav", "states": [0, 1, 2]}
                       ).status_code]

    def episodes(c: httpx.Client) -> list[int]:
        return [c.post(f"{url}/v1/agents/nav/episodes", headers=AUTH, json={
            "episode_id": f"e{next(episode)}", "success": True,
            "steps": [{"state": 0, "action": "left"}, {"state": 1, "action": "stay"}]}
        ).status_code]

    threads = [threading.Thread(target=_loop, args=(stop, churn, recreate))]
    threads += [threading.Thread(target=_loop, args=(stop, users, f))
                for f in (explain, explain, episodes, episodes)]
    # Until the agent has been made and deleted ROUNDS times, with the others answered
    # between (200) and in the gaps (404) all along.
    _run_until(threads, stop, lambda: churn[204] >= ROUNDS and users[200] >= ROUNDS
               and users[404] >= ROUNDS)
    everything = churn + users
    assert not {c for c in everything if isinstance(c, int) and c >= 500}, (churn, users)
    assert everything["transport"] == 0, (churn, users)
    assert churn[201] > 0 and churn[204] > 0, churn  # the loop went round
    assert users[200] > 0, users  # and the others were answered in between
    assert set(users) <= {200, 404, 409, 422}, users


def test_nul_names_fail_only_their_own_requests(server, make_agent):
    url = server.url
    make_agent(url, "nav", 7, ["left", "right", "stay"], Q)
    stop = threading.Event()
    bad: Counter = Counter()
    good: Counter = Counter()

    def nul(c: httpx.Client) -> list[int]:
        return [c.post(f"{url}/explain", content=b'{"agent":"x\\u0000","state":0}',
                       headers={"content-type": "application/json"}).status_code]

    def legit(c: httpx.Client) -> list[int]:
        return [c.post(f"{url}/explain", json={"agent": "nav", "state": 3}).status_code]

    threads = [threading.Thread(target=_loop, args=(stop, bad, nul)) for _ in range(4)]
    threads += [threading.Thread(target=_loop, args=(stop, good, legit)) for _ in range(8)]
    _run_until(threads, stop, lambda: bad.total() >= ASKS and good.total() >= ASKS)
    assert set(bad) == {422}, bad
    assert set(good) == {200} and good[200] > 0, good
