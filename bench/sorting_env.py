"""Speed of the sorting environment and of DQN training, against a same-run baseline.

Baseline: the raw cost of what an environment step must do at least, measured now on the
same scene: the mj_steps one action simulates (counted from sim time) plus one 64x64 render.
Prints environment steps/s with rendering (target >= 100), the ratio to the baseline, and
training steps/s (environment + learning; target: learning costs no more than simulating).

    MUJOCO_GL=egl .venv/bin/python bench/sorting_env.py [--seconds 5]
"""

from __future__ import annotations

import argparse
import os
import time

os.environ.setdefault("MUJOCO_GL", "egl")

import mujoco  # noqa: E402
import numpy as np  # noqa: E402
from report import Report, add_docs_flag  # noqa: E402

from xrl_core.agents.dqn import DQNAgent, DQNConfig, train, warm_up  # noqa: E402
from xrl_core.envs.sorting import ObjectSortingEnv, correct_action  # noqa: E402


def env_rate(policy: str, seconds: float) -> tuple[float, float]:
    """(env steps/s, mean mj_steps per env step) under a random or the expert policy."""
    env = ObjectSortingEnv()
    rng = np.random.default_rng(0)
    env.reset(seed=0)
    steps, sim_steps, t0 = 0, 0, time.perf_counter()
    dt = env.physics.model.opt.timestep
    while time.perf_counter() - t0 < seconds:
        before = env.physics.data.time
        a = correct_action(env) if policy == "expert" else int(rng.integers(4))
        _, _, terminated, truncated, _ = env.step(a)
        sim_steps += round((env.physics.data.time - before) / dt)
        steps += 1
        if terminated or truncated:
            env.reset()
    rate = steps / (time.perf_counter() - t0)
    env.close()
    return rate, sim_steps / steps


def baseline_rate(mj_steps_per_step: float, seconds: float) -> float:
    """Steps/s of raw mj_step (as many per step as the env does) plus one 64x64 render."""
    env = ObjectSortingEnv()
    env.reset(seed=0)
    m, d = env.physics.model, env.physics.data
    renderer = mujoco.Renderer(m, height=64, width=64)
    n = max(1, round(mj_steps_per_step))
    steps, t0 = 0, time.perf_counter()
    while time.perf_counter() - t0 < seconds:
        for _ in range(n):
            mujoco.mj_step(m, d)
        renderer.update_scene(d, camera="overhead")
        renderer.render()
        steps += 1
    rate = steps / (time.perf_counter() - t0)
    renderer.close()
    env.close()
    return rate


def training_rate(seconds: float) -> tuple[float, float]:
    """(training-loop steps/s, gradient steps/s of the learner alone)."""
    config = DQNConfig(warmup_steps=200)
    env = ObjectSortingEnv(max_steps=config.max_steps)
    agent = DQNAgent(config, seed=0)
    warm_up(agent, env, 0)
    agent.epsilon = 0.5
    steps0, t0 = agent.steps, time.perf_counter()
    while time.perf_counter() - t0 < seconds:
        train(agent, env, 1, seed=0)
    loop = (agent.steps - steps0) / (time.perf_counter() - t0)
    n, t1 = 0, time.perf_counter()
    while time.perf_counter() - t1 < seconds / 2:
        agent.update()
        n += 1
    env.close()
    return loop, n / (time.perf_counter() - t1)


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--seconds", type=float, default=5.0)
    add_docs_flag(ap)
    args = ap.parse_args()
    s = args.seconds
    random_rate, random_mj = env_rate("random", s)
    expert_rate, expert_mj = env_rate("expert", s)
    base_random = baseline_rate(random_mj, s)
    base_expert = baseline_rate(expert_mj, s)
    report = Report("sorting-env", "The sorting environment and its training loop "
                    "(`bench/sorting_env.py`)", docs=args.docs)
    report.table("", "steps/s", "mj_steps/step", "baseline (mj_step + render) steps/s", "ratio")
    report.row("environment, random actions", f"{random_rate:.1f}", f"{random_mj:.0f}",
               f"{base_random:.1f}", f"{random_rate / base_random:.2f}")
    report.row("environment, expert actions", f"{expert_rate:.1f}", f"{expert_mj:.0f}",
               f"{base_expert:.1f}", f"{expert_rate / base_expert:.2f}")
    report.note(f"target >= 100 env steps/s with rendering: "
                f"{'met' if min(random_rate, expert_rate) >= 100 else 'NOT met'}")
    cfg = DQNConfig()
    loop, updates = training_rate(s)
    learn_per_step = 1 / (updates * cfg.train_every)  # learner seconds per env step
    report.note(f"training loop: {loop:.1f} env steps/s (epsilon 0.5, a gradient step every "
                f"{cfg.train_every}, batch {cfg.batch_size}, {cfg.threads} torch thread); "
                f"learner alone {updates:.1f} updates/s")
    for name, rate in (("random", random_rate), ("expert", expert_rate)):
        report.note(f"learning cost / simulation cost per env step ({name} actions): "
                    f"{learn_per_step * rate:.2f} (target <= 1: training not slower than the "
                    f"env)")
    report.save()


if __name__ == "__main__":
    main()
