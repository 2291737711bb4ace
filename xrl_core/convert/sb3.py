"""A Stable-Baselines3 DQN zip (MlpPolicy, CnnPolicy), or sb3-contrib's QR-DQN, into ONNX,
without unpickling anything.

SB3's `model.save` writes a zip: `data` (JSON; objects that JSON cannot hold are pickled, but
each such entry also carries readable fields: a space's `dtype` and `_shape`, a class's
name), `policy.pth` (the policy's state dict, read with `torch.load(weights_only=True)`) and
a few more. The Q-network is rebuilt here from the tensors' names and shapes and the readable
fields (SB3's `create_mlp` and `NatureCNN`), then exported with the preprocessing SB3 applies
(images divided by 255; images SB3 stored channels first taken as the robot's (H, W, C)).
A QR-DQN's Q-values are the mean of its quantiles (Dabney et al., 2018, Eq. 1), computed in
the exported graph. A features extractor of the user's own is code, which only unpickling
could bring back: such a zip is refused, naming the class and the export that works instead.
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


KNOWN_EXTRACTORS = {"stable_baselines3.common.torch_layers.NatureCNN",
                    "stable_baselines3.common.torch_layers.FlattenExtractor"}
"""The features extractors rebuilt here from their tensors; any other is refused."""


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
    algorithm: str = "DQN"
    """DQN, or QR-DQN (whose graph averages `n_quantiles` quantiles into each Q-value)."""
    n_quantiles: int = 1

    @property
    def summary(self) -> str:
        """What was found, in a few words: 'QR-DQN, MlpPolicy, ReLU, mean of 5 quantiles'."""
        parts = [self.algorithm, self.policy, self.activation]
        if self.n_quantiles > 1:
            parts.append(f"mean of {self.n_quantiles} quantiles")
        if self.divide_by != 1:
            parts.append(f"images / {self.divide_by:g}")
        if self.channels_first:
            parts.append("(H, W, C) in")
        return ", ".join(parts)


def _readable(entry: Any, key: str) -> Any:
    if not isinstance(entry, dict) or key not in entry:
        return None
    return entry[key]


def _class_path(text: Any) -> str | None:
    m = re.search(r"<class '([^']+)'>", str(text or ""))
    return m.group(1) if m else None


def _class_name(text: Any) -> str | None:
    path = _class_path(text)
    return path.rsplit(".", 1)[-1] if path else None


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


class _QuantileMean(nn.Module):
    """A QR-DQN's quantile network, answering the mean over its quantiles: the Q-values."""

    def __init__(self, net: nn.Module, n_quantiles: int, n_actions: int):
        super().__init__()
        self.net = net
        self.n_quantiles = n_quantiles
        self.n_actions = n_actions

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        return self.net(x).view(-1, self.n_quantiles, self.n_actions).mean(dim=1)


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
    """The DQN (or QR-DQN) of an SB3 zip, with its weights. `channels_first_input`: whether
    the robot's images come (C, H, W) as SB3 stored them; by default (None) they are taken as
    (H, W, C), since SB3 transposes channels-last images before they reach the policy."""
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
    extractor = _class_path(_readable(kwargs, "features_extractor_class"))
    if extractor is not None and extractor not in KNOWN_EXTRACTORS:
        raise _own_extractor(extractor)
    algorithm, q = _q_tensors(state)
    act = ACTIVATIONS[act_name]
    q_net = _mlp(q, "q_net.", act)
    image = len(shape) == 3 and dtype == "uint8"
    if any(k.startswith("features_extractor.cnn.") for k in q):
        net: nn.Module = _CnnQ({f"q_net.{k}": v for k, v in q.items()}, q_net, act)
        policy = "CnnPolicy"
    elif any(k.startswith("features_extractor.") for k in q):
        raise _own_extractor("(its class not named in the zip)")
    else:
        net, policy = _MlpQ(q_net), "MlpPolicy"
    net.load_state_dict(q, strict=True)
    last = q_net[-1]
    assert isinstance(last, nn.Linear)  # as _mlp ends every network
    outputs = last.out_features
    n_quantiles = outputs // n_actions if algorithm == "QR-DQN" else 1
    if outputs != n_actions * n_quantiles or n_quantiles < 1:
        per = " and quantile" if algorithm == "QR-DQN" else ""
        raise NotConvertible(f"the Q-network has {outputs} outputs but the action space "
                             f"{n_actions} actions (one output per action{per})")
    if algorithm == "QR-DQN":
        net = _QuantileMean(net, n_quantiles, n_actions)
    divide = 255.0 if image and normalize else 1.0
    transpose = policy == "CnnPolicy" and image and not channels_first_input
    robot_shape = (shape[1], shape[2], shape[0]) if transpose else shape
    return SB3Model(net.eval(), robot_shape, dtype, n_actions, divide, transpose, policy,
                    act_name, algorithm, n_quantiles)


def _q_tensors(state: dict[str, torch.Tensor]) -> tuple[str, dict[str, torch.Tensor]]:
    """The algorithm and its online network's tensors, named as a DQN's `q_net` names them
    (QR-DQN's `quantile_net.quantile_net.*` is DQN's `q_net.q_net.*`, one output per action
    and quantile)."""
    q = {k[len("q_net."):]: v for k, v in state.items() if k.startswith("q_net.")}
    if q:
        return "DQN", q
    q = {k[len("quantile_net."):]: v for k, v in state.items()
         if k.startswith("quantile_net.")}
    if q:
        return "QR-DQN", {("q_net." + k[len("quantile_net."):]
                           if k.startswith("quantile_net.") else k): v for k, v in q.items()}
    raise NotConvertible("policy.pth has neither 'q_net.' nor 'quantile_net.' tensors: not a "
                         "DQN or QR-DQN policy")


def _own_extractor(name: str) -> NotConvertible:
    return NotConvertible(
        f"the policy's features extractor {name} is code of your own, which only unpickling "
        f"could rebuild: export the network with `xrl convert torch` or torch.onnx.export "
        f"instead (docs/own-agents.md, 'SB3 with a features extractor of your own')")


def convert(path: Path | str, out: Path | str, channels_first_input: bool | None = None,
            n_probes: int = 4) -> tuple[SB3Model, Path, Path]:
    """Write OUT.onnx and OUT.probes.json from an SB3 zip."""
    from xrl_core.convert.torch_export import export, write

    m = read(path, channels_first_input)
    model, probes = export(m.net, m.obs_shape, m.obs_dtype, divide_by=m.divide_by,
                           channels_first=m.channels_first, n_probes=n_probes)
    onnx_path, probe_path = write(out, model, probes)
    return m, onnx_path, probe_path
