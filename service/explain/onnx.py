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


@dataclass(kw_only=True)
class OnnxVersion(LoadedVersion):
    """An ONNX Runtime session (one intra-op thread) on the version's model bytes."""

    run: Any
    """service.registry.onnx_checks.OnnxRunner: observations in, (Q, P or None) out."""

    def values(self, x: NDArray[Any]) -> tuple[NDArray[np.float64], NDArray[np.float64] | None]:
        q, p = self.run(x)
        if not np.isfinite(q).all():
            raise errors.InvalidInput("state", "the agent's Q-network gives non-finite "
                                               "Q-values for this input")
        return q, None if p is None else np.nan_to_num(p, nan=0.0)


def onnx_version(version_id: int, number: int, data: bytes, meta: dict[str, Any]) -> OnnxVersion:
    from service.registry.onnx_checks import OnnxRunner, make_session

    return OnnxVersion(id=version_id, number=number, run=OnnxRunner(make_session(data), meta),
                       has_success_estimate=bool(meta.get("success_head")))


def exported_version(version_id: int, number: int, weights: bytes, meta: dict[str, Any],
                     observation: dict[str, Any], n_actions: int) -> OnnxVersion:
    """A version registered before ONNX exports: its weights exported now, in this process."""
    from service.registry.networks import ModelLimits, exported

    log.info("exporting network version %s to ONNX (registered before exports)", version_id)
    _, _, run = exported(meta["architecture"], meta["spec"], weights, observation, n_actions,
                         ModelLimits())
    return OnnxVersion(id=version_id, number=number, run=run,
                       has_success_estimate=bool(meta.get("success_head")))
