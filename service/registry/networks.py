"""Q-networks of box-observation agents: uploads checked, stored weights loaded, and
observations turned into the network's input.

A network comes as ONNX (`architecture=onnx`, checked by service.registry.onnx_checks) or as
one of the architectures of `xrl_core.agents.networks`, built from a JSON spec with
safetensors weights and exported to ONNX at registration: every version is served on ONNX
Runtime. Nothing a client sends is unpickled or executed.
"""

from __future__ import annotations

import dataclasses
import json
from typing import Any

import numpy as np
from numpy.typing import NDArray

from service import errors
from service.registry.onnx_checks import check_model
from service.registry.onnx_probes import check_probes
from service.settings import ModelLimits, RunLimits


def count_parameters(architecture: str, spec: dict[str, Any]) -> int:
    """Parameters of the network the spec describes, built on the meta device (no memory)."""
    import torch

    from xrl_core.agents.networks import UnknownArchitecture, build_network

    try:
        with torch.device("meta"):
            net = build_network(architecture, spec)
    except UnknownArchitecture as e:
        raise errors.InvalidInput("architecture", str(e)) from e
    except Exception as e:  # noqa: BLE001 - whatever a bad spec makes torch raise
        # torch's own messages carry C++ backtraces, file paths and load addresses: ours say
        # what is wrong, and the arguments are the client's to look at.
        raise errors.InvalidInput("spec", f"bad spec for architecture {architecture!r}: its "
                                          "arguments do not build a network (wrong names, "
                                          "types, or sizes that are not positive integers)"
                                  ) from e
    return sum(p.numel() for p in net.parameters())


def to_input(obs: NDArray[Any], architecture: str, dtype: str) -> Any:
    """A batch of observations (N, *shape) as the network's input tensor.

    uint8 observations are scaled to [0, 1]; the paper's CNN takes channels first, so its
    (N, H, W, C) images are transposed to (N, C, H, W).
    """
    import torch

    x = torch.from_numpy(np.ascontiguousarray(obs, dtype=np.float32))
    if dtype == "uint8":
        x = x / 255.0
    if architecture == "paper-cnn" and x.ndim == 4:
        x = x.permute(0, 3, 1, 2)
    return x


def validate_network(architecture: str, spec: dict[str, Any], weights: bytes,
                     observation: dict[str, Any], n_actions: int,
                     max_parameters: int) -> dict[str, Any]:
    """Check that the upload builds, loads and maps one observation onto n_actions Q-values."""
    import torch

    from xrl_core.agents.networks import build_network, load_weights

    n = count_parameters(architecture, spec)
    if n > max_parameters:
        raise errors.InvalidInput("spec", f"the network has {n} parameters, more than the limit "
                                          f"of {max_parameters}")
    check_weight_dtypes(weights)
    net: Any = build_network(architecture, spec)
    try:
        load_weights(net, weights)
    except ValueError as e:  # our words (xrl_core.agents.networks)
        raise errors.BadArtifact("weights", str(e)) from e
    except Exception as e:  # noqa: BLE001 - a dtype torch cannot convert, say
        raise errors.BadArtifact("weights", "the tensors cannot be loaded into the "
                                            "architecture's parameters") from e
    shape = observation["shape"]
    x = to_input(_probes(shape, observation["dtype"]), architecture, observation["dtype"])
    try:
        with torch.inference_mode():
            q, p = net.forward_both(x)
    except Exception as e:  # noqa: BLE001 - shape errors come as several torch types
        raise errors.InvalidInput("spec", f"the network does not accept observations of shape "
                                          f"{shape}: its layers do not fit that shape") from e
    if tuple(q.shape) != (len(x), n_actions):
        raise errors.InvalidInput("spec", f"the network gives {tuple(q.shape)[1:]} outputs per "
                                          f"observation; the agent has {n_actions} actions")
    if not torch.isfinite(q).all() or (p is not None and not torch.isfinite(p).all()):
        raise errors.NonFiniteOutput("weights", "the network gives NaN or infinite Q-values on "
                                     "test observations (zeros, ones, random ones): it could "
                                     "not explain anything")
    return {"architecture": architecture, "spec": spec, "parameters": n,
            "success_head": p is not None}


