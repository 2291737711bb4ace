"""The paper's navigation experiment (sections 5.1-5.2), with exact ground truth added.

`run_navigation` trains `agents` independent SARSA agents at once and records, after every
episode, each estimator's probabilities from room 0 (and the agent-averaged values of every
room). `reproduce` runs the scenarios and writes JSON, Markdown tables and PNG figures.
"""

from __future__ import annotations

import json
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from xrl_core.agents.policy import softmax_policy
from xrl_core.agents.sarsa import FinishedEpisodes, SarsaConfig, TabularModel, VectorSarsa
from xrl_core.envs.navigation import ACTIONS, GOAL, START, RoomNavigationEnv
from xrl_core.evaluation import exact_success, mse, noisy_control, pearson_matrix
from xrl_core.success import (
    estimated_distance,
    introspection_probability,
    normalised_introspection_probability,
)

R_T = 1.0
"""The reward of reaching the goal."""
R_MIN = -1.0
"""The worst return of the task (leaving the level), for the normalised introspection."""
METHOD_LETTERS = {"memory": "m", "learning": "l", "introspection": "p", "noisy": "n"}
"""The paper's lowercase method letters in its correlation figures."""
ACTION_LETTERS = {"left": "L", "right": "R", "stay": "S"}

# Tables 1 and 2 of the paper: MSE against the memory-based approach, from room 0.
PAPER_MSE = {
    "deterministic": {
        "learning": {"left": 0.0117, "right": 0.0110, "stay": 0.0178},
        "introspection": {"left": 0.0095, "right": 0.0065, "stay": 0.0083},
        "noisy": {"left": 0.0187, "right": 0.0245, "stay": 0.0226},
    },
    "stochastic": {
        "learning": {"left": 0.0153, "right": 0.0171, "stay": 0.0161},
        "introspection": {"left": 0.0058, "right": 0.0068, "stay": 0.0045},
        "noisy": {"left": 0.0271, "right": 0.0166, "stay": 0.0218},
    },
}

Curves = NDArray[np.float64]


@dataclass
class NavigationRun:
    """Per-episode curves of one scenario; arrays are (episodes, agents, actions) from room 0."""

    sigma: float
    config: SarsaConfig
    q: Curves
    memory: Curves
    learning: Curves
    exact: Curves | None
    success: NDArray[np.bool_]
    """(episodes, agents): whether each agent's episode reached the goal."""
    elapsed_s: float
    agent: VectorSarsa = field(repr=False)

    @property
    def introspection(self) -> Curves:
        return introspection_probability(self.q, R_T, self.sigma)

    @property
    def normalised(self) -> Curves:
        return normalised_introspection_probability(self.q, R_T, R_MIN, self.sigma)

    @property
    def distance(self) -> Curves:
        return estimated_distance(self.q, R_T, self.config.gamma)


