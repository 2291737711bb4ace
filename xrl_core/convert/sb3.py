"""A Stable-Baselines3 DQN zip (MlpPolicy, CnnPolicy) into ONNX, without unpickling anything.

SB3's `model.save` writes a zip: `data` (JSON; objects that JSON cannot hold are pickled, but
each such entry also carries readable fields: a space's `dtype` and `_shape`, a class's
name), `policy.pth` (the policy's state dict, read with `torch.load(weights_only=True)`) and
a few more. The Q-network is rebuilt here from the tensors' names and shapes and the readable
fields (SB3's `create_mlp` and `NatureCNN`), then exported with the preprocessing SB3 applies
(images divided by 255; images SB3 stored channels first taken as the robot's (H, W, C)).
"""

from __future__ import annotations

import ast
import io
import json
import re
import zipfile
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import torch
from torch import nn

ACTIVATIONS: dict[str, type[nn.Module]] = {
    "ReLU": nn.ReLU, "Tanh": nn.Tanh, "ELU": nn.ELU, "LeakyReLU": nn.LeakyReLU,
    "SiLU": nn.SiLU, "GELU": nn.GELU, "Sigmoid": nn.Sigmoid, "Softplus": nn.Softplus,
}


class NotConvertible(ValueError):
    """The zip is not a DQN this converter can rebuild; the message says why."""


@dataclass
class SB3Model:
    """What the zip says: the network, the spaces, and how observations reach the network."""

    net: nn.Module
    obs_shape: tuple[int, ...]
    """The observation as the robot's environment gives it (what the agent registers)."""
    obs_dtype: str
    n_actions: int
    divide_by: float
    channels_first: bool
    """The graph transposes (H, W, C) observations into the (C, H, W) the network takes."""
    policy: str
    activation: str


def _readable(entry: Any, key: str) -> Any:
    if not isinstance(entry, dict) or key not in entry:
        return None
    return entry[key]


def _class_name(text: Any) -> str | None:
    m = re.search(r"<class '([\w.]+)'>", str(text or ""))
    return m.group(1).rsplit(".", 1)[-1] if m else None


def _mlp(weights: dict[str, torch.Tensor], prefix: str, act: type[nn.Module]) -> nn.Sequential:
    """SB3's create_mlp: Linear (+ activation) per hidden layer, a plain Linear last."""
    idx = sorted({int(k[len(prefix):].split(".")[0]) for k in weights if k.startswith(prefix)})
    layers: list[nn.Module] = []
    for n, i in enumerate(idx):
        w = weights[f"{prefix}{i}.weight"]
        while len(layers) < i:
            layers.append(act())
        layer = nn.Linear(w.shape[1], w.shape[0])
        layers.append(layer)
        if n == len(idx) - 1 and i != len(layers) - 1:
            raise NotConvertible(f"unexpected layer numbering under {prefix!r}: {idx}")
    return nn.Sequential(*layers)


class _MlpQ(nn.Module):
    def __init__(self, q_net: nn.Sequential):
        super().__init__()
        self.q_net = q_net

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        return self.q_net(x.flatten(1))


class _CnnQ(nn.Module):
    """NatureCNN (Mnih et al., 2015) then the q_net MLP, as SB3's CnnPolicy builds them."""

    def __init__(self, w: dict[str, torch.Tensor], q_net: nn.Sequential, act: type[nn.Module]):
        super().__init__()
        c = [w[f"q_net.features_extractor.cnn.{i}.weight"] for i in (0, 2, 4)]
        self.features_extractor = nn.Module()
        fe = self.features_extractor
        fe.cnn = nn.Sequential(
            nn.Conv2d(c[0].shape[1], c[0].shape[0], 8, stride=4), nn.ReLU(),
            nn.Conv2d(c[1].shape[1], c[1].shape[0], 4, stride=2), nn.ReLU(),
            nn.Conv2d(c[2].shape[1], c[2].shape[0], 3, stride=1), nn.ReLU(), nn.Flatten())
        lw = w["q_net.features_extractor.linear.0.weight"]
        fe.linear = nn.Sequential(nn.Linear(lw.shape[1], lw.shape[0]), nn.ReLU())
        self.q_net = q_net

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        fe: Any = self.features_extractor
        return self.q_net(fe.linear(fe.cnn(x)))


