"""The paper's sorting experiment (section 5.3), with Monte-Carlo ground truth added.

`rollout_success` measures what the estimators only predict: from a saved simulator state,
take action a, then follow the agent's policy, N times, and count the successes. `run_agent`
trains one DQN agent and measures, at checkpoints, how calibrated its introspection-based
and learning-based probabilities are; `reproduce` runs many agents (resumable: one folder
per agent, finished ones are skipped), averages, smooths as the paper does, and writes
`sorting_results.json` and PNG figures.
"""

from __future__ import annotations

import json
import time
from collections.abc import Callable
from dataclasses import asdict, dataclass, replace
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from xrl_core.agents.dqn import DQNAgent, DQNConfig, EpisodeStats, train
from xrl_core.envs.sorting import ACTIONS, PERFECT_RETURN, ObjectSortingEnv, SortingState
from xrl_core.evaluation import expected_calibration_error, mse, reliability_table
from xrl_core.experiments.config import SortingSettings
from xrl_core.experiments.progress import LineReporter, Reporter
from xrl_core.success import introspection_probability, wilson_interval

Policy = Callable[[NDArray[np.uint8], np.random.Generator], int]

R_T = PERFECT_RETURN
"""R^T of the introspection-based estimate: 3, the return of a perfect episode (see docs)."""
EVAL_SEED = 1_000_000
"""Seeds of the evaluation start states, apart from every training episode's seed."""

# Section 5.3 of the paper: from the initial state, smoothed, averaged over 10 agents.
PAPER = {
    "q_grab_range": [0.25, 0.45],
    "p_grab_range": [0.5, 0.6],
    "p_grab_final": 0.59,
    "p_move_left_final": 0.38,
    "agents": 10,
    "episodes": 300,
}


def epsilon_greedy(agent: DQNAgent, epsilon: float) -> Policy:
    """The agent's policy as rollouts follow it: greedy on Q, random with prob. epsilon."""
    return lambda obs, rng: agent.act(obs, epsilon=epsilon, rng=rng)


@dataclass(frozen=True)
class RolloutResult:
    successes: int
    trials: int
    rate: float
    low: float
    high: float


def rollout_success(env: ObjectSortingEnv, state: SortingState, action: int, policy: Policy,
                    n: int, rng: np.random.Generator, z: float = 1.96) -> RolloutResult:
    """Monte-Carlo probability of success of (state, action) under `policy`, with a Wilson
    interval: restore `state`, take `action`, follow `policy` to the episode's end, n times.

    An episode cut off at the step cap counts as a failure, as in training. The simulator is
    deterministic, so the spread between rollouts comes from the policy's randomness only.
    """
    wins = 0
    for _ in range(n):
        env.set_state(state)
        obs, _, terminated, truncated, info = env.step(action)
        while not (terminated or truncated):
            obs, _, terminated, truncated, info = env.step(policy(obs, rng))
        wins += bool(info["success"])
    low, high = wilson_interval(wins, n, z)
    return RolloutResult(wins, n, wins / n, float(low), float(high))


def ground_truth(agent: DQNAgent, env: ObjectSortingEnv, seeds: list[int], rollouts: int,
                 epsilon: float, rng: np.random.Generator, r_t: float = R_T) -> dict[str, Any]:
    """Predicted and rolled-out probabilities of success for every action of each start state.

    Arrays are (states, actions): `observed` with `low`/`high`, the Q-values, and the two
    estimates `introspection` (Eq. PsBound with `r_t`) and `learning` (the P head).
    """
    policy = epsilon_greedy(agent, epsilon)
    shape = (len(seeds), agent.n_actions)
    observed, low, high = np.zeros(shape), np.zeros(shape), np.zeros(shape)
    qs, ps = np.zeros(shape), np.full(shape, np.nan)
    for i, seed in enumerate(seeds):
        obs, _ = env.reset(seed=seed)
        state = env.get_state()
        q, p = agent.values(obs[None])
        qs[i] = q[0]
        if p is not None:
            ps[i] = p[0]
        for a in range(agent.n_actions):
            res = rollout_success(env, state, a, policy, rollouts, rng)
            observed[i, a], low[i, a], high[i, a] = res.rate, res.low, res.high
    return {"observed": observed.tolist(), "low": low.tolist(), "high": high.tolist(),
            "q": qs.tolist(), "introspection": introspection_probability(qs, r_t).tolist(),
            "learning": ps.tolist()}


def calibration(predicted: NDArray[np.float64], observed: NDArray[np.float64],
                bins: int = 5) -> dict[str, Any]:
    """MSE, expected calibration error and the reliability table of one estimator."""
    pred, obs = np.asarray(predicted, float).ravel(), np.asarray(observed, float).ravel()
    keep = np.isfinite(pred)
    pred, obs = pred[keep], obs[keep]
    if len(pred) == 0:
        return {"mse": None, "ece": None, "reliability": []}
    return {"mse": float(mse(pred, obs)), "ece": float(expected_calibration_error(pred, obs, bins)),
            "reliability": [asdict(b) for b in reliability_table(pred, obs, bins)]}


