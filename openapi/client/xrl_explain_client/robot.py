"""The robot's side: a Gymnasium wrapper that explains the current observation on request and
reports each finished episode, without ever holding up the control loop.

    env = ExplainedEnv(gym.make(...), XrlExplain(url), agent="navigation-deterministic")
    obs, info = env.reset(seed=0)
    answer = env.explain()           # the current observation; None if the service is slow
    obs, reward, terminated, truncated, info = env.step(action)

Episodes go to a background thread, in batches, retried with the same `episode_id` (the
service records each once however often it arrives) until they are accepted or `retries`
run out; `close()` waits at most `close_timeout_s` for the last ones. Episodes carry discrete
states only (memory counts need them): a box agent's wrapper explains but does not report.
Needs `gymnasium` besides the SDK.
"""

from __future__ import annotations

import queue
import threading
import time
import uuid
from collections.abc import Callable
from concurrent.futures import ThreadPoolExecutor
from concurrent.futures import TimeoutError as FutureTimeout
from typing import Any, SupportsFloat

import gymnasium as gym

from .facade import InvalidInput, XrlError, XrlExplain
from .models import ExplainResponse

Success = Callable[[Any, SupportsFloat, bool, bool, dict[str, Any]], bool]


def default_success(obs: Any, reward: SupportsFloat, terminated: bool, truncated: bool,
                    info: dict[str, Any]) -> bool:
    """`info["is_success"]` where the environment gives it, else: ended by reaching a terminal
    state with a positive reward."""
    if "is_success" in info:
        return bool(info["is_success"])
    return bool(terminated and float(reward) > 0)


class ExplainedEnv(gym.Wrapper[Any, Any, Any, Any]):
    """`env` with `explain()` for the current observation and episodes reported to `agent`."""

    def __init__(self, env: gym.Env[Any, Any], client: XrlExplain, agent: str, *,
                 timeout_s: float = 0.5, report: bool | None = None, batch_size: int = 8,
                 retries: int = 5, backoff_s: float = 0.2, close_timeout_s: float = 5.0,
                 success: Success = default_success, action_ids: list[str] | None = None):
        """`report`: whether to report episodes (default: when the observations are
        discrete); `action_ids`: the agent's action ids by action index (default: read from
        the service at the first report)."""
        super().__init__(env)
        self.client = client
        self.agent = agent
        self.timeout_s = timeout_s
        self.report = (isinstance(env.observation_space, gym.spaces.Discrete)
                       if report is None else report)
        self.batch_size = batch_size
        self.retries = retries
        self.backoff_s = backoff_s
        self.close_timeout_s = close_timeout_s
        self.success = success
        self.action_ids = action_ids
        self.obs: Any = None
        self.steps: list[dict[str, Any]] = []
        self.reported: list[str] = []
        """Episode ids the service has acknowledged."""
        self.dropped: list[str] = []
        """Episode ids given up after `retries` (or refused as invalid)."""
        self._asker = ThreadPoolExecutor(max_workers=1, thread_name_prefix="xrl-explain")
        self._queue: queue.Queue[dict[str, Any] | None] = queue.Queue()
        self._sender = threading.Thread(target=self._send_loop, name="xrl-episodes",
                                        daemon=True)
        self._sender.start()

    def reset(self, **kw: Any) -> tuple[Any, dict[str, Any]]:
        self.obs, info = self.env.reset(**kw)
        self.steps = []
        return self.obs, info

    def step(self, action: Any) -> tuple[Any, SupportsFloat, bool, bool, dict[str, Any]]:
        state = self.obs
        obs, reward, terminated, truncated, info = self.env.step(action)
        if self.report:
            self.steps.append({"state": int(state), "action": int(action)})
            if terminated or truncated:
                self._queue.put({"episode_id": uuid.uuid4().hex, "steps": self.steps,
                                 "success": self.success(obs, reward, terminated, truncated,
                                                         info)})
                self.steps = []
        self.obs = obs
        return obs, reward, terminated, truncated, info

    def explain(self, chosen_action: str | None = None, **options: Any) -> ExplainResponse | None:
        """The explanation of the current observation, or None when the service does not
        answer within `timeout_s` (or answers with an error): the robot goes on regardless."""
        state = self.obs.item() if hasattr(self.obs, "item") and self.obs.ndim == 0 else self.obs
        future = self._asker.submit(self.client.explain, self.agent, state,
                                    chosen_action=chosen_action, **options)
        try:
            return future.result(timeout=self.timeout_s)
        except (FutureTimeout, XrlError):
            return None

    def flush(self, timeout_s: float | None = None) -> bool:
        """Wait (at most `timeout_s`) until every finished episode is sent or given up."""
        deadline = time.monotonic() + (self.close_timeout_s if timeout_s is None else timeout_s)
        while self._queue.unfinished_tasks and time.monotonic() < deadline:
            time.sleep(0.01)
        return not self._queue.unfinished_tasks

    def close(self) -> None:
        self.flush()
        self._queue.put(None)
        self._asker.shutdown(wait=False, cancel_futures=True)
        super().close()

    def _ids(self) -> list[str]:
        if self.action_ids is None:
            self.action_ids = [a.id for a in self.client.get_agent(self.agent).actions]
        return self.action_ids

    def _send_loop(self) -> None:
        while True:
            first = self._queue.get()
            if first is None:
                self._queue.task_done()
                return
            batch = [first]
            while len(batch) < self.batch_size:
                try:
                    more = self._queue.get_nowait()
                except queue.Empty:
                    break
                if more is None:
                    self._queue.put(None)
                    self._queue.task_done()
                    break
                batch.append(more)
            self._send(batch)
            for _ in batch:
                self._queue.task_done()

    def _send(self, batch: list[dict[str, Any]]) -> None:
        for attempt in range(self.retries):
            try:
                ids = self._ids()
                episodes = [{**e, "steps": [{"state": s["state"], "action": ids[s["action"]]}
                                            for s in e["steps"]]} for e in batch]
                self.client.report_episodes(self.agent, episodes)
                self.reported += [e["episode_id"] for e in batch]
                return
            except InvalidInput:
                break  # the same request would be refused again
            except XrlError:
                time.sleep(self.backoff_s * 2 ** attempt)
        self.dropped += [e["episode_id"] for e in batch]
