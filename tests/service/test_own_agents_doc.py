"""docs/own-agents.md run as written: a tiny SB3 DQN to its first explanation over HTTP, the
PyTorch recipe on a network of an architecture the project has never seen, and the recipe for
an SB3 model whose features extractor `xrl convert sb3` refuses."""

from __future__ import annotations

import json
import os
import re
import subprocess
import sys
from pathlib import Path

import pytest
from serverkit import free_port

ROOT = Path(__file__).resolve().parents[2]
DOC = (ROOT / "docs" / "own-agents.md").read_text()


def blocks(lang: str) -> list[str]:
    return re.findall(rf"```{lang}\n(.*?)```", DOC, flags=re.S)


def env() -> dict[str, str]:
    bin_dir = str(Path(sys.executable).parent)
    return {**os.environ, "PYTHONPATH": str(ROOT), "MUJOCO_GL": "egl",
            "PATH": f"{bin_dir}:{os.environ['PATH']}", "XRL_PORT": str(free_port()),
            "XRL_API_KEYS": ""}


def test_from_an_sb3_model_to_the_first_explanation_as_written(tmp_path):
    sb3 = pytest.importorskip("stable_baselines3")
    import gymnasium as gym

    sb3.DQN("MlpPolicy", gym.make("CartPole-v1"), learning_starts=50, buffer_size=500,
            seed=0).learn(300).save(tmp_path / "model.zip")
    (script,) = blocks("bash")
    assert len([line for line in script.splitlines() if line.strip()]) <= 10
    out = subprocess.run(["bash", "-ec", "trap 'kill $(jobs -p) 2>/dev/null' EXIT\n" + script],
                         cwd=tmp_path, env=env(), capture_output=True, text=True, timeout=300)
    assert out.returncode == 0, out.stdout + out.stderr + (tmp_path / "serve.log").read_text()
    # After the converter's lines, curl prints the three answers back to back (no newline
    # between them); the explanation is the last.
    answers, text, at = [], out.stdout, out.stdout.index("\n{") + 1
    while at < len(text):
        value, at = json.JSONDecoder().raw_decode(text, at)
        answers.append(value)
        at += len(text[at:]) - len(text[at:].lstrip())
    version, answer = answers[-2], answers[-1]
    assert version["warnings"] and "never approaches r_t (100)" in version["warnings"][0]
    # A chosen action at 0% is said as such ("..., although it has only a 0% ...").
    assert re.fullmatch(r"I chose to push the cart to the (left|right)(,)? (because|although) "
                        r"it has (only )?a .*% probability of keeping the pole up\.",
                        answer["explanation"])


def test_the_pytorch_recipe_as_written(tmp_path):
    recipe = blocks("python")[0]
    out = subprocess.run([sys.executable, "-c", recipe], cwd=tmp_path, env=env(),
                         capture_output=True, text=True, timeout=300)
    assert out.returncode == 0, out.stderr
    from dbkit import empty_database
    from fastapi.testclient import TestClient
    from test_onnx_convert import register, upload

    from service.app import create_app
    from service.settings import Settings

    with TestClient(create_app(Settings(database_url=empty_database(tmp_path)))) as client:
        register(client, "mynet", [32, 32, 3], "uint8", 4)
        r = upload(client, "mynet", tmp_path / "mynet.onnx")
        assert r.status_code == 201, r.text
        img = [[[0, 128, 255]] * 32] * 32
        assert client.post("/explain", json={"agent": "mynet", "state": img}).status_code == 200


def test_an_sb3_model_with_its_own_extractor_is_refused_then_exported_as_documented(
        client, tmp_path):
    sb3 = pytest.importorskip("stable_baselines3")
    import gymnasium as gym
    import numpy as np
    import torch
    from stable_baselines3.common.torch_layers import BaseFeaturesExtractor
    from test_onnx_convert import q_values, register, upload
    from torch import nn
    from typer.testing import CliRunner

    from service.cli import app as cli

    class Squash(BaseFeaturesExtractor):
        """An extractor the converter has never seen: LayerNorm and tanh before the head."""

        def __init__(self, observation_space: gym.Space, features_dim: int = 8):
            super().__init__(observation_space, features_dim)
            self.net = nn.Sequential(nn.Linear(4, features_dim), nn.LayerNorm(features_dim),
                                     nn.Tanh())

        def forward(self, obs: torch.Tensor) -> torch.Tensor:
            return self.net(obs)

    model = sb3.DQN("MlpPolicy", gym.make("CartPole-v1"), learning_starts=50, buffer_size=500,
                    seed=0, policy_kwargs={"features_extractor_class": Squash,
                                           "net_arch": [16]})
    model.learn(200)
    model.save(tmp_path / "model.zip")
    out = CliRunner().invoke(cli, ["convert", "sb3", str(tmp_path / "model.zip"),
                                   str(tmp_path / "model.onnx")])
    assert out.exit_code == 2 and not (tmp_path / "model.onnx").exists()
    (line,) = out.stderr.strip().splitlines()
    assert "features extractor" in line and "Squash" in line, line
    assert "`xrl convert torch`" in line and "docs/own-agents.md" in line
    (recipe,) = [b for b in blocks("python") if "DQN.load" in b]
    run = subprocess.run([sys.executable, "-c", recipe], cwd=tmp_path, env=env(),
                         capture_output=True, text=True, timeout=300)
    assert run.returncode == 0, run.stderr
    register(client, "squash", [4], "float32", 2)
    r = upload(client, "squash", tmp_path / "model.onnx")
    assert r.status_code == 201, r.text
    obs = np.array([0.01, -0.2, 0.03, 0.4], dtype=np.float32)
    with torch.no_grad():
        want = model.q_net(torch.from_numpy(obs[None])).numpy()[0]
    assert q_values(client, "squash", obs) == pytest.approx(want.tolist(), abs=1e-5)