def smooth(curves: NDArray[np.float64], window: int = 15, order: int = 3) -> NDArray[np.float64]:
    """Savitzky-Golay along episodes, as the paper (window 15, order 3); shorter curves get
    the longest odd window that fits, and curves under 5 points are left as they are."""
    from scipy.signal import savgol_filter

    x = np.asarray(curves, dtype=np.float64)
    n = x.shape[0]
    w = min(window, n if n % 2 else n - 1)
    if w < 5:
        return x.copy()
    return savgol_filter(x, w, min(order, w - 2), axis=0)


# -- one agent ------------------------------------------------------------------------------
def agent_folder(out: Path, index: int, nested: bool = True) -> Path:
    """Where agent `index` of a run in `out` lives: `out/agents/agent_XX` (or `out/agent_XX`)."""
    name = f"agent_{index:02d}"
    return Path(out) / "agents" / name if nested else Path(out) / name


def run_agent(index: int, seed: int, settings: SortingSettings, out: Path,
              reporter: Reporter | None = None, nested: bool = True) -> dict[str, Any]:
    """Train agent `index` and check its estimates at checkpoints; saved under `out`.

    Resumable per agent: a finished agent's `result.json` is read back instead of rerun.
    """
    reporter = reporter or Reporter()
    folder = agent_folder(out, index, nested)
    done = folder / "result.json"
    if done.exists():
        result = json.loads(done.read_text())
        if result.get("finished") and result.get("settings") == asdict(settings) and result.get(
                "base_seed") == seed:
            reporter.finish_agent(index, skipped=True)
            return result  # resumed; an agent run with other settings is trained again
    reporter.start_agent(index, settings.episodes)
    agent_seed = seed * 1000 + index
    env = ObjectSortingEnv(max_steps=settings.dqn.max_steps)
    agent = DQNAgent(settings.dqn, seed=agent_seed)
    rng = np.random.default_rng(agent_seed + 7)
    eval_seeds = [EVAL_SEED + seed * 1000 + k for k in range(settings.eval_states)]
    history: list[dict[str, Any]] = []
    checkpoints: list[dict[str, Any]] = []
    t0 = time.perf_counter()
    t_rollouts = 0.0

    def checkpoint() -> None:
        nonlocal t_rollouts
        if settings.checkpoint_every <= 0 or settings.eval_states <= 0:
            return
        reporter.phase(index, f"rollouts at episode {agent.episodes}")
        t = time.perf_counter()
        gt = ground_truth(agent, env, eval_seeds, settings.rollouts, settings.rollout_epsilon,
                          rng, settings.r_t)
        t_rollouts += time.perf_counter() - t
        checkpoints.append({"episode": agent.episodes, "epsilon": agent.epsilon, **gt})
        reporter.phase(index, "")

    def on_episode(stats: EpisodeStats) -> None:
        history.append(asdict(stats))
        reporter.episode(index, stats)
        every = settings.checkpoint_every
        if every > 0 and (stats.episode % every == 0 or stats.episode == settings.episodes):
            checkpoint()

    reporter.phase(index, "warm-up")
    train(agent, env, 0, seed=agent_seed)  # warm-up only
    checkpoint()
    train(agent, env, settings.episodes, seed=agent_seed, on_episode=on_episode)
    env.close()
    elapsed = time.perf_counter() - t0
    result = {"index": index, "seed": agent_seed, "base_seed": seed,
              "settings": asdict(settings), "episodes": settings.episodes,
              "finished": True, "elapsed_s": elapsed, "rollout_s": t_rollouts,
              "env_steps": agent.steps, "history": history, "checkpoints": checkpoints}
    agent.save(folder, extra={"r_t": settings.r_t, "task": "xrl/ObjectSorting-v0"})
    done.write_text(json.dumps(result))
    reporter.finish_agent(index)
    return result


