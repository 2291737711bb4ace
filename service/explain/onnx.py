"""A Q-network served on ONNX Runtime: the `LoadedVersion` of every network version.

An uploaded ONNX model is served as it is; a version of a known architecture is served from
the ONNX model exported when it was registered (or, for one registered before exports
existed, exported once when this worker first loads it). Serving imports no torch. The
runner, sessions and watchdog are `service.explain.runner`'s.
"""

from __future__ import annotations

import logging
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from service import errors
from service.explain.loaded import LoadedVersion
from service.explain.runner import DEADLINES, Deadlines, OnnxRunner, make_session
from service.registry.networks import exported
from service.registry.onnx_checks import check_model
from service.settings import ModelLimits, RunLimits
from xrl_core.extras import require

log = logging.getLogger("xrl.service")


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


SPEC_KEYS = ("input", "q_output", "success_output", "channels_first", "divide_by")
"""The keys of an ONNX upload's spec, which its artifact's meta keeps."""


def onnx_version(version_id: int, number: int, data: bytes, meta: dict[str, Any],
                 observation: dict[str, Any], n_actions: int, limits: ModelLimits,
                 run_limits: RunLimits, deadlines: Deadlines = DEADLINES) -> OnnxVersion:
    """The version served from its stored ONNX model. One stored before the checks sized its
    graph (no `row_elements` in its meta) is checked now, as an upload is."""
    if "row_elements" in meta:
        run = OnnxRunner(make_session(data), meta, n_actions, run_limits)
    else:
        spec = {k: meta[k] for k in SPEC_KEYS if meta.get(k) is not None}
        _, run = check_model(data, spec, observation, n_actions, limits, run_limits)
    return _serving(version_id, number, run, meta, deadlines)


def exported_version(version_id: int, number: int, weights: bytes, meta: dict[str, Any],
                     observation: dict[str, Any], n_actions: int, limits: ModelLimits,
                     run_limits: RunLimits, deadlines: Deadlines = DEADLINES) -> OnnxVersion:
    """A version registered before ONNX exports: its weights exported now, in this process."""
    require("serving a network version registered before ONNX exports", "torch", "safetensors")
    log.info("exporting network version %s to ONNX (registered before exports)", version_id)
    _, _, run = exported(meta["architecture"], meta["spec"], weights, observation, n_actions,
                         limits, run_limits)
    return _serving(version_id, number, run, meta, deadlines)


def _serving(version_id: int, number: int, run: OnnxRunner, meta: dict[str, Any],
             deadlines: Deadlines) -> OnnxVersion:
    run.field, run.deadlines = "state", deadlines
    return OnnxVersion(id=version_id, number=number, run=run,
                       has_success_estimate=bool(meta.get("success_head")))
