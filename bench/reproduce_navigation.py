"""Vectorised navigation experiment vs plain per-agent Python loops of the same algorithm.

All train SARSA with softmax selection, keep the episodic memory (Algorithm 1) and the
P-table (Algorithm 2), and record room 0's Q-values and probabilities after each episode.
Two baselines, both kept here:
- `textbook`: one agent at a time through the Gymnasium environment with numpy tables,
  as the algorithm is usually written;
- `pure`: one agent at a time in plain Python lists and floats, no environment object:
  the fastest per-agent loop we could write, a much harder baseline.
Rows marked `exact` also solve the exact probability of success after every episode.
Prints the time of each and the ratio, measured in the same run.

    .venv/bin/python bench/reproduce_navigation.py [--agents 20 1000] [--episodes 300]
"""

from __future__ import annotations

import argparse
import math
import random
import time

import numpy as np
from report import Report, add_docs_flag

from xrl_core.agents.sarsa import SarsaConfig, TabularModel
from xrl_core.envs.navigation import GOAL, START, RoomNavigationEnv
from xrl_core.evaluation import exact_success
from xrl_core.experiments.navigation import run_navigation


def loop_agent(model: TabularModel, episodes: int, cfg: SarsaConfig, rng: random.Random,
               exact: bool) -> list[list[float]]:
    """One agent, the textbook way: Python lists, one step at a time (the baseline)."""
    n_s, n_a = model.n_states, model.n_actions
    trans = [[[(s2, float(model.transitions[s, a, s2])) for s2 in range(n_s)
               if model.transitions[s, a, s2] > 0] for a in range(n_a)] for s in range(n_s)]
    reward, terminal, goal = model.rewards.tolist(), model.terminal.tolist(), model.goal.tolist()
    q = [[0.0] * n_a for _ in range(n_s)]
    p = [[0.0] * n_a for _ in range(n_s)]
    t_total = [[0] * n_a for _ in range(n_s)]
    t_success = [[0] * n_a for _ in range(n_s)]

    def act(s: int) -> int:
        m = max(q[s])
        w = [math.exp((v - m) / cfg.tau) for v in q[s]]
        u, acc = rng.random() * sum(w), 0.0
        for a, wa in enumerate(w):
            acc += wa
            if u < acc:
                return a
        return n_a - 1

    def step(s: int, a: int) -> int:
        u, acc = rng.random(), 0.0
        for s2, pr in trans[s][a]:
            acc += pr
            if u < acc:
                return s2
        return trans[s][a][-1][0]

    curves = []
    for _ in range(episodes):
        s, a = model.start, act(model.start)
        visited: list[tuple[int, int]] = []
        success = False
        for _ in range(cfg.max_steps):
            visited.append((s, a))
            t_total[s][a] += 1
            s2 = step(s, a)
            a2 = act(s2)
            q_next = 0.0 if terminal[s2] else q[s2][a2]
            p_next = 0.0 if terminal[s2] else p[s2][a2]
            q[s][a] += cfg.alpha * (reward[s2] + cfg.gamma * q_next - q[s][a])
            p[s][a] += cfg.alpha * (float(goal[s2]) + p_next - p[s][a])
            s, a = s2, a2
            if terminal[s2]:
                success = goal[s2]
                break
        if success:
            for vs, va in visited:
                t_success[vs][va] += 1
        row = list(q[START]) + list(p[START]) + [
            t_success[START][b] / t_total[START][b] if t_total[START][b] else 0.0
            for b in range(n_a)]
        if exact:
            qa = np.array(q)
            z = np.exp((qa - qa.max(axis=1, keepdims=True)) / cfg.tau)
            pi = z / z.sum(axis=1, keepdims=True)
            row += exact_success(model.transitions, model.goal, model.terminal, pi)[START].tolist()
        curves.append(row)
    return curves


def textbook_agent(sigma: float, episodes: int, cfg: SarsaConfig,
                   rng: np.random.Generator) -> list[list[float]]:
    """One agent through the Gymnasium environment, numpy tables (the usual way)."""
    env = RoomNavigationEnv(sigma=sigma, max_steps=cfg.max_steps)
    env.reset(seed=int(rng.integers(2**31)))
    n_s, n_a = env.observation_space.n, env.action_space.n
    q, p = np.zeros((n_s, n_a)), np.zeros((n_s, n_a))
    t_total, t_success = np.zeros((n_s, n_a)), np.zeros((n_s, n_a))

    def act(s: int) -> int:
        z = np.exp((q[s] - q[s].max()) / cfg.tau)
        return int(rng.choice(n_a, p=z / z.sum()))

    curves = []
    for _ in range(episodes):
        s, _ = env.reset()
        a = act(s)
        visited = []
        done = False
        while not done:
            visited.append((s, a))
            t_total[s, a] += 1
            s2, r, term, trunc, info = env.step(a)
            a2 = act(s2)
            q_next = 0.0 if term else q[s2, a2]
            p_next = 0.0 if term else p[s2, a2]
            q[s, a] += cfg.alpha * (r + cfg.gamma * q_next - q[s, a])
            p[s, a] += cfg.alpha * (float(info["reached_goal"]) + p_next - p[s, a])
            s, a, done = s2, a2, term or trunc
        if info["reached_goal"]:
            for vs, va in visited:
                t_success[vs, va] += 1
        memory = np.divide(t_success[START], t_total[START], out=np.zeros(n_a),
                           where=t_total[START] > 0)
        curves.append(np.concatenate([q[START], p[START], memory]).tolist())
    return curves


def time_it(fn) -> float:
    start = time.perf_counter()
    fn()
    return time.perf_counter() - start


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--agents", type=int, nargs="+", default=[20, 1000])
    parser.add_argument("--episodes", type=int, default=300)
    parser.add_argument("--sigma", type=float, default=0.1)
    add_docs_flag(parser)
    args = parser.parse_args()
    cfg = SarsaConfig()
    model = TabularModel.from_gym(RoomNavigationEnv(sigma=args.sigma).P, goal=GOAL)
    report = Report("reproduce-navigation", "The navigation experiment, vectorised against "
                    "per-agent loops (`bench/reproduce_navigation.py`)", docs=args.docs)
    report.note(f"navigation, sigma={args.sigma}, {args.episodes} episodes")
    report.table("agents", "baseline", "loop s", "vectorised s", "ratio", right_from=2)
    for n in args.agents:
        baselines = {
            "textbook": lambda n: [textbook_agent(args.sigma, args.episodes, cfg,
                                                  np.random.default_rng(i)) for i in range(n)],
            "pure": lambda n: [loop_agent(model, args.episodes, cfg, random.Random(i), False)
                               for i in range(n)],
            "pure, exact": lambda n: [loop_agent(model, args.episodes, cfg, random.Random(i),
                                                 True) for i in range(n)],
        }
        for name, baseline in baselines.items():
            exact = name.endswith("exact")
            loop = time_it(lambda: baseline(n))  # noqa: B023  (called at once)
            vec = time_it(lambda: run_navigation(args.sigma, n, args.episodes, seed=0,  # noqa: B023
                                                 exact=exact))  # noqa: B023
            report.row(n, name, f"{loop:.2f}", f"{vec:.3f}", f"{loop / vec:.1f}x")
    report.save()

if __name__ == "__main__":
    main()
