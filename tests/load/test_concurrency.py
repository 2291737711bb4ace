"""Many robots at once, on several workers: nothing lost, nothing counted twice.

Clients post episodes (each batch sent twice, as a robot retrying after a lost answer
would, and some episodes sent by two clients) while others call /explain. Afterwards the
memory counts must equal a serial replay of the distinct episodes. Runs on SQLite and, in
CI's second pass, on PostgreSQL.
"""

from __future__ import annotations

import random
import threading

import httpx
import numpy as np

from xrl_core.success import EpisodicMemory

N_STATES, ACTIONS = 5, ["a", "b", "c"]
AUTH = {"Authorization": "Bearer load-test-key"}  # the key the server fixture starts with


def random_episodes(rng: random.Random, n: int) -> list[dict]:
    episodes = []
    for k in range(n):
        steps = [{"state": rng.randrange(N_STATES), "action": rng.choice(ACTIONS)}
                 for _ in range(rng.randint(1, 15))]
        episodes.append({"episode_id": f"ep-{k}", "steps": steps,
                         "success": rng.random() < 0.6})
    return episodes


def memory_counts(url: str, name: str) -> tuple[np.ndarray, np.ndarray]:
    r = httpx.post(f"{url}/explain/batch", json={"agent": name, "states": list(range(N_STATES)),
                                                 "methods": ["memory"]}, timeout=30)
    assert r.status_code == 200, r.text
    total = np.zeros((N_STATES, len(ACTIONS)), np.int64)
    success = np.zeros_like(total)
    for s, item in enumerate(r.json()["results"]):
        for row in item["actions"]:
            a = ACTIONS.index(row["action"])
            mem = row["probabilities"]["memory"]
            total[s, a] = mem["evidence"]
            success[s, a] = round(mem["p"] * mem["evidence"])
    return total, success


def test_concurrent_uploads_with_retries_equal_a_serial_replay(server, make_agent):
    name = "fleet"
    make_agent(server.url, name, N_STATES, ACTIONS,
                         [[0.1, 0.2, 0.3]] * N_STATES)
    rng = random.Random(0)
    episodes = random_episodes(rng, 120)
    # 8 robots; each posts batches of 1-4 episodes twice; a fifth of the episodes are also
    # posted by a second robot.
    shares: list[list[dict]] = [[] for _ in range(8)]
    for k, ep in enumerate(episodes):
        shares[k % 8].append(ep)
        if rng.random() < 0.2:
            shares[(k + 3) % 8].append(ep)
    errors: list[str] = []
    statuses: dict[str, list[str]] = {}
    lock = threading.Lock()

    def robot(mine: list[dict]) -> None:
        with httpx.Client(base_url=server.url, headers=AUTH, timeout=60) as client:
            i = 0
            while i < len(mine):
                batch = mine[i:i + 1 + i % 4]
                i += len(batch)
                for _attempt in range(2):
                    r = client.post(f"/v1/agents/{name}/episodes", json={"episodes": batch})
                    if r.status_code != 200:
                        errors.append(f"{r.status_code} {r.text}")
                        continue
                    with lock:
                        for res in r.json()["data"]:
                            statuses.setdefault(res["episode_id"], []).append(res["status"])

    explained = []

    def reader(stop: threading.Event) -> None:
        with httpx.Client(base_url=server.url, timeout=60) as client:
            while not stop.is_set():
                r = client.post("/explain", json={"agent": name, "state": 2})
                explained.append(r.status_code)

    stop = threading.Event()
    readers = [threading.Thread(target=reader, args=(stop,)) for _ in range(3)]
    robots = [threading.Thread(target=robot, args=(share,)) for share in shares]
    for t in readers + robots:
        t.start()
    for t in robots:
        t.join()
    stop.set()
    for t in readers:
        t.join()

    assert errors == []
    assert explained and set(explained) == {200}
    # Every episode was recorded exactly once; every other sending was "already recorded".
    for ep in episodes:
        assert statuses[ep["episode_id"]].count("recorded") == 1, statuses[ep["episode_id"]]
    replay = EpisodicMemory(N_STATES, len(ACTIONS))
    for ep in episodes:
        replay.add_episode([(s["state"], ACTIONS.index(s["action"])) for s in ep["steps"]],
                           ep["success"])
    total, success = memory_counts(server.url, name)
    np.testing.assert_array_equal(total, replay.t_total)
    np.testing.assert_array_equal(success, replay.t_success)
    listed = httpx.get(f"{server.url}/v1/agents/{name}/episodes", params={"limit": 1},
                       timeout=10).json()
    assert listed["count"] == len(episodes)


def test_a_version_added_through_one_worker_is_used_by_every_worker(server, make_agent):
    name = "switch"
    make_agent(server.url, name, 2, ["a", "b"], [[1.0, 0.1], [1.0, 0.1]])

    def preferred() -> set[str]:
        # New connections each time, so the requests spread over the worker processes.
        return {httpx.post(f"{server.url}/explain", json={"agent": name, "state": 0},
                           timeout=10).json()["chosen_action"] for _ in range(30)}

    assert preferred() == {"a"}
    r = httpx.post(f"{server.url}/v1/agents/{name}/versions",
                   json={"q_table": [[0.1, 1.0], [0.1, 1.0]], "aliases": ["production"]},
                   headers=AUTH, timeout=10)
    assert r.status_code == 201, r.text
    assert preferred() == {"b"}
    r = httpx.put(f"{server.url}/v1/agents/{name}/aliases/production", json={"version": 1},
                  headers=AUTH, timeout=10)
    assert r.status_code == 200, r.text
    assert preferred() == {"a"}