# -- many agents ----------------------------------------------------------------------------
def aggregate(results: list[dict[str, Any]], settings: SortingSettings) -> dict[str, Any]:
    """Average over agents, smooth like the paper, and score the estimates against rollouts."""
    q0 = np.array([[h["q0"] for h in r["history"]] for r in results])  # (agents, E, A)
    p_intro = introspection_probability(q0, settings.r_t)
    have_p = all(h["p0"] is not None for r in results for h in r["history"])
    p_learn = np.array([[h["p0"] for h in r["history"]] for r in results]) if have_p else None
    ret = np.array([[h["ret"] for h in r["history"]] for r in results])
    succ = np.array([[h["success"] for h in r["history"]] for r in results], dtype=float)
    length = np.array([[h["length"] for h in r["history"]] for r in results], dtype=float)
    curves: dict[str, Any] = {
        "q_values": q0.mean(axis=0), "introspection": p_intro.mean(axis=0),
        "learning": None if p_learn is None else p_learn.mean(axis=0),
    }
    # Smoothing can overshoot [0, 1] a little; probabilities stay probabilities.
    out_curves = {k: None if v is None else {
        "raw": v.tolist(),
        "smoothed": (smooth(v) if k == "q_values" else np.clip(smooth(v), 0, 1)).tolist()}
        for k, v in curves.items()}

    checkpoints = []
    n_ck = min(len(r["checkpoints"]) for r in results)
    for c in range(n_ck):
        per = [r["checkpoints"][c] for r in results]
        observed = np.array([p["observed"] for p in per])  # (agents, states, A)
        entry = {"episode": per[0]["episode"],
                 "observed_mean": observed.mean(axis=(0, 1)).tolist(),
                 "observed_sd": observed.std(axis=(0, 1)).tolist()}
        for method in ("introspection", "learning"):
            pred = np.array([p[method] for p in per], dtype=float)
            entry[f"{method}_mean"] = np.nanmean(pred, axis=(0, 1)).tolist() if np.isfinite(
                pred).any() else None
            entry[method] = calibration(pred, observed)
        checkpoints.append(entry)

    def pooled(method: str, which: slice) -> dict[str, Any]:
        pred = [np.array(r["checkpoints"][c][method], dtype=float)
                for r in results for c in range(n_ck)[which]]
        obs = [np.array(r["checkpoints"][c]["observed"]) for r in results
               for c in range(n_ck)[which]]
        if not pred:
            return calibration(np.array([]), np.array([]))
        return calibration(np.concatenate([p.ravel() for p in pred]),
                           np.concatenate([o.ravel() for o in obs]))

    final = q0.mean(axis=0)[-1]
    final_p = p_intro.mean(axis=0)[-1]
    sm_q, sm_p = smooth(q0.mean(axis=0)), np.clip(smooth(p_intro.mean(axis=0)), 0, 1)
    return {
        "actions": list(ACTIONS),
        "agents": len(results),
        "episodes": settings.episodes,
        "settings": asdict(settings),
        "r_t": settings.r_t,
        "curves": out_curves,
        "return": {"raw": ret.mean(axis=0).tolist(), "smoothed": smooth(ret.mean(axis=0)).tolist()},
        "success_rate": succ.mean(axis=0).tolist(),
        "episode_length": length.mean(axis=0).tolist(),
        "checkpoints": checkpoints,
        "calibration": {"final": {m: pooled(m, slice(-1, None))
                                  for m in ("introspection", "learning")},
                        "all_checkpoints": {m: pooled(m, slice(None))
                                            for m in ("introspection", "learning")}},
        "summary": {
            "q_final": dict(zip(ACTIONS, final.tolist(), strict=True)),
            "p_introspection_final": dict(zip(ACTIONS, final_p.tolist(), strict=True)),
            "q_smoothed_range": {a: [float(sm_q[:, i].min()), float(sm_q[:, i].max())]
                                 for i, a in enumerate(ACTIONS)},
            "p_smoothed_range": {a: [float(sm_p[:, i].min()), float(sm_p[:, i].max())]
                                 for i, a in enumerate(ACTIONS)},
            "success_rate_last_10pc": float(succ[:, -max(1, settings.episodes // 10):].mean()),
            "elapsed_s": float(sum(r["elapsed_s"] for r in results)),
            "rollout_s": float(sum(r["rollout_s"] for r in results)),
            "env_steps": int(sum(r["env_steps"] for r in results)),
        },
        "paper": PAPER,
    }


def reproduce(agents: int = 10, episodes: int = 300, seed: int = 0,
              out: Path | str = "out/sorting", settings: SortingSettings | None = None,
              reporter: Reporter | None = None, plots: bool = True,
              workers: int = 1) -> dict[str, Any]:
    """Run (or resume) the sorting experiment and write `sorting_results.json` and figures;
    `workers` > 1 trains that many agents at a time, in separate processes."""
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    settings = replace(settings or SortingSettings(), episodes=episodes)
    if workers > 1:
        # Agents are independent: train the unfinished ones in parallel processes, then read
        # every result back below (run_agent skips finished agents).
        import multiprocessing as mp
        from concurrent.futures import ProcessPoolExecutor

        with ProcessPoolExecutor(workers, mp_context=mp.get_context("spawn")) as pool:
            jobs = [pool.submit(run_agent, k, seed, settings, out, LineReporter())
                    for k in range(agents)]
            for job in jobs:
                job.result()
    results = [run_agent(k, seed, settings, out, reporter) for k in range(agents)]
    summary = aggregate(results, settings)
    summary["seed"] = seed
    (out / "sorting_results.json").write_text(json.dumps(summary, indent=1))
    if plots:
        from xrl_core.experiments.sorting_plots import plot_results

        summary["figures"] = plot_results(summary, out)
        (out / "sorting_results.json").write_text(json.dumps(summary, indent=1))
    return summary


def train_agents(agents: int, episodes: int, seed: int, out: Path | str,
                 config: DQNConfig | None = None,
                 reporter: Reporter | None = None) -> list[dict[str, Any]]:
    """`xrl train sorting`: train agents without checkpoint rollouts, saved under `out`."""
    settings = SortingSettings(episodes=episodes, checkpoint_every=0,
                               dqn=config or DQNConfig())
    return [run_agent(k, seed, settings, Path(out), reporter, nested=False)
            for k in range(agents)]