FLOAT_DTYPES = ("F16", "BF16", "F32", "F64")
"""The tensor dtypes weights may have: the floating-point ones torch loads as they are."""


def check_weight_dtypes(weights: bytes) -> None:
    """Refuse weights whose safetensors header declares tensors of other dtypes than
    FLOAT_DTYPES (bools, integers, complex, float8): they would be cast, or not load at all.
    A header that is not JSON is left to the loader, which says so."""
    if len(weights) < 8:
        return
    size = int.from_bytes(weights[:8], "little")
    if size > min(len(weights) - 8, 100_000_000):
        return
    try:
        header = json.loads(weights[8:8 + size])
    except (ValueError, RecursionError):
        return
    if not isinstance(header, dict):
        return
    for name, info in header.items():
        if name == "__metadata__" or not isinstance(info, dict):
            continue
        dtype = info.get("dtype")
        if dtype not in FLOAT_DTYPES:
            raise errors.BadArtifact("weights", f"tensor {str(name)[:100]!r} has dtype "
                                     f"{str(dtype)[:20]!r}; weights must be floating-point "
                                     f"({', '.join(FLOAT_DTYPES)})")


def _probes(shape: list[int], dtype: str) -> NDArray[np.float64]:
    """Observations an uploaded network is tried on: zeros, ones and random ones in the
    observations' range."""
    rng = np.random.default_rng(0)
    high = 255.0 if dtype == "uint8" else 1.0
    rand = rng.uniform(0.0, high, size=shape)
    if dtype == "uint8":
        rand = np.round(rand)
    return np.stack([np.zeros(shape), np.full(shape, high), rand])


def load_network(meta: dict[str, Any], weights: bytes) -> Any:
    """The stored network (`meta` as `validate_network` made it) with its weights, in eval mode."""
    from xrl_core.agents.networks import build_network, load_weights

    return load_weights(build_network(meta["architecture"], meta["spec"]), weights)


ONNX = "onnx"
"""The architecture name of an uploaded ONNX model, and the artifact kind of every version's
served model."""


def exported(architecture: str, spec: dict[str, Any], weights: bytes,
             observation: dict[str, Any], n_actions: int, limits: ModelLimits,
             run_limits: RunLimits | None = None) -> tuple[bytes, dict[str, Any], Any]:
    """A known architecture's network as the ONNX model that serves it: (bytes, meta, runner)."""
    from xrl_core.convert.torch_export import export_known  # torch: only for these

    model, _ = export_known(architecture, spec, weights, observation)
    meta, run = check_model(model, {}, observation, n_actions, dataclasses.replace(
        limits, max_bytes=max(limits.max_bytes, len(model))), run_limits)
    return model, {**meta, "exported_from": architecture}, run


def validate_upload(architecture: str, spec: dict[str, Any], data: bytes,
                    observation: dict[str, Any], action_ids: list[str], limits: ModelLimits,
                    probes: list[dict[str, Any]] | None = None
                    ) -> list[tuple[str, str, bytes, dict[str, Any]]]:
    """The artifacts (kind, format, bytes, meta) of a checked network upload: the ONNX model
    that serves it, and for a known architecture its safetensors weights beside it."""
    n_actions = len(action_ids)
    arts: list[tuple[str, str, bytes, dict[str, Any]]] = []
    if architecture == ONNX:
        meta, run = check_model(data, spec, observation, n_actions, limits)
        model = data
    else:
        arts.append(("q_network", "safetensors", data,
                     validate_network(architecture, spec, data, observation, n_actions,
                                      limits.max_parameters)))
        model, meta, run = exported(architecture, spec, data, observation, n_actions, limits)
    check_probes(run, probes or [], observation, action_ids, bool(meta["success_head"]))
    meta["probes"] = len(probes or [])
    arts.append((ONNX, ONNX, model, meta))
    return arts
