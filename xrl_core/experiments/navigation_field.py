"""The navigation experiment's field calibration: what the service would measure.

The trained agents are deployed as robots: each runs episodes of its own softmax policy, and
every step is scored as the service scores reported episodes (`xrl_core.calibration`, which
`service.calibration.scoring` uses): the memory-based estimate from the counts as they stood
before the episode (starting from the training counts; pairs never tried are not scored),
the learning-based one from the P-table, the introspection-based one from the Q-table, each
against the episode's outcome. Beside it, the same statements against the exact probability
of success, which the field never sees.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from xrl_core.agents.policy import softmax_policy
from xrl_core.agents.sarsa import TabularModel, VectorSarsa
from xrl_core.calibration import BinSums, prequential_memory
from xrl_core.envs.navigation import GOAL, START, RoomNavigationEnv
from xrl_core.evaluation import exact_success, expected_calibration_error
from xrl_core.success import introspection_probability

METHODS = ("memory", "learning", "introspection")


def field_calibration(agent: VectorSarsa, sigma: float, r_t: float, episodes: int,
                      rng: np.random.Generator, max_steps: int = 100) -> dict[str, Any]:
    """Per method: the field's n, Brier score and ECE (against outcomes), and the ECE of the
    same statements against the exact truth."""
    env = RoomNavigationEnv(sigma=sigma)
    model = TabularModel.from_gym(env.P, goal=GOAL, start=START)
    cum = np.cumsum(model.transitions, axis=2)
    field = {m: BinSums.empty() for m in METHODS}
    stated: dict[str, list[Any]] = {m: [] for m in METHODS}
    truths: dict[str, list[Any]] = {m: [] for m in METHODS}
    n_a = model.n_actions
    for i in range(agent.n_agents):
        q, p = agent.q[i], agent.p[i]
        pi = softmax_policy(q, agent.config.tau)
        exact = exact_success(model.transitions, model.goal, model.terminal, pi).reshape(-1)
        flat, episode, success = [], [], []
        for e in range(episodes):
            s, pairs, ok = START, [], False
            for _ in range(max_steps):
                a = int(rng.choice(n_a, p=pi[s]))
                pairs.append(s * n_a + a)
                s = int(np.searchsorted(cum[s, a], rng.random() * cum[s, a, -1], side="right"))
                if model.terminal[s]:
                    ok = bool(model.goal[s])
                    break
            flat += pairs
            episode += [e] * len(pairs)
            success += [ok] * len(pairs)
        f = np.asarray(flat, np.int64)
        y = np.asarray(success, bool)
        mem, tries = prequential_memory(f, np.asarray(episode, np.int64), y,
                                        agent.memory.t_total[i].reshape(-1),
                                        agent.memory.t_success[i].reshape(-1))
        per = {"memory": (mem[tries > 0], y[tries > 0], exact[f][tries > 0]),
               "learning": (np.clip(p.reshape(-1)[f], 0, 1), y, exact[f]),
               "introspection": (introspection_probability(q.reshape(-1)[f], r_t, sigma), y,
                                 exact[f])}
        for m, (ps, ys, truth) in per.items():
            field[m] = field[m] + BinSums.of(ps, ys)
            stated[m].append(ps)
            truths[m].append(truth)
    return {m: {"n": field[m].n, "brier": field[m].brier, "ece": field[m].ece,
                "bias": field[m].bias,
                "ece_vs_exact": expected_calibration_error(np.concatenate(stated[m]),
                                                           np.concatenate(truths[m]))}
            for m in METHODS}


def field_markdown(r: dict[str, Any], names: dict[str, str]) -> list[str]:
    """The section of navigation_tables.md."""
    fc = r["field_calibration"]
    lines = ["", f"Field calibration: the trained agents as robots, "
             f"{fc['episodes']} episodes each, every step scored as the service scores "
             "reported episodes, next to the MSE against the exact truth (room 0, mean of "
             "the actions):", "",
             "| method | steps scored | Brier | ECE (outcomes) | ECE (exact truth) | "
             "MSE vs exact |", "|---|---|---|---|---|---|"]
    for m in METHODS:
        c = fc["methods"][m]
        mse_exact = np.mean(list(r["mse_vs_exact"][m].values()))
        brier = "n/a" if c["brier"] is None else f"{c['brier']:.4f}"
        ece = "n/a" if c["ece"] is None else f"{c['ece']:.4f}"
        lines.append(f"| {names[m]} | {c['n']} | {brier} | {ece} | "
                     f"{c['ece_vs_exact']:.4f} | {mse_exact:.4f} |")
    return lines
