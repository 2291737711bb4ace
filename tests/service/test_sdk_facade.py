"""The SDK's facade and the robot-side Gymnasium wrapper, against a real server.

Their `mypy --strict` check (with the robot example) is a step of `make lint`, on a cache."""

from __future__ import annotations

import asyncio
import json
import socket
import sys
import threading
from pathlib import Path
from typing import BinaryIO
from urllib.parse import urlsplit

import gymnasium as gym
import httpx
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
    try:
        _explains_registers_and_raises(live_server)
    finally:  # the session's demo server is shared: its agent list stays the demo's
        httpx.delete(f"{live_server}/v1/agents/sdk-vec", timeout=10)


def _explains_registers_and_raises(live_server: str) -> None:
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
    assert env.explain() is None
    done = False
    while not done:
        _, _, terminated, truncated, _ = env.step(1)
        done = terminated or truncated
    env.close()
    assert env.reported == []
    with pytest.raises(Unavailable):
        xrl.explain(NAV, 0)


def _message(stream: BinaryIO) -> bytes | None:
    """One HTTP/1.1 message (head and Content-Length body) read off `stream`; None at EOF."""
    head = b""
    while not head.endswith(b"\r\n\r\n"):
        line = stream.readline()
        if not line:
            return None
        head += line
    length = next((int(h.split(b":", 1)[1]) for h in head.split(b"\r\n")
                   if h.lower().startswith(b"content-length:")), 0)
    return head + stream.read(length)


class LosesFirstAnswer:
    """A TCP proxy to `upstream` that relays each request and its whole answer, except the
    first answer: it reads that one from the server, then drops the client's connection
    without passing it on, as a network that fails after the server has committed."""

    def __init__(self, upstream: str):
        parts = urlsplit(upstream)
        self.upstream = (parts.hostname or "127.0.0.1", parts.port or 80)
        self.listener = socket.create_server(("127.0.0.1", 0))
        self.url = f"http://127.0.0.1:{self.listener.getsockname()[1]}"
        self.requests: list[bytes] = []
        self.answers: list[bytes] = []
        self.lost = 0
        self._lock = threading.Lock()
        threading.Thread(target=self._accept, daemon=True).start()

    def _accept(self) -> None:
        while True:
            try:
                conn, _ = self.listener.accept()
            except OSError:  # closed
                return
            threading.Thread(target=self._serve, args=(conn,), daemon=True).start()

    def _serve(self, conn: socket.socket) -> None:
        with conn, conn.makefile("rb") as stream:
            while (request := _message(stream)) is not None:
                with socket.create_connection(self.upstream) as up, up.makefile("rb") as back:
                    up.sendall(request)
                    answer = _message(back)
                assert answer is not None
                with self._lock:
                    self.requests.append(request)
                    self.answers.append(answer)
                    lose = self.lost == 0
                    self.lost += lose
                if lose:
                    conn.shutdown(socket.SHUT_RDWR)
                    return
                conn.sendall(answer)

    def close(self) -> None:
        self.listener.close()


def test_the_robot_wrapper_retries_a_lost_upload_with_the_same_episode_id(live_server):
    """The server records the episode, its answer is lost on the way back; the wrapper sends
    the same episode again, and the server holds it once and says it already had it."""
    direct = XrlExplain(live_server)
    before = len(_episodes(direct, live_server))
    proxy = LosesFirstAnswer(live_server)
    env = ExplainedEnv(gym.make("xrl/RoomNavigation-v0", max_episode_steps=20),
                       XrlExplain(proxy.url, timeout=10.0), NAV, retries=3, backoff_s=0.05,
                       action_ids=["left", "right", "stay"])
    try:
        env.reset(seed=0)
        done = False
        while not done:
            _, _, terminated, truncated, _ = env.step(1)
            done = terminated or truncated
        assert env.flush(30)
    finally:
        env.close()
        proxy.close()
    assert proxy.lost == 1 and len(env.reported) == 1 and env.dropped == []
    episode_id = env.reported[0]
    sent = [json.loads(r.split(b"\r\n\r\n", 1)[1]) for r in proxy.requests]
    assert [[e["episode_id"] for e in body["episodes"]] for body in sent] == [[episode_id]] * 2
    first, second = (json.loads(a.split(b"\r\n\r\n", 1)[1]) for a in proxy.answers)
    assert (first["recorded"], second["recorded"], second["already_recorded"]) == (1, 0, 1)
    held = _episodes(direct, live_server)
    assert len(held) == before + 1
    assert sum(e["episode_id"] == episode_id for e in held) == 1


def _episodes(xrl: XrlExplain, base: str) -> list[dict[str, object]]:
    return httpx.get(f"{base}/v1/agents/{NAV}/episodes", params={"limit": 1000}).json()["data"]