def run_navigation(sigma: float, agents: int, episodes: int,
                   seed: int | np.random.Generator | None = 0,
                   config: SarsaConfig | None = None, exact: bool = True) -> NavigationRun:
    """Train `agents` SARSA agents for `episodes` episodes, recording room 0 after each."""
    config = config or SarsaConfig()
    env = RoomNavigationEnv(sigma=sigma)
    model = TabularModel.from_gym(env.P, goal=GOAL, start=START)
    # Snapshots are gathered as agents finish episodes and scattered into curves at the end.
    # The exact solutions are batched a few thousand snapshots at a time: one call per episode
    # end is call-bound, one call for the whole run allocates (and page-faults) gigabytes.
    parts: dict[str, list[NDArray[Any]]] = {k: [] for k in ("e", "i", "q", "p", "tt", "ts", "ok")}
    truths: list[NDArray[np.float64]] = []
    pending: list[NDArray[np.float64]] = []

    def solve_pending() -> None:
        if pending:
            pi = softmax_policy(np.concatenate(pending), config.tau)
            truths.append(exact_success(model.transitions, model.goal, model.terminal,
                                        pi)[:, START])
            pending.clear()

    def record(ag: VectorSarsa, r: FinishedEpisodes) -> None:
        i = r.agents
        parts["e"].append(r.episode)
        parts["i"].append(i)
        parts["q"].append(ag.q[i, START])
        parts["p"].append(ag.p[i, START])
        parts["tt"].append(ag.memory.t_total[i, START])
        parts["ts"].append(ag.memory.t_success[i, START])
        parts["ok"].append(r.success)
        if exact:
            pending.append(ag.q[i])
            if sum(len(x) for x in pending) >= 4096:
                solve_pending()

    start = time.perf_counter()
    agent = VectorSarsa(model, agents, config, seed=seed)
    agent.train(episodes, record)
    solve_pending()
    cat = {k: np.concatenate(v) for k, v in parts.items()}
    e, i = cat["e"], cat["i"]
    shape = (episodes, agents, model.n_actions)
    q, mem, learn = np.zeros(shape), np.zeros(shape), np.zeros(shape)
    success = np.zeros((episodes, agents), dtype=bool)
    q[e, i] = cat["q"]
    learn[e, i] = cat["p"]
    mem[e, i] = np.divide(cat["ts"], cat["tt"], out=np.zeros(cat["tt"].shape),
                          where=cat["tt"] > 0)
    success[e, i] = cat["ok"]
    truth = None
    if exact:
        truth = np.zeros(shape)
        truth[e, i] = np.concatenate(truths)
    elapsed = time.perf_counter() - start
    return NavigationRun(sigma, config, q, mem, learn, truth, success, elapsed, agent)


def train_navigation(sigma: float, episodes: int = 300, seed: int = 0,
                     config: SarsaConfig | None = None) -> dict[str, NDArray[Any]]:
    """One SARSA agent on the six-room task: its Q-table, P-table and memory counts."""
    model = TabularModel.from_gym(RoomNavigationEnv(sigma=sigma).P, goal=GOAL, start=START)
    agent = VectorSarsa(model, 1, config or SarsaConfig(), seed=seed)
    for _ in range(episodes):  # episode by episode, as the registered demo agents were trained
        agent.run_episode()
    return agent.agent_tables(0)


def _per_action(values: NDArray[np.float64]) -> dict[str, float]:
    return {a: float(v) for a, v in zip(ACTIONS, values, strict=True)}


def scenario_name(sigma: float) -> str:
    return {0.0: "deterministic", 0.1: "stochastic"}.get(sigma, f"sigma_{sigma:g}")


def summarise(run: NavigationRun, rng: np.random.Generator) -> dict[str, Any]:
    """The results of one scenario, as written to navigation_results.json.

    MSEs compare the agent-averaged curves, as the paper plots them and applies its noise;
    `per_agent` also gives the mean over agents of each agent's own MSE.
    """
    if run.exact is None:
        raise ValueError("summarise needs a run with exact ground truth")
    curves = {"memory": run.memory, "learning": run.learning,
              "introspection": run.introspection, "exact": run.exact}
    mean = {k: v.mean(axis=1) for k, v in curves.items()}
    mean["noisy"] = noisy_control(mean["memory"], rng)

    order = ["memory", "learning", "introspection", "noisy"]
    labels = [f"{ACTION_LETTERS[a]}_{METHOD_LETTERS[m]}" for m in order for a in ACTIONS]
    stacked = np.concatenate([mean[m].T for m in order])  # (12, episodes)

    normalised = run.normalised.mean(axis=1)
    final_episode = {k: _per_action(v[-1]) for k, v in mean.items() if k != "noisy"}
    e50 = min(50, len(run.memory)) - 1
    return {
        "sigma": run.sigma,
        "agents": run.q.shape[1],
        "episodes": run.q.shape[0],
        "mse_vs_memory": {m: _per_action(mse(mean[m], mean["memory"], axis=0))
                          for m in ("learning", "introspection", "noisy")},
        "pearson": {"labels": labels, "matrix": pearson_matrix(stacked).round(6).tolist()},
        "mse_vs_exact": {m: _per_action(mse(mean[m], mean["exact"], axis=0))
                         for m in ("memory", "learning", "introspection")},
        "final": final_episode,
        "per_agent": {
            "mse_vs_memory": {m: _per_action(mse(curves[m], run.memory, axis=0).mean(axis=0))
                              for m in ("learning", "introspection")},
            "mse_vs_exact": {m: _per_action(mse(curves[m], run.exact, axis=0).mean(axis=0))
                             for m in ("memory", "learning", "introspection")},
        },
        "normalised_introspection": {
            "r_min": R_MIN,
            "mse_vs_memory": _per_action(mse(normalised, mean["memory"], axis=0)),
            "mse_vs_exact": _per_action(mse(normalised, mean["exact"], axis=0)),
            "final": _per_action(normalised[-1]),
        },
        "memory_at_episode_50": _per_action(mean["memory"][e50]),
        "success_rate_last_50": float(run.success[-50:].mean()),
        "elapsed_s": run.elapsed_s,
    }


