"""Questions about a Q-network that wait together share one forward pass (service.batching),
and each still gets the answer, or the error, it would have got alone."""

from __future__ import annotations

import asyncio
import base64
import io
import json
import os

os.environ.setdefault("MUJOCO_GL", "egl")

import httpx  # noqa: E402
import numpy as np  # noqa: E402
import pytest  # noqa: E402
import torch  # noqa: E402
from PIL import Image  # noqa: E402
from prometheus_client import REGISTRY  # noqa: E402

from service import errors  # noqa: E402
from service.explain import answers, questions  # noqa: E402
from service.explain.batching import NetworkBatcher  # noqa: E402
from xrl_core.agents.networks import MLP, weights_to_bytes  # noqa: E402


def mlp_agent(client, name: str, net: MLP) -> None:
    r = client.post("/v1/agents", json={
        "name": name, "goal": "sorting all the objects",
        "actions": [{"id": f"a{i}", "phrase": f"grab object {i}"} for i in range(3)],
        "observation": {"type": "box", "shape": [4], "dtype": "float32"},
        "r_t": 1.0, "gamma": 0.9})
    assert r.status_code == 201, r.text
    r = client.post(f"/v1/agents/{name}/versions/network",
                    data={"architecture": "mlp", "spec": json.dumps(
                        {"n_inputs": 4, "n_actions": 3, "hidden": [8], "success_head": True})},
                    files={"weights": ("w", weights_to_bytes(net))})
    assert r.status_code == 201, r.text


def batches() -> tuple[float, float]:
    """(calls, questions) the batcher has answered in this process so far."""
    get = REGISTRY.get_sample_value
    return (get("xrl_explain_network_batch_size_count") or 0.0,
            get("xrl_explain_network_batch_size_sum") or 0.0)


def same_answer(batched: bytes, alone: bytes) -> None:
    """Equal but for float32 rounding: the network's sums are not bit-for-bit the same at
    every batch size. The sentences, ids and methods are equal outright."""

    def close(x, y, where):
        if isinstance(x, float) or isinstance(y, float):
            assert x == pytest.approx(y, abs=1e-5), where
        elif isinstance(x, dict):
            assert isinstance(y, dict) and x.keys() == y.keys(), where
            for k in x:
                close(x[k], y[k], f"{where}.{k}")
        elif isinstance(x, list):
            assert isinstance(y, list) and len(x) == len(y), where
            for i, (u, v) in enumerate(zip(x, y, strict=True)):
                close(u, v, f"{where}.{i}")
        else:
            assert x == y, where

    close(json.loads(batched), json.loads(alone), "answer")


def ask(d, lv, state, chosen=None, methods=None):
    return questions.ask(d, lv, [state], None, None if chosen is None else [chosen], methods,
                         batch=False)


@pytest.fixture
def mlp(app, client):
    torch.manual_seed(0)
    mlp_agent(client, "mlp", MLP(4, 3, hidden=[8], success_head=True))
    return app.state.cache.get("mlp", None, None)


def test_questions_waiting_together_share_one_call(mlp):
    d, lv = mlp
    states = np.random.default_rng(0).normal(size=(8, 4)).tolist()
    before = batches()

    async def together():
        batcher = NetworkBatcher(max_batch=32)
        return await asyncio.gather(*(batcher.answer(d, lv, ask(d, lv, s), "probability")
                                      for s in states))

    bodies = asyncio.run(together())
    calls, questions = (x - y for x, y in zip(batches(), before, strict=True))
    assert (calls, questions) == (1, 8)
    for s, body in zip(states, bodies, strict=True):
        same_answer(body, answers.explain(d, lv, [s], None, None, None, "probability",
                                            batch=False))


