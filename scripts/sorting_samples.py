"""The demo sorting agent's sample observations: start states of the task, as its camera sees them.

    MUJOCO_GL=egl .venv/bin/python scripts/sorting_samples.py

Writes xrl_core/demo/sorting/agent_00/samples/start-{1,2,3}.png, the first observation of
`env.reset(seed=s)` for the seeds in samples.json beside them (which names each sample).
`xrl serve --demo` registers them with the agent, and its page offers them next to the upload.
"""

from __future__ import annotations

import json
import os
import sys
from pathlib import Path

os.environ.setdefault("MUJOCO_GL", "egl")

ROOT = Path(__file__).resolve().parents[1]
SAMPLES = [{"name": "start 1", "file": "start-1.png", "seed": 0},
           {"name": "start 2", "file": "start-2.png", "seed": 1},
           {"name": "start 3", "file": "start-3.png", "seed": 2}]


def main() -> int:
    sys.path.insert(0, str(ROOT))
    import gymnasium as gym
    from PIL import Image

    import xrl_core.envs  # noqa: F401  (registers the task)
    from service.demo import SORTING_FILES

    folder = SORTING_FILES / "samples"
    folder.mkdir(exist_ok=True)
    env = gym.make("xrl/ObjectSorting-v0")
    for s in SAMPLES:
        obs, _ = env.reset(seed=s["seed"])
        Image.fromarray(obs).save(folder / str(s["file"]), format="PNG", optimize=True)
    env.close()
    (folder / "samples.json").write_text(json.dumps(SAMPLES, indent=2) + "\n")
    sys.stdout.write(f"wrote {len(SAMPLES)} samples to {folder.relative_to(ROOT)}/\n")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
