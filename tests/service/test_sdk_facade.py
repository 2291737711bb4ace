"""The SDK's facade and the robot-side Gymnasium wrapper, against a real server."""

from __future__ import annotations

import asyncio
import sys
import time
from pathlib import Path

import gymnasium as gym
import numpy as np
import onnx_models as om
import pytest
from serverkit import free_port

import xrl_core.envs  # noqa: F401 - registers the environments

sys.path.insert(0, str(Path(__file__).resolve().parents[2] / "openapi" / "client"))

from xrl_explain_client.facade import (  # noqa: E402
    AsyncXrlExplain,
    InvalidInput,
    NotFound,
    Unavailable,
    XrlExplain,
)
from xrl_explain_client.robot import ExplainedEnv  # noqa: E402

NAV = "navigation-deterministic"


def test_the_facade_explains_registers_and_raises_typed_errors(live_server):
    with XrlExplain(live_server) as xrl:
        answer = xrl.explain(NAV, "room 0", chosen_action="right")
        assert answer.explanation.startswith("I chose to move to the right because it has")
        batch = xrl.explain_batch(NAV, ["room 0", 4])
        assert batch.count == 2
        with pytest.raises(NotFound, match="unknown agent 'ghost'"):
            xrl.explain("ghost", 0)
        with pytest.raises(InvalidInput) as e:
            xrl.explain(NAV, "room 9")
        assert "state 'room 9' is out of range" in e.value.message
        assert e.value.errors[0]["loc"] == ["body", "state"]
        xrl.register_agent({
            "name": "sdk-vec", "goal": "balancing the pole",
            "actions": [{"id": "left", "phrase": "push left"},
                        {"id": "right", "phrase": "push right"}],
            "observation": {"type": "box", "shape": [4], "dtype": "float32"},
            "r_t": 1.0, "gamma": 0.9})
        x = np.array([0.3, -1.0, 2.0, 0.5], dtype=np.float32)
        v = xrl.add_network_version("sdk-vec", om.linear(), probes=[
            {"observation": x.tolist(), "q_values": om.q_of(x[None])[0].tolist()}],
            aliases=["production"])
        assert v.number == 1
        got = xrl.explain("sdk-vec", x)
        assert [a.q_value for a in got.actions] == pytest.approx(
            om.q_of(x[None])[0].tolist(), abs=1e-6)
        assert xrl.update_agent("sdk-vec", goal="keeping the pole up").goal == \
            "keeping the pole up"
        with pytest.raises(InvalidInput, match="model: not a valid ONNX file"):
            xrl.add_network_version("sdk-vec", b"junk")


def test_the_async_facade(live_server):
    async def main() -> str:
        async with AsyncXrlExplain(live_server) as xrl:
            answers = await asyncio.gather(*(xrl.explain(NAV, f"room {i}") for i in range(3)))
            with pytest.raises(NotFound):
                await xrl.explain("ghost", 0)
            return answers[2].explanation
    assert asyncio.run(main()).startswith("I chose to")


def test_the_robot_wrapper_explains_and_reports_episodes(live_server):
    xrl = XrlExplain(live_server)
    before = len(_episodes(xrl, live_server))
    env = ExplainedEnv(gym.make("xrl/RoomNavigation-v0", max_episode_steps=20), xrl, NAV,
                       timeout_s=5.0, batch_size=2)
    rng = np.random.default_rng(0)
    sentences = []
    for episode in range(3):
        env.reset(seed=episode)
        done = False
        while not done:
            answer = env.explain()
            assert answer is not None
            sentences.append(answer.explanation)
            _, _, terminated, truncated, _ = env.step(int(rng.integers(3)))
            done = terminated or truncated
    assert env.flush(30)
    env.close()
    assert len(env.reported) == 3 and env.dropped == []
    assert len(_episodes(xrl, live_server)) == before + 3
    assert all(s.startswith("I chose to") for s in sentences)


def test_the_robot_wrapper_never_waits_on_a_dead_service():
    xrl = XrlExplain(f"http://127.0.0.1:{free_port()}", timeout=2.0)
    env = ExplainedEnv(gym.make("xrl/RoomNavigation-v0", max_episode_steps=5), xrl, NAV,
                       timeout_s=0.2, retries=2, backoff_s=0.01, close_timeout_s=3.0,
                       action_ids=["left", "right", "stay"])
    env.reset(seed=0)
    start = time.monotonic()
    assert env.explain() is None
    done = False
    while not done:
        _, _, terminated, truncated, _ = env.step(1)
        done = terminated or truncated
    assert time.monotonic() - start < 2.0
    env.close()
    assert env.reported == []
    with pytest.raises(Unavailable):
        xrl.explain(NAV, 0)


def _episodes(xrl: XrlExplain, base: str) -> list[object]:
    import httpx

    return httpx.get(f"{base}/v1/agents/{NAV}/episodes", params={"limit": 1000}).json()["data"]


def test_the_facade_the_robot_wrapper_and_the_robot_example_pass_mypy_strict(tmp_path):
    import subprocess

    client = Path(__file__).resolve().parents[2] / "openapi" / "client"
    out = subprocess.run(
        [sys.executable, "-m", "mypy", "--strict", "--follow-imports=silent", "--cache-dir",
         str(tmp_path), "xrl_explain_client/facade.py", "xrl_explain_client/robot.py",
         "../../examples/robot_client.py"],
        cwd=client, capture_output=True, text=True, timeout=300)
    assert out.returncode == 0, out.stdout