def test_only_questions_asking_the_same_share_a_call(mlp):
    d, lv = mlp
    states = np.random.default_rng(1).normal(size=(8, 4)).tolist()
    # The same estimates as by default, but the sentences quoting the learning-based one.
    learning_first = ["learning", "introspection"]
    assert ask(d, lv, states[0]).methods == learning_first
    asked = [(None, "probability", None), (None, "q_value", None), ("a2", "probability", None),
             ("a0", "probability", None), (None, "probability", None), (None, "q_value", None),
             (None, "probability", learning_first), (None, "probability", learning_first)]
    before = batches()

    async def together():
        batcher = NetworkBatcher(max_batch=32)
        return await asyncio.gather(*(
            batcher.answer(d, lv, ask(d, lv, s, chosen, methods), style)
            for s, (chosen, style, methods) in zip(states, asked, strict=True)))

    bodies = asyncio.run(together())
    calls, questions = (x - y for x, y in zip(batches(), before, strict=True))
    # plain, q_value style, with a chosen action, learning-based sentences
    assert (calls, questions) == (4, 8)
    for s, (chosen, style, methods), body in zip(states, asked, bodies, strict=True):
        alone = answers.explain(d, lv, [s], None, None if chosen is None else [chosen],
                                  methods, style, batch=False)
        same_answer(body, alone)
        if chosen is not None:
            assert json.loads(body)["chosen_action"] == chosen
        assert json.loads(body)["method"] == ("learning" if methods else "introspection")


def test_a_full_batch_is_answered_at_once(mlp):
    d, lv = mlp
    states = np.random.default_rng(2).normal(size=(10, 4)).tolist()
    before = batches()

    async def together():
        batcher = NetworkBatcher(max_batch=4)
        return await asyncio.gather(*(batcher.answer(d, lv, ask(d, lv, s), "probability")
                                      for s in states))

    assert len(asyncio.run(together())) == 10
    calls, questions = (x - y for x, y in zip(batches(), before, strict=True))
    assert (calls, questions) == (3, 10)  # 4, 4, then the 2 left once the loop went quiet


def test_a_lone_question_is_not_kept_waiting(mlp):
    d, lv = mlp
    before = batches()

    async def alone():
        batcher = NetworkBatcher(max_batch=32)
        loop = asyncio.get_running_loop()
        start = loop.time()
        await asyncio.wait_for(
            batcher.answer(d, lv, ask(d, lv, [0.1, 0.2, 0.3, 0.4]), "probability"), timeout=5)
        return loop.time() - start

    assert asyncio.run(alone()) < 0.5  # a few turns of an idle loop, and one forward pass
    assert tuple(x - y for x, y in zip(batches(), before, strict=True)) == (1, 1)


def test_a_bad_question_fails_alone(app, client):
    # Weights of 1: an input of 3e38 overflows float32 to inf, so that state has no answer.
    net = MLP(4, 3, hidden=[8], success_head=True)
    with torch.no_grad():
        for p in net.parameters():
            p.fill_(1.0)
    mlp_agent(client, "overflow", net)
    d, lv = app.state.cache.get("overflow", None, None)
    good = [[0.1, 0.2, 0.3, 0.4], [0.0, 1.0, 0.0, 1.0]]
    before = batches()

    async def together():
        batcher = NetworkBatcher(max_batch=32)
        return await asyncio.gather(
            batcher.answer(d, lv, ask(d, lv, good[0]), "probability"),
            batcher.answer(d, lv, ask(d, lv, [3e38] * 4), "probability"),
            batcher.answer(d, lv, ask(d, lv, good[1]), "probability"),
            return_exceptions=True)

    first, bad, second = asyncio.run(together())
    assert isinstance(bad, errors.InvalidInput) and "non-finite" in bad.message
    for s, body in zip(good, (first, second), strict=True):
        same_answer(body, answers.explain(d, lv, [s], None, None, None, "probability",
                                            batch=False))
    # The call of three failed; each was then answered on its own (the failed one counts not).
    assert tuple(x - y for x, y in zip(batches(), before, strict=True)) == (2, 2)
    # Over HTTP the same state is a 422 naming it, as without batching.
    r = client.post("/explain", json={"agent": "overflow", "state": [3e38] * 4})
    assert r.status_code == 422 and "non-finite" in r.text, r.text


def test_a_question_whose_client_left_is_dropped(mlp):
    d, lv = mlp
    before = batches()

    async def one_leaves():
        batcher = NetworkBatcher(max_batch=32)
        gone = asyncio.create_task(batcher.answer(d, lv, ask(d, lv, [0.0] * 4), "probability"))
        stays = asyncio.create_task(batcher.answer(d, lv, ask(d, lv, [1.0] * 4), "probability"))
        await asyncio.sleep(0)  # both wait now
        gone.cancel()
        return await stays, await asyncio.gather(gone, return_exceptions=True)

    body, (gone,) = asyncio.run(one_leaves())
    assert isinstance(gone, asyncio.CancelledError)
    assert json.loads(body)["explanation"]
    assert tuple(x - y for x, y in zip(batches(), before, strict=True)) == (1, 1)