def read(path: Path | str, channels_first_input: bool | None = None) -> SB3Model:
    """The DQN of an SB3 zip, with its weights. `channels_first_input`: whether the robot's
    images come (C, H, W) as SB3 stored them; by default (None) they are taken as (H, W, C),
    since SB3 transposes channels-last images before they reach the policy."""
    with zipfile.ZipFile(path) as z:
        names = set(z.namelist())
        if "data" not in names or "policy.pth" not in names:
            raise NotConvertible(f"{path} has no 'data' and 'policy.pth': not an SB3 model zip")
        data = json.loads(z.read("data"))
        state = torch.load(io.BytesIO(z.read("policy.pth")), weights_only=True,
                           map_location="cpu")
    obs, act_space = data.get("observation_space"), data.get("action_space")
    if _class_name(_readable(act_space, ":type:")) != "Discrete":
        raise NotConvertible("the action space is not Discrete: only DQN-style Q-networks "
                             "over discrete actions can be explained")
    if _class_name(_readable(obs, ":type:")) != "Box":
        raise NotConvertible(f"the observation space is "
                             f"{_class_name(_readable(obs, ':type:'))}; only Box "
                             f"observations are converted")
    shape = tuple(int(x) for x in ast.literal_eval(str(obs["_shape"])))
    dtype = str(obs["dtype"])
    n_actions = int(str(act_space["n"]))
    kwargs = data.get("policy_kwargs") or {}
    act_name = _class_name(_readable(kwargs, "activation_fn")) or "ReLU"
    if act_name not in ACTIVATIONS:
        raise NotConvertible(f"activation {act_name!r} is not one this converter knows "
                             f"({sorted(ACTIVATIONS)})")
    if kwargs.get("normalize_images") in (False, "False"):
        normalize = False
    else:
        normalize = True
    q = {k[len("q_net."):]: v for k, v in state.items() if k.startswith("q_net.")}
    if not q:
        raise NotConvertible("policy.pth has no 'q_net.' tensors: not a DQN policy (QR-DQN "
                             "and others are not converted)")
    act = ACTIVATIONS[act_name]
    q_net = _mlp(q, "q_net.", act)
    image = len(shape) == 3 and dtype == "uint8"
    if any(k.startswith("features_extractor.cnn.") for k in q):
        net: nn.Module = _CnnQ({f"q_net.{k}": v for k, v in q.items()}, q_net, act)
        policy = "CnnPolicy"
    elif any(k.startswith("features_extractor.") for k in q):
        raise NotConvertible("the policy has a custom features extractor; export it with "
                             "`xrl convert torch` or the recipe in docs/own-agents.md")
    else:
        net, policy = _MlpQ(q_net), "MlpPolicy"
    net.load_state_dict(q, strict=True)
    divide = 255.0 if image and normalize else 1.0
    transpose = policy == "CnnPolicy" and image and not channels_first_input
    robot_shape = (shape[1], shape[2], shape[0]) if transpose else shape
    if q_net[-1].out_features != n_actions:
        raise NotConvertible(f"the Q-network has {q_net[-1].out_features} outputs but the "
                             f"action space {n_actions} actions")
    return SB3Model(net.eval(), robot_shape, dtype, n_actions, divide, transpose, policy,
                    act_name)


def convert(path: Path | str, out: Path | str, channels_first_input: bool | None = None,
            n_probes: int = 4) -> tuple[SB3Model, Path, Path]:
    """Write OUT.onnx and OUT.probes.json from an SB3 zip."""
    from xrl_core.convert.torch_export import export, write

    m = read(path, channels_first_input)
    model, probes = export(m.net, m.obs_shape, m.obs_dtype, divide_by=m.divide_by,
                           channels_first=m.channels_first, n_probes=n_probes)
    onnx_path, probe_path = write(out, model, probes)
    return m, onnx_path, probe_path
