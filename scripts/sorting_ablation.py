"""Which of the learning sorting variant's departures from the paper are needed: each run
takes one of them back to the paper's setting (docs/sorting.md, "Which departures are needed").

    MUJOCO_GL=egl .venv/bin/python scripts/sorting_ablation.py RUN [--out out/sorting-ablation]

RUN is one of RUNS below; each trains 1 agent x 200 episodes (resumable: a finished agent is
read back) and writes its agent and a summary.json under OUT/RUN. About 16 minutes of one core
on a quiet machine, over 40 on a shared one.
"""

from __future__ import annotations

import argparse
import json
from dataclasses import asdict, replace
from pathlib import Path

from xrl_core.agents.config import DQNConfig
from xrl_core.experiments.sorting import train_agents

PAPER = DQNConfig()
VARIANT = replace(PAPER, head="linear", memory_size=20000, batch_size=32, train_every=2,
                  target_sync=500, epsilon_min=0.1)
"""The variant that learns: a linear head, a replay memory of 20,000, a target network, an
epsilon floor and a batch of 32 every 2 steps."""
RUNS = {
    "variant-seed1": (VARIANT, 1),
    "no-floor": (replace(VARIANT, epsilon_min=0.0), 0),
    "no-floor-seed2": (replace(VARIANT, epsilon_min=0.0), 2),
    "no-floor-seed3": (replace(VARIANT, epsilon_min=0.0), 3),
    "no-floor-seed1": (replace(VARIANT, epsilon_min=0.0), 1),
    "no-floor-seed4": (replace(VARIANT, epsilon_min=0.0), 4),
    "no-memory": (replace(VARIANT, memory_size=128), 0),
    "no-target": (replace(VARIANT, target_sync=0), 0),
    "no-linear": (replace(VARIANT, head="softmax"), 0),
    "memory-and-replay": (replace(PAPER, memory_size=20000, batch_size=32, train_every=2), 0),
}
SLOW_DECAY = replace(VARIANT, epsilon_min=0.0, epsilon_decay=0.9997)
"""The smallest departure with epsilon decaying more slowly (0.1 after about 7,700 steps
rather than 4,600): more random sorts before the greedy policy takes over."""
RUNS.update({f"slow-decay-seed{seed}": (SLOW_DECAY, seed) for seed in range(5)})


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("run", choices=sorted(RUNS))
    parser.add_argument("--out", type=Path, default=Path("out/sorting-ablation"))
    args = parser.parse_args()
    config, seed = RUNS[args.run]
    out = args.out / args.run
    [result] = train_agents(1, 200, seed, out, config=config)
    history = result["history"]
    success = [h["success"] for h in history]
    summary = {
        "name": args.run, "seed": seed, "config": asdict(config),
        "successes_per_50": [sum(success[i:i + 50]) for i in range(0, len(success), 50)],
        "first_success": next((h["episode"] for h in history if h["success"]), None),
        "q0_last20": [sum(h["q0"][a] for h in history[-20:]) / 20 for a in range(4)],
        "ineffective_share_last20": sum(h["ineffective"] / h["length"]
                                        for h in history[-20:]) / 20,
        "elapsed_s": result["elapsed_s"],
    }
    (out / "summary.json").write_text(json.dumps(summary, indent=1))
    print(json.dumps(summary))


if __name__ == "__main__":
    main()
