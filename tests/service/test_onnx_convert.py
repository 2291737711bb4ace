"""The converters end to end: an SB3 DQN zip, an sb3-contrib QR-DQN zip, an agent of
`xrl train sorting`, and a torch network of an architecture the project has never seen, each
converted to ONNX, uploaded with the probes the converter wrote, and explained with the
Q-values of the source framework."""

from __future__ import annotations

import json
import os
from pathlib import Path
from typing import Any

import numpy as np
import pytest
import torch
from service_helpers import messages
from torch import nn
from typer.testing import CliRunner

from service.cli import app as cli
from service.demo import SORTING_FILES, sorting_agent
from xrl_core.agents.networks import MLP, weights_to_bytes
from xrl_core.convert.torch_export import export, write

os.environ.setdefault("MUJOCO_GL", "egl")


def register(client: Any, name: str, shape: list[int], dtype: str, n_actions: int) -> None:
    r = client.post("/v1/agents", json={
        "name": name, "goal": "reaching the goal",
        "actions": [{"id": f"a{i}", "phrase": f"take action {i}"} for i in range(n_actions)],
        "observation": {"type": "box", "shape": shape, "dtype": dtype}, "r_t": 1.0,
        "gamma": 0.99})
    assert r.status_code == 201, r.text


def upload(client: Any, name: str, onnx_path: Path, **form: str) -> Any:
    probes = onnx_path.with_suffix(".probes.json").read_text()
    return client.post(f"/v1/agents/{name}/versions/network",
                       data={"architecture": "onnx", "probes": probes, **form},
                       files={"model": ("m.onnx", onnx_path.read_bytes(), "application/x")})


def q_values(client: Any, name: str, obs: np.ndarray) -> list[float]:
    r = client.post("/explain", json={"agent": name, "state": obs.tolist()})
    assert r.status_code == 200, r.text
    return [a["q_value"] for a in r.json()["actions"]]


def test_an_sb3_mlp_dqn_with_tanh_is_converted_and_explained(client, tmp_path):
    sb3 = pytest.importorskip("stable_baselines3")
    import gymnasium as gym

    model = sb3.DQN("MlpPolicy", gym.make("CartPole-v1"), learning_starts=50, buffer_size=500,
                    seed=0, policy_kwargs={"net_arch": [16, 16], "activation_fn": nn.Tanh})
    model.learn(300)
    model.save(tmp_path / "model.zip")
    out = CliRunner().invoke(cli, ["convert", "sb3", str(tmp_path / "model.zip"),
                                   str(tmp_path / "agent.onnx")])
    assert out.exit_code == 0, out.output
    assert "MlpPolicy, Tanh" in out.output and "Box shape [4] float32" in out.output
    register(client, "cartpole", [4], "float32", 2)
    r = upload(client, "cartpole", tmp_path / "agent.onnx")
    assert r.status_code == 201, r.text
    obs = np.array([0.01, -0.2, 0.03, 0.4], dtype=np.float32)
    with torch.no_grad():
        want = model.q_net(torch.from_numpy(obs[None])).numpy()[0]
    assert q_values(client, "cartpole", obs) == pytest.approx(want.tolist(), abs=1e-5)


def test_an_sb3_contrib_qrdqn_is_served_with_the_mean_of_its_quantiles(client, tmp_path):
    contrib = pytest.importorskip("sb3_contrib")
    import gymnasium as gym

    model = contrib.QRDQN("MlpPolicy", gym.make("CartPole-v1"), learning_starts=50,
                          buffer_size=500, seed=0,
                          policy_kwargs={"net_arch": [16], "n_quantiles": 7})
    model.learn(300)
    model.save(tmp_path / "qr.zip")
    out = CliRunner().invoke(cli, ["convert", "sb3", str(tmp_path / "qr.zip"),
                                   str(tmp_path / "qr.onnx")])
    assert out.exit_code == 0, out.output
    assert "QR-DQN, MlpPolicy, ReLU, mean of 7 quantiles" in out.output
    register(client, "qr", [4], "float32", 2)
    r = upload(client, "qr", tmp_path / "qr.onnx")
    assert r.status_code == 201, r.text
    obs = np.array([[0.01, -0.2, 0.03, 0.4], [-0.5, 1.0, 0.1, -0.7]], dtype=np.float32)
    with torch.no_grad():
        quantiles = model.policy.quantile_net(torch.from_numpy(obs))
    assert quantiles.shape == (2, 7, 2)
    want = quantiles.mean(dim=1).numpy()
    assert not np.allclose(want, quantiles[:, 0].numpy())  # the mean, not one quantile
    for x, q in zip(obs, want, strict=True):
        assert q_values(client, "qr", x) == pytest.approx(q.tolist(), abs=1e-5)


