"""Any torch Q-network into an ONNX model that takes the agent's observations as they come.

The exported graph's input `obs` is a float32 batch (N, *observation shape) of raw
observations (uint8 images as 0..255); the scaling and channel order the network wants go
into the graph, so the service feeds it observations unchanged. Outputs: `q` (N, n_actions)
and, for a network with a success head, `p`.
"""

from __future__ import annotations

import io
import json
import warnings
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np
import torch
from torch import nn

OPSET = 17
"""The opset the exports use (the service accepts 11 to 23)."""


class Preprocessed(nn.Module):
    """`forward(obs)`: the raw observation batch scaled, reordered and passed to `net`."""

    def __init__(self, net: nn.Module, divide_by: float = 1.0, channels_first: bool = False,
                 forward: Callable[[nn.Module, torch.Tensor], Any] | None = None):
        super().__init__()
        self.net = net
        self.divide_by = float(divide_by)
        self.channels_first = channels_first
        self.call = forward

    def forward(self, obs: torch.Tensor) -> Any:
        x = obs / self.divide_by if self.divide_by != 1.0 else obs
        if self.channels_first:
            x = x.permute(0, 3, 1, 2)
        out = self.call(self.net, x) if self.call is not None else self.net(x)
        if isinstance(out, tuple):
            return tuple(o for o in out if o is not None)
        return out


def example_observations(shape: tuple[int, ...], dtype: str, n: int,
                         seed: int = 0) -> np.ndarray:
    """`n` observations to probe with: uint8 pixels at random, or standard normal vectors."""
    rng = np.random.default_rng(seed)
    if dtype == "uint8":
        return rng.integers(0, 256, size=(n, *shape)).astype(np.float32)
    return rng.standard_normal((n, *shape)).astype(np.float32)


def export(module: nn.Module, shape: tuple[int, ...], dtype: str = "float32", *,
           divide_by: float = 1.0, channels_first: bool = False,
           forward: Callable[[nn.Module, torch.Tensor], Any] | None = None,
           n_probes: int = 4, seed: int = 0) -> tuple[bytes, list[dict[str, Any]]]:
    """The ONNX bytes of `module` and its probes: (observation, Q-values[, success]) pairs."""
    wrapped = Preprocessed(module.eval(), divide_by, channels_first, forward).eval()
    obs = torch.from_numpy(example_observations(shape, dtype, max(n_probes, 1), seed))
    with torch.inference_mode():
        out = wrapped(obs)
    outs = list(out) if isinstance(out, tuple) else [out]
    names = ["q", "p"][:len(outs)]
    buf = io.BytesIO()
    with warnings.catch_warnings():
        # The TorchScript exporter is deprecated in favour of torch.export, which takes about
        # four times as long for the same small graph: registration exports with it.
        warnings.simplefilter("ignore", DeprecationWarning)
        torch.onnx.export(wrapped, (obs[:1],), buf,  # type: ignore[arg-type]
                          input_names=["obs"], output_names=names,
                          dynamic_axes={k: {0: "batch"} for k in ["obs", *names]},
                          opset_version=OPSET, dynamo=False)
    probes = []
    for i in range(n_probes):
        probe: dict[str, Any] = {"observation": obs[i].tolist(),
                                 "q_values": outs[0][i].double().tolist()}
        if len(outs) > 1:
            probe["success"] = outs[1][i].double().tolist()
        probes.append(probe)
    return buf.getvalue(), probes


def write(out: Path | str, model: bytes, probes: list[dict[str, Any]]) -> tuple[Path, Path]:
    """OUT.onnx and, beside it, OUT.probes.json (the form field `probes` of the upload)."""
    path = Path(out)
    path.write_bytes(model)
    probe_path = path.with_suffix(".probes.json")
    probe_path.write_text(json.dumps(probes))
    return path, probe_path


def export_known(architecture: str, spec: dict[str, Any], weights: bytes,
                 observation: dict[str, Any], n_probes: int = 0) -> tuple[bytes, list[Any]]:
    """One of `xrl_core.agents.networks`' architectures, with the scaling its agents use
    (uint8 to [0, 1]; the paper's CNN channels first)."""
    from xrl_core.agents.networks import build_network, load_weights

    net = load_weights(build_network(architecture, spec), weights)
    shape = tuple(observation["shape"])
    return export(net, shape, observation["dtype"],
                  divide_by=255.0 if observation["dtype"] == "uint8" else 1.0,
                  channels_first=architecture == "paper-cnn" and len(shape) == 3,
                  forward=_forward_both, n_probes=n_probes)


def _forward_both(net: nn.Module, x: torch.Tensor) -> Any:
    return net.forward_both(x)  # type: ignore[operator]
