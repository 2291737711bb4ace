"""A Q-network served on ONNX Runtime: the `LoadedVersion` of every network version.

An uploaded ONNX model is served as it is; a version of a known architecture is served from
the ONNX model exported when it was registered (or, for one registered before exports
existed, exported once when this worker first loads it). Serving imports no torch.
"""

from __future__ import annotations

import logging
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from service import errors
from service.explain.loaded import LoadedVersion

log = logging.getLogger("xrl.service")


def make_session(data: bytes) -> Any:
    """An ONNX Runtime session on the model's bytes: one thread, nothing read from disk."""
    import onnxruntime as ort

    opts = ort.SessionOptions()
    opts.intra_op_num_threads = 1
    opts.inter_op_num_threads = 1
    opts.execution_mode = ort.ExecutionMode.ORT_SEQUENTIAL
    opts.log_severity_level = 3
    try:
        return ort.InferenceSession(data, sess_options=opts, providers=["CPUExecutionProvider"])
    except Exception as e:  # noqa: BLE001 - ORT raises its own Fail/InvalidGraph types
        first = str(e).splitlines()[0][:300]
        raise errors.BadArtifact("model", f"ONNX Runtime cannot load the model: {first}") from e


class OnnxRunner:
    """Observations in, (Q-values, success estimates or None) out, on an ONNX Runtime session."""

    def __init__(self, session: Any, meta: dict[str, Any]):
        self.session = session
        self.input = meta["input"]
        self.outputs = [meta["q_output"]] + ([meta["success_output"]]
                                             if meta.get("success_output") else [])
        self.channels_first = bool(meta.get("channels_first"))
        self.divide_by = float(meta.get("divide_by", 1.0))
        self.batch_fixed = bool(meta.get("batch_fixed"))

    def __call__(self, x: NDArray[Any]) -> tuple[NDArray[np.float64], NDArray[np.float64] | None]:
        x = np.asarray(x, dtype=np.float32)
        if self.divide_by != 1.0:
            x = x / np.float32(self.divide_by)
        if self.channels_first:
            x = x.transpose(0, 3, 1, 2)
        x = np.ascontiguousarray(x)
        if self.batch_fixed and len(x) != 1:
            parts = [self._run(x[i:i + 1]) for i in range(len(x))]
            q = np.concatenate([a for a, _ in parts])
            p = None if parts[0][1] is None else np.concatenate(
                [b for _, b in parts if b is not None])
            return q, p
        return self._run(x)

    def _run(self, x: NDArray[np.float32]) -> tuple[NDArray[np.float64],
                                                    NDArray[np.float64] | None]:
        try:
            res = self.session.run(self.outputs, {self.input: x})
        except Exception as e:  # noqa: BLE001 - ORT's own error types
            raise errors.InvalidInput("state", f"the agent's model cannot compute this input: "
                                               f"{str(e).splitlines()[0][:300]}") from e
        q = np.asarray(res[0], dtype=np.float64).reshape(len(x), -1)
        p = None if len(res) < 2 else np.asarray(res[1], dtype=np.float64).reshape(len(x), -1)
        return q, p


@dataclass(kw_only=True)
class OnnxVersion(LoadedVersion):
    """An ONNX Runtime session (one intra-op thread) on the version's model bytes."""

    run: OnnxRunner
    """Observations in, (Q-values, success estimates or None) out."""

    def values(self, x: NDArray[Any]) -> tuple[NDArray[np.float64], NDArray[np.float64] | None]:
        q, p = self.run(x)
        if not np.isfinite(q).all():
            raise errors.InvalidInput("state", "the agent's Q-network gives non-finite "
                                               "Q-values for this input")
        return q, None if p is None else np.nan_to_num(p, nan=0.0)


def onnx_version(version_id: int, number: int, data: bytes, meta: dict[str, Any]) -> OnnxVersion:
    return OnnxVersion(id=version_id, number=number, run=OnnxRunner(make_session(data), meta),
                       has_success_estimate=bool(meta.get("success_head")))


def exported_version(version_id: int, number: int, weights: bytes, meta: dict[str, Any],
                     observation: dict[str, Any], n_actions: int) -> OnnxVersion:
    """A version registered before ONNX exports: its weights exported now, in this process."""
    from service.registry.networks import exported
    from service.settings import ModelLimits
    from xrl_core.extras import require

    require("serving a network version registered before ONNX exports", "torch", "safetensors")
    log.info("exporting network version %s to ONNX (registered before exports)", version_id)
    _, _, run = exported(meta["architecture"], meta["spec"], weights, observation, n_actions,
                         ModelLimits())
    return OnnxVersion(id=version_id, number=number, run=run,
                       has_success_estimate=bool(meta.get("success_head")))
