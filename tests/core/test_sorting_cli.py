"""The `xrl train sorting` command, run for real on a tiny budget."""

import os

os.environ.setdefault("MUJOCO_GL", "egl")

import json  # noqa: E402

from typer.testing import CliRunner  # noqa: E402

from xrl_core.cli import app  # noqa: E402


def test_train_sorting_writes_a_loadable_agent(tmp_path):
    result = CliRunner().invoke(app, ["train", "sorting", "--agents", "1", "--episodes", "2",
                                      "--warmup", "30", "--max-steps", "18",
                                      "--out", str(tmp_path)])
    assert result.exit_code == 0, result.output
    folder = tmp_path / "agent_00"
    meta = json.loads((folder / "agent.json").read_text())
    assert meta["episodes"] == 2 and meta["config"]["warmup_steps"] == 30
    assert (folder / "weights.safetensors").stat().st_size > 100_000
    assert "agent 0:" in result.output
