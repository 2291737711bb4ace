"""What the robot-side wrapper (`ExplainedEnv`) costs a robot's loop when the service is down.

    .venv/bin/python bench/robot_wrapper.py [--steps 200] [--timeout 0.2]

Target: an episode never waits on a dead service longer than `timeout_s` per explanation
asked (tests/service/test_sdk_facade.py checks what it does, this measures how long). Three
cases, in the same run on the same environment:
- the baseline: the plain environment's `step`, no wrapper;
- the wrapper's `step` and `explain()` against a port nothing listens on (refused at once);
- the same against a server that accepts the connection and never answers (each
  `explain()` gives up after `timeout_s`).
Printed: the seconds per step of each, and each one's ratio to the baseline and to
`timeout_s`.
"""

from __future__ import annotations

import argparse
import socket
import sys
import time
from pathlib import Path

import gymnasium as gym

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(ROOT / "openapi" / "client"))

from xrl_explain_client.facade import XrlExplain  # noqa: E402
from xrl_explain_client.robot import ExplainedEnv  # noqa: E402

import xrl_core.envs  # noqa: E402, F401 - registers the environments

NAV = "navigation-deterministic"
ACTIONS = ["left", "right", "stay"]


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return int(s.getsockname()[1])


def per_step(env: gym.Env, steps: int, explain: bool) -> float:
    """Seconds per step over `steps` steps (episodes restarted as they end)."""
    env.reset(seed=0)
    start = time.perf_counter()
    for _ in range(steps):
        if explain:
            assert env.explain() is None  # type: ignore[attr-defined]
        _, _, terminated, truncated, _ = env.step(1)
        if terminated or truncated:
            env.reset()
    return (time.perf_counter() - start) / steps


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--steps", type=int, default=200)
    ap.add_argument("--timeout", type=float, default=0.2, help="the wrapper's timeout_s")
    args = ap.parse_args()

    def make() -> gym.Env:
        return gym.make("xrl/RoomNavigation-v0", max_episode_steps=20)

    silent = socket.create_server(("127.0.0.1", 0), backlog=1024)  # accepts, never answers
    urls = {"refused": f"http://127.0.0.1:{free_port()}",
            "silent": f"http://127.0.0.1:{silent.getsockname()[1]}"}
    baseline = per_step(make(), args.steps, explain=False)
    print(f"plain env step: {baseline * 1e6:.1f} us (the baseline)")
    for name, url in urls.items():
        steps = args.steps if name == "refused" else max(5, args.steps // 20)
        env = ExplainedEnv(make(), XrlExplain(url, timeout=2.0), NAV, timeout_s=args.timeout,
                           retries=0, backoff_s=0.01, close_timeout_s=1.0, action_ids=ACTIONS)
        t = per_step(env, steps, explain=True)
        env.close()
        print(f"{name:>8}: {t * 1e3:.2f} ms a step with explain() ({steps} steps), "
              f"{t / baseline:.0f}x the baseline, {t / args.timeout:.2f}x timeout_s "
              f"({'met' if t <= args.timeout * 1.1 else 'NOT met'})")
    silent.close()
    return 0


if __name__ == "__main__":
    sys.exit(main())
