"""The sorting seed sweep (docs/sorting.md, "Seed sweep"): the smallest departure from the paper,
then the DQN remedies added one at a time, each configuration on seeds 0-9 x 300 episodes.

    MUJOCO_GL=egl nice -n 19 .venv/bin/python scripts/sorting_sweep.py run [--plan default]
    .venv/bin/python scripts/sorting_sweep.py report        # table, JSON and figures

`run` trains one agent at a time in the order of PLAN (the most informative comparisons first)
and writes each finished run to docs/sorting/sweep/CONFIG/seed_S.json at once; started again,
it skips the runs already there (with the same configuration), so it can be stopped at any
time. Agents are saved under out/sorting-sweep/CONFIG/seed_S (not committed). `report` reads
whatever has finished, prints the table docs/sorting.md quotes and writes it, with a summary
per seed, to docs/sorting/sweep.json, and one figure of per-seed success curves per
configuration.
"""

from __future__ import annotations

import argparse
import json
import time
from dataclasses import asdict, replace
from pathlib import Path
from typing import Any

from xrl_core.agents.config import DQNConfig

EPISODES = 300
SEEDS = list(range(10))
WINDOW, SHARE = 50, 0.8
"""A seed learns if it sorts all six objects in at least 80% of its last 50 episodes."""
DOCS = Path(__file__).resolve().parents[1] / "docs" / "sorting"
RESULTS = DOCS / "sweep"

PAPER = DQNConfig()
SMALLEST = replace(PAPER, head="linear", memory_size=20000, batch_size=32, train_every=2,
                   target_sync=500)
"""The smallest departure found before (issue 29): a linear head, a replay memory of 20,000,
a target network synced every 500 updates, 16 replayed transitions a step (32 every 2)."""
DOUBLE = replace(SMALLEST, double=True)
NSTEP = replace(DOUBLE, n_step=3)
SCHEDULE = replace(NSTEP, exploration_episodes=150, epsilon_min=0.05)
"""Epsilon from 1 to 0.05 linearly over 150 episodes, instead of 0.9995 a step (below 0.1 by
about episode 70), then 0.05."""
BONUS = replace(SCHEDULE, count_bonus=0.03)
WARMUP = replace(BONUS, warmup_steps=5000)
PER = replace(WARMUP, prioritized=True)
DUELING = replace(PER, dueling=True)
CONFIGS: dict[str, DQNConfig] = {
    "smallest": SMALLEST, "+double": DOUBLE, "+n-step": NSTEP, "+schedule": SCHEDULE,
    "+bonus": BONUS, "+warmup": WARMUP, "+per": PER, "+dueling": DUELING,
}
"""Each configuration is the one before it plus one remedy (cumulative, in this order)."""
# The known failures of the smallest departure (seeds 1, 2 and 4 in 200 episodes) come first:
# whether a remedy rescues them is the question; seeds 0 and 3 learned without one.
SEED_ORDER = [1, 4, 2, 0, 3, 5, 6, 7, 8, 9]
PLANS: dict[str, list[tuple[str, int]]] = {
    "default": ([("+schedule", s) for s in SEED_ORDER]
                + [("smallest", s) for s in SEED_ORDER]
                + [(c, s) for c in ("+bonus", "+double", "+n-step", "+warmup", "+per",
                                    "+dueling") for s in SEED_ORDER]),
}
"""Which (configuration, seed) runs, in which order: the cumulative candidate the issue names
(smallest departure + Double DQN + n-step + the schedule) on all seeds first, then the
smallest departure itself at 300 episodes, then the other steps of the chain."""


def result_path(config: str, seed: int) -> Path:
    return RESULTS / config.lstrip("+") / f"seed_{seed}.json"


def same_config(saved: dict[str, Any], config: DQNConfig) -> bool:
    """Whether a saved run used `config`; fields added since it ran must be at their defaults."""
    defaults = asdict(DQNConfig())
    return all(saved.get(k, defaults[k]) == v for k, v in asdict(config).items())


def learned(success: list[bool]) -> bool:
    last = success[-WINDOW:]
    return len(success) >= WINDOW and sum(last) >= SHARE * WINDOW


def run_one(name: str, seed: int, out: Path) -> dict[str, Any] | None:
    """Train CONFIGS[name] on `seed` unless its result is already written; returns it."""
    from xrl_core.experiments.progress import LineReporter
    from xrl_core.experiments.sorting import train_agents

    config = CONFIGS[name]
    path = result_path(name, seed)
    if path.exists() and same_config(json.loads(path.read_text())["config"], config):
        return None
    t0 = time.perf_counter()
    # The seeding of scripts/sorting_ablation.py: agent seed 1000 * seed.
    [result] = train_agents(1, EPISODES, seed, out / name.lstrip("+") / f"seed_{seed}",
                            config=config, reporter=LineReporter(every=25))
    history = result["history"]
    success = [bool(h["success"]) for h in history]
    summary = {
        "config_name": name, "seed": seed, "agent_seed": result["seed"],
        "config": asdict(config), "episodes": len(history),
        "learned": learned(success), "successes_last_50": sum(success[-WINDOW:]),
        "successes": sum(success),
        "first_success": next((h["episode"] for h in history if h["success"]), None),
        "env_steps": result["env_steps"], "elapsed_s": round(time.perf_counter() - t0, 1),
        "success": [int(s) for s in success],
        "return": [round(h["ret"], 3) for h in history],
        "length": [h["length"] for h in history],
        "ineffective": [h["ineffective"] for h in history],
        "epsilon": [round(h["epsilon"], 4) for h in history],
        "q0_last_20": [round(sum(h["q0"][a] for h in history[-20:]) / 20, 4) for a in range(4)],
    }
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(json.dumps(summary))
    return summary