def test_an_sb3_cnn_dqn_takes_the_robots_hwc_images(client, tmp_path):
    sb3 = pytest.importorskip("stable_baselines3")
    import gymnasium as gym
    from gymnasium import spaces

    class Camera(gym.Env):
        observation_space = spaces.Box(0, 255, (36, 36, 3), np.uint8)
        action_space = spaces.Discrete(3)

        def reset(self, seed=None, options=None):
            super().reset(seed=seed)
            self.t = 0
            return self.np_random.integers(0, 256, (36, 36, 3), dtype=np.uint8), {}

        def step(self, a):
            self.t += 1
            obs = self.np_random.integers(0, 256, (36, 36, 3), dtype=np.uint8)
            return obs, float(a == 1), self.t >= 10, False, {}

    model = sb3.DQN("CnnPolicy", Camera(), learning_starts=20, buffer_size=100, seed=0,
                    policy_kwargs={"features_extractor_kwargs": {"features_dim": 32}})
    model.learn(60)
    model.save(tmp_path / "cnn.zip")
    out = CliRunner().invoke(cli, ["convert", "sb3", str(tmp_path / "cnn.zip"),
                                   str(tmp_path / "cnn.onnx")])
    assert out.exit_code == 0, out.output
    assert "Box shape [36, 36, 3] uint8" in out.output
    register(client, "camera", [36, 36, 3], "uint8", 3)
    assert upload(client, "camera", tmp_path / "cnn.onnx").status_code == 201
    img = np.random.default_rng(2).integers(0, 256, (36, 36, 3)).astype(np.uint8)
    with torch.no_grad():
        x, _ = model.policy.obs_to_tensor(img.transpose(2, 0, 1)[None])
        want = model.q_net(x).numpy()[0]
    assert q_values(client, "camera", img) == pytest.approx(want.tolist(), abs=1e-5)


def test_convert_dqn_exports_a_sorting_agent(client, tmp_path):
    out = CliRunner().invoke(cli, ["convert", "dqn", str(SORTING_FILES),
                                   str(tmp_path / "sorting.onnx")])
    assert out.exit_code == 0, out.output
    assert client.post("/v1/agents", json=sorting_agent().model_dump(mode="json")).status_code \
        == 201
    r = upload(client, "sorting", tmp_path / "sorting.onnx")
    assert r.status_code == 201, r.text
    assert set(r.json()["methods"]) == {"introspection", "learning"}
    meta = json.loads((SORTING_FILES / "agent.json").read_text())
    r = client.post("/v1/agents/sorting/versions/network", data={
        "architecture": meta["architecture"], "spec": json.dumps(meta["spec"])},
        files={"weights": ("w", (SORTING_FILES / "weights.safetensors").read_bytes(), "x")})
    assert r.status_code == 201, r.text
    img = np.random.default_rng(3).integers(0, 256, (64, 64, 3)).astype(np.uint8)
    a = client.post("/explain", json={"agent": "sorting", "version": 1, "state": img.tolist()})
    b = client.post("/explain", json={"agent": "sorting", "version": 2, "state": img.tolist()})
    assert a.json()["actions"] == b.json()["actions"]


class NeverSeen(nn.Module):
    """A CNN with padding and strides, LayerNorm and tanh: no architecture of the project."""

    def __init__(self, n_actions: int = 3):
        super().__init__()
        self.conv = nn.Sequential(nn.Conv2d(3, 6, 5, stride=2, padding=2), nn.Tanh(),
                                  nn.Conv2d(6, 8, 3, stride=2, padding=1), nn.Tanh(),
                                  nn.Flatten())
        self.head = nn.Sequential(nn.Linear(8 * 8 * 8, 32), nn.LayerNorm(32), nn.Tanh(),
                                  nn.Linear(32, n_actions))

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        return self.head(self.conv(x))


def test_a_torch_network_of_an_unseen_architecture_via_export(client, tmp_path):
    torch.manual_seed(0)
    net = NeverSeen().eval()
    model, probes = export(net, (32, 32, 3), "uint8", divide_by=255, channels_first=True)
    write(tmp_path / "never.onnx", model, probes)
    register(client, "never", [32, 32, 3], "uint8", 3)
    assert upload(client, "never", tmp_path / "never.onnx").status_code == 201
    img = np.random.default_rng(4).integers(0, 256, (32, 32, 3)).astype(np.uint8)
    with torch.no_grad():
        want = net(torch.from_numpy(img[None]).permute(0, 3, 1, 2).float() / 255).numpy()[0]
    assert q_values(client, "never", img) == pytest.approx(want.tolist(), abs=1e-5)


def test_a_tanh_mlp_uploaded_as_mlp_is_caught_by_its_probes(client):
    """The known `mlp` architecture has ReLU: probes computed with tanh refuse the upload."""
    torch.manual_seed(0)
    relu = MLP(4, 2, hidden=[16])
    tanh = nn.Sequential(nn.Flatten(), nn.Linear(4, 16), nn.Tanh(), nn.Linear(16, 2))
    tanh[1].load_state_dict(relu.trunk[1].state_dict())
    tanh[3].load_state_dict(relu.q_out.state_dict())
    _, probes = export(tanh, (4,))
    register(client, "pole", [4], "float32", 2)
    r = client.post("/v1/agents/pole/versions/network", data={
        "architecture": "mlp", "spec": json.dumps({"n_inputs": 4, "n_actions": 2,
                                                   "hidden": [16]}),
        "probes": json.dumps(probes)},
        files={"weights": ("w", weights_to_bytes(relu), "x")})
    assert r.status_code == 422
    assert "probes: the served model differs from the probes by up to" in messages(r)