def repeat_statistics(sigma: float, agents: int, episodes: int,
                      seeds: list[np.random.SeedSequence],
                      config: SarsaConfig | None = None) -> dict[str, Any]:
    """Mean and standard deviation of the MSEs over independent repeats of a scenario."""
    runs = []
    for ss in seeds:
        train_seed, noise_seed = ss.spawn(2)
        run = run_navigation(sigma, agents, episodes, seed=np.random.default_rng(train_seed),
                             config=config)
        runs.append(summarise(run, np.random.default_rng(noise_seed)))

    def stats(block: str, method: str) -> dict[str, dict[str, float]]:
        values = np.array([[r[block][method][a] for a in ACTIONS] for r in runs])
        return {a: {"mean": float(values[:, j].mean()), "sd": float(values[:, j].std(ddof=1))}
                for j, a in enumerate(ACTIONS)}

    def action_mean(r: dict[str, Any], method: str) -> float:
        return float(np.mean(list(r["mse_vs_memory"][method].values())))

    return {
        "repeats": len(runs),
        "mse_vs_memory": {m: stats("mse_vs_memory", m)
                          for m in ("learning", "introspection", "noisy")},
        "mse_vs_exact": {m: stats("mse_vs_exact", m)
                         for m in ("memory", "learning", "introspection")},
        "below_noisy": {m: float(np.mean([action_mean(r, m) < action_mean(r, "noisy")
                                          for r in runs]))
                        for m in ("learning", "introspection")},
    }


def reproduce(agents: int = 20, episodes: int = 300, seed: int = 0,
              sigmas: list[float] | None = None, out: Path = Path("out/navigation"),
              plots: bool = True, repeats: int = 1,
              config: SarsaConfig | None = None,
              field_episodes: int = 50) -> dict[str, dict[str, Any]]:
    """Run each scenario and write navigation_results.json, navigation_tables.md and PNGs.

    With `repeats` > 1 each scenario is also run with that many independent seeds (the
    first is the main run) and `"repeats"` holds the spread of the MSEs. `field_episodes`
    episodes of each trained agent are scored as the service scores reported episodes
    (`"field_calibration"`, xrl_core.experiments.navigation_field).
    """
    sigmas = [0.0, 0.1] if sigmas is None else sigmas
    out.mkdir(parents=True, exist_ok=True)
    results: dict[str, dict[str, Any]] = {}
    for sigma, ss in zip(sigmas, np.random.SeedSequence(seed).spawn(len(sigmas)), strict=True):
        repeat_seeds = ss.spawn(repeats)
        train_seed, noise_seed = repeat_seeds[0].spawn(2)
        run = run_navigation(sigma, agents, episodes, seed=np.random.default_rng(train_seed),
                             config=config)
        name = scenario_name(sigma)
        results[name] = summarise(run, np.random.default_rng(noise_seed))
        if repeats > 1:
            results[name]["repeats"] = repeat_statistics(sigma, agents, episodes, repeat_seeds,
                                                         config)
        if field_episodes > 0:  # the service's field calibration
            from xrl_core.experiments.navigation_field import field_calibration

            results[name]["field_calibration"] = {
                "episodes": field_episodes,
                "methods": field_calibration(run.agent, sigma, R_T, field_episodes,
                                             np.random.default_rng(ss.spawn(1)[0]))}
        if plots:
            from xrl_core.experiments import navigation_plots

            navigation_plots.plot_scenario(run, results[name], out / f"navigation_{name}.png")
            navigation_plots.plot_correlation(results[name], name,
                                              out / f"navigation_{name}_correlation.png")
    (out / "navigation_results.json").write_text(json.dumps(results, indent=2) + "\n")
    (out / "navigation_tables.md").write_text(tables_markdown(results))
    return results