def run(plan: str, out: Path) -> None:
    for name, seed in PLANS[plan]:
        print(f"{time.strftime('%H:%M:%S')} {name} seed {seed}: start", flush=True)
        summary = run_one(name, seed, out)
        if summary is None:
            print(f"  {name} seed {seed}: already done", flush=True)
            continue
        print(f"{time.strftime('%H:%M:%S')} {name} seed {seed}: learned={summary['learned']} "
              f"last50={summary['successes_last_50']} first={summary['first_success']} "
              f"{summary['elapsed_s']} s", flush=True)


# -- the report -----------------------------------------------------------------------------
def load_results() -> dict[str, dict[int, dict[str, Any]]]:
    found: dict[str, dict[int, dict[str, Any]]] = {}
    for name, config in CONFIGS.items():
        for seed in SEEDS:
            path = result_path(name, seed)
            if path.exists():
                r = json.loads(path.read_text())
                if same_config(r["config"], config):
                    found.setdefault(name, {})[seed] = r
    return found


def departures(config: DQNConfig) -> dict[str, Any]:
    """The fields in which a configuration differs from the paper's settings."""
    paper = asdict(PAPER)
    return {k: v for k, v in asdict(config).items() if paper[k] != v}


def table(found: dict[str, dict[int, dict[str, Any]]]) -> str:
    head = "| configuration | " + " | ".join(f"seed {s}" for s in SEEDS) + " | learned |"
    rows = [head, "|" + "---|" * (len(SEEDS) + 2)]
    for name in CONFIGS:
        runs = found.get(name, {})
        if not runs:
            continue
        cells = []
        for s in SEEDS:
            r = runs.get(s)
            if r is None:
                cells.append("not run")
            else:
                mark = "**" if r["learned"] else ""
                first = r["first_success"] if r["first_success"] is not None else "-"
                cells.append(f"{mark}{r['successes_last_50']}/50{mark} ({first})")
        n_learned = sum(r["learned"] for r in runs.values())
        rows.append(f"| {name} | " + " | ".join(cells) + f" | {n_learned} of {len(runs)} |")
    return "\n".join(rows)


def plot(name: str, runs: dict[int, dict[str, Any]], path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import numpy as np

    fig, ax = plt.subplots(figsize=(7, 3.6))
    for seed, r in sorted(runs.items()):
        s = np.array(r["success"], dtype=float)
        rolling = np.convolve(s, np.ones(WINDOW), "valid") / WINDOW
        ax.plot(np.arange(WINDOW, len(s) + 1), rolling, label=f"seed {seed}")
    ax.axhline(SHARE, color="grey", ls="--", lw=0.8)
    ax.set(xlim=(0, EPISODES), ylim=(-0.02, 1.02), xlabel="episode",
           ylabel=f"success rate, last {WINDOW} episodes", title=f"{name}: per-seed success")
    ax.legend(fontsize=7, ncol=2, loc="upper left")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def report() -> None:
    found = load_results()
    summary = {
        "criterion": f"sorts all six objects in at least {SHARE:.0%} of its last {WINDOW} "
                     f"of {EPISODES} episodes",
        "configs": {name: {"departures_from_paper": departures(CONFIGS[name]),
                           "seeds_run": sorted(found.get(name, {})),
                           "seeds_learned": sorted(s for s, r in found.get(name, {}).items()
                                                   if r["learned"]),
                           "per_seed": {s: {k: r[k] for k in ("learned", "successes_last_50",
                                                              "successes", "first_success",
                                                              "env_steps", "elapsed_s",
                                                              "q0_last_20")}
                                        for s, r in sorted(found.get(name, {}).items())}}
                    for name in CONFIGS},
        "not_run": [f"{n} seed {s}" for n in CONFIGS for s in SEEDS if s not in found.get(n, {})],
    }
    summary["table"] = table(found).splitlines()
    (DOCS / "sweep.json").write_text(json.dumps(summary, indent=1))
    for name, runs in found.items():
        plot(name, runs, DOCS / f"sweep_{name.lstrip('+')}.png")
    print(table(found))


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    sub = parser.add_subparsers(dest="command", required=True)
    run_p = sub.add_parser("run", help="train the plan's runs not yet written, one at a time")
    run_p.add_argument("--plan", choices=sorted(PLANS), default="default")
    run_p.add_argument("--out", type=Path, default=Path("out/sorting-sweep"))
    sub.add_parser("report", help="table, JSON and figures from the finished runs")
    args = parser.parse_args()
    if args.command == "run":
        run(args.plan, args.out)
    else:
        report()


if __name__ == "__main__":
    main()