def camera_image(seed: int) -> str:
    import gymnasium as gym

    import xrl_core.envs  # noqa: F401

    env = gym.make("xrl/ObjectSorting-v0")
    obs, _ = env.reset(seed=seed)
    env.close()
    buf = io.BytesIO()
    Image.fromarray(obs).save(buf, format="PNG")
    return base64.b64encode(buf.getvalue()).decode()


def metric(text: str, name: str) -> float:
    return sum(float(line.split()[-1]) for line in text.splitlines() if line.startswith(name))


def test_the_live_server_batches_camera_images_of_concurrent_clients(live_server):
    images = [camera_image(seed) for seed in range(12)]
    with httpx.Client(base_url=live_server, timeout=30) as c:
        alone = []
        for img in images:
            r = c.post("/explain", json={"agent": "sorting", "state": img})
            assert r.status_code == 200, r.text
            alone.append(r.content)
        before = c.get("/metrics").text

    async def clients():
        async with httpx.AsyncClient(base_url=live_server, timeout=30) as ac:
            for _ in range(3):
                rs = await asyncio.gather(*(ac.post("/explain", json={
                    "agent": "sorting", "state": img}) for img in images))
                for r, expected in zip(rs, alone, strict=True):
                    assert r.status_code == 200, r.text
                    same_answer(r.content, expected)

    asyncio.run(clients())
    after = httpx.get(f"{live_server}/metrics").text
    calls = (metric(after, "xrl_explain_network_batch_size_count")
             - metric(before, "xrl_explain_network_batch_size_count"))
    questions = (metric(after, "xrl_explain_network_batch_size_sum")
                 - metric(before, "xrl_explain_network_batch_size_sum"))
    assert questions == 36
    assert calls < questions  # some images went through the network together


def test_a_batcher_left_waiting_by_a_stopped_loop_answers_on_the_next(mlp):
    d, lv = mlp
    batcher = NetworkBatcher(max_batch=32)

    async def left():  # the loop ends while the question waits for its turn
        task = asyncio.get_running_loop().create_task(
            batcher.answer(d, lv, ask(d, lv, [0.0] * 4), "probability"))
        await asyncio.sleep(0)  # it is waiting now
        return task

    loop = asyncio.new_event_loop()
    loop.set_exception_handler(lambda _loop, _context: None)  # "Task was destroyed ..."
    pending = loop.run_until_complete(left())
    assert not pending.done()
    loop.close()

    async def next_one():
        return await asyncio.wait_for(
            batcher.answer(d, lv, ask(d, lv, [1.0] * 4), "probability"), timeout=5)

    assert json.loads(asyncio.run(next_one()))["explanation"]


def test_a_batch_size_of_one_answers_each_alone(database_url):
    from fastapi.testclient import TestClient

    from service.app import create_app
    from service.settings import Settings

    app = create_app(Settings(database_url=database_url, network_batch_size=1))
    with TestClient(app) as client:
        torch.manual_seed(0)
        mlp_agent(client, "mlp", MLP(4, 3, hidden=[8], success_head=True))
        d, lv = app.state.cache.get("mlp", None, None)
        states = np.random.default_rng(3).normal(size=(5, 4)).tolist()
        before = batches()

        async def together():
            batcher = app.state.batcher
            return await asyncio.gather(*(batcher.answer(d, lv, ask(d, lv, s), "probability")
                                          for s in states))

        bodies = asyncio.run(together())
        assert tuple(x - y for x, y in zip(batches(), before, strict=True)) == (5, 5)
        for s, body in zip(states, bodies, strict=True):  # the very bytes of a lone answer
            assert body == answers.explain(d, lv, [s], None, None, None, "probability",
                                             batch=False)
    with pytest.raises(ValueError, match="network_batch_size"):
        Settings(database_url=database_url, network_batch_size=0)
