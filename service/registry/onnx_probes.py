"""Probes: a few (observation, expected Q-values) pairs an uploader computed with their own
framework, run on the served model before a network version is accepted."""

from __future__ import annotations

from typing import Any

import numpy as np
from numpy.typing import NDArray

from service import errors

MAX_PROBES = 64
PROBE_ATOL = 1e-3
PROBE_RTOL = 1e-3
"""A probe passes where |computed - expected| <= PROBE_ATOL + PROBE_RTOL * |expected|: float32
arithmetic in two runtimes, not a second way to compute."""


def parse_probes(text: str) -> list[dict[str, Any]]:
    """The form field `probes`: a JSON list of {observation, q_values, success?}."""
    import json

    if not text.strip():
        return []
    try:
        probes = json.loads(text)
    except json.JSONDecodeError as e:
        raise errors.InvalidInput("probes", f"expected a JSON list: {e}") from e
    except RecursionError as e:
        raise errors.InvalidInput("probes", "expected a JSON list of objects; this one is "
                                            "nested too deeply") from e
    if not isinstance(probes, list) or not all(isinstance(p, dict) for p in probes):
        raise errors.InvalidInput("probes", "expected a JSON list of objects "
                                            "{\"observation\": [...], \"q_values\": [...]}")
    if len(probes) > MAX_PROBES:
        raise errors.InvalidInput("probes", f"has {len(probes)} probes; at most {MAX_PROBES}")
    for i, p in enumerate(probes):
        extra = sorted(set(p) - {"observation", "q_values", "success"})
        if extra or "observation" not in p or "q_values" not in p:
            raise errors.InvalidInput(["probes", i], "expected the keys observation, q_values "
                                                     "and optionally success")
    return probes


def check_probes(run: Any, probes: list[dict[str, Any]], observation: dict[str, Any],
                 action_ids: list[str], has_success: bool) -> None:
    """Refuse the version (422 with the largest difference) where the served model's answers
    differ from those the uploader's framework computed for the same observations."""
    if not probes:
        return
    n = len(action_ids)
    shape = tuple(observation["shape"])
    xs, qs, ps = [], [], []
    for i, p in enumerate(probes):
        try:
            x = np.asarray(p["observation"], dtype=np.float64)
            q = np.asarray(p["q_values"], dtype=np.float64)
            s = None if p.get("success") is None else np.asarray(p["success"], dtype=np.float64)
        except (ValueError, TypeError) as e:
            raise errors.InvalidInput(["probes", i], f"expected arrays of numbers: {e}") from e
        if x.shape != shape:
            raise errors.BadShape(["probes", i, "observation"], f"has shape {list(x.shape)}; "
                                  f"the agent's observations are {list(shape)}")
        if q.shape != (n,) or (s is not None and s.shape != (n,)):
            raise errors.BadShape(["probes", i], f"expected {n} values, one per action")
        if s is not None and not has_success:
            raise errors.InvalidInput(["probes", i, "success"], "the model has no success head")
        for what, a in (("observation", x), ("q_values", q), ("success", s)):
            if a is not None and not np.isfinite(a).all():
                raise errors.NonFinite(["probes", i, what])
        xs.append(x)
        qs.append(q)
        ps.append(s)
    q_got, p_got = run(np.stack(xs).astype(np.float32))
    worst: tuple[float, int, int, str, float, float] | None = None
    for i in range(len(xs)):
        pairs: list[tuple[str, NDArray[np.float64], NDArray[np.float64]]] = [
            ("Q-value", qs[i], q_got[i])]
        s_i = ps[i]
        if s_i is not None and p_got is not None:
            pairs.append(("success estimate", s_i, p_got[i]))
        for what, want, got in pairs:
            over = np.abs(got - want) - (PROBE_ATOL + PROBE_RTOL * np.abs(want))
            k = int(np.argmax(over))
            if over[k] > 0 and (worst is None or abs(got[k] - want[k]) > worst[0]):
                worst = (float(abs(got[k] - want[k])), i, k, what, float(want[k]),
                         float(got[k]))
    if worst is not None:
        diff, i, k, what, expected, computed = worst
        raise errors.InvalidInput("probes", f"the served model differs from the probes by up "
                                  f"to {diff:.6g} (probe {i}, action {action_ids[k]!r}: "
                                  f"{what} {expected:.6g} expected, {computed:.6g} computed); "
                                  f"check "
                                  f"the input scaling (spec.divide_by) and channel order "
                                  f"(spec.channels_first), or the activations of the "
                                  f"architecture")