def tables_markdown(results: dict[str, dict[str, Any]]) -> str:
    """Our MSE tables beside the paper's Tables 1 and 2, plus our MSE against exact truth."""
    lines = ["# Navigation: MSE against the memory-based approach, from room 0", ""]
    names = {"learning": "Learning-based", "introspection": "Introspection-based",
             "noisy": "Noisy memory-based", "memory": "Memory-based"}
    for name, r in results.items():
        paper = PAPER_MSE.get(name)
        lines += [f"## {name} (sigma = {r['sigma']:g}; {r['agents']} agents, "
                  f"{r['episodes']} episodes)", ""]
        head = "| method | " + " | ".join(f"a_{ACTION_LETTERS[a]} ours" + (
            f" | a_{ACTION_LETTERS[a]} paper" if paper else "") for a in ACTIONS) + " |"
        lines += [head, "|" + "---|" * (1 + len(ACTIONS) * (2 if paper else 1))]
        for m in ("learning", "introspection", "noisy"):
            cells = []
            for a in ACTIONS:
                cells.append(f"{r['mse_vs_memory'][m][a]:.4f}")
                if paper:
                    cells.append(f"{paper[m][a]:.4f}")
            lines.append(f"| {names[m]} | " + " | ".join(cells) + " |")
        lines += ["", "MSE against the exact probability of success (which the paper lacks):", "",
                  "| method | " + " | ".join(f"a_{ACTION_LETTERS[a]}" for a in ACTIONS) + " |",
                  "|---|---|---|---|"]
        for m in ("memory", "learning", "introspection"):
            lines.append(f"| {names[m]} | " + " | ".join(
                f"{r['mse_vs_exact'][m][a]:.4f}" for a in ACTIONS) + " |")
        norm = r["normalised_introspection"]
        lines.append("| Introspection, normalised | " + " | ".join(
            f"{norm['mse_vs_exact'][a]:.4f}" for a in ACTIONS) + " |")
        lines += ["", "Final probabilities from room 0 (agent average, last episode):", "",
                  "| | " + " | ".join(f"a_{ACTION_LETTERS[a]}" for a in ACTIONS) + " |",
                  "|---|---|---|---|"]
        for m in ("exact", "memory", "learning", "introspection"):
            label = "Exact" if m == "exact" else names[m]
            lines.append(f"| {label} | " + " | ".join(
                f"{r['final'][m][a]:.3f}" for a in ACTIONS) + " |")
        lines.append("| Introspection, normalised | " + " | ".join(
            f"{norm['final'][a]:.3f}" for a in ACTIONS) + " |")
        if "repeats" in r:
            rep = r["repeats"]
            lines += ["", f"Over {rep['repeats']} independent seeds (mean ± sd of the MSE):", "",
                      "| method | " + " | ".join(f"a_{ACTION_LETTERS[a]}" for a in ACTIONS)
                      + " | below noisy (action mean) |", "|---|---|---|---|---|"]
            for block, methods in (("mse_vs_memory", ("learning", "introspection", "noisy")),
                                   ("mse_vs_exact", ("memory", "learning", "introspection"))):
                for m in methods:
                    label = names[m] + (" vs exact" if block == "mse_vs_exact" else "")
                    share = rep["below_noisy"].get(m) if block == "mse_vs_memory" else None
                    lines.append(f"| {label} | " + " | ".join(
                        f"{rep[block][m][a]['mean']:.4f} ± {rep[block][m][a]['sd']:.4f}"
                        for a in ACTIONS) + f" | {'' if share is None else f'{share:.0%}'} |")
        if "field_calibration" in r:
            from xrl_core.experiments.navigation_field import field_markdown

            lines += field_markdown(r, names)
        lines += ["", f"Computed in {r['elapsed_s']:.2f} s.", ""]
    return "\n".join(lines)
