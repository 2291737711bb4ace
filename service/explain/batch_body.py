"""The body of a large /explain/batch answer, written with array operations.

`json.dumps` of 10,000 distinct rows costs most of a batch's time in Python; here the numbers
of every row go into byte matrices (service.explain.fastjson) and the sentences come as
pieces joined once. The parsed result is the plain encoder's (numbers rounded to 6 decimals);
tests compare the two, and bench/explain.py times both in the same run.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from numpy.typing import NDArray

from service.explain import fastjson
from service.explain.loaded import AgentDef, objects
from xrl_core.calibration import hedge
from xrl_core.explain import Style, sentence_pieces


def fast_batch_body(d: AgentDef, ux: NDArray[Any], chosen: NDArray[np.int64],
                    compared: list[int], numbers: dict[str, Any], methods: list[str],
                    values: NDArray[np.float64], evidence: NDArray[np.int64] | None,
                    style: Style, inverse: NDArray[np.int64], head: str,
                    hedge_bias: float | None = None) -> bytes:
    """The batch body from byte matrices and sentence pieces: the same JSON, far faster;
    `hedge_bias` (not None) hedges every explanation as `xrl_core.calibration.hedge` does."""
    fj = fastjson
    n, k = len(ux), len(compared)
    # The numbers of each row: ', "state": S, "actions": [...], "explanation": "', as byte
    # matrices. Every float goes through one fixed-point pass, every integer through another.
    dist = numbers["distance"]
    floats: list[NDArray[np.float64]] = []
    nulls: list[NDArray[np.bool_]] = []
    ints: list[NDArray[Any]] = [ux if d.discrete else np.zeros(n)]

    def add_float(col: NDArray[np.float64], null: NDArray[np.bool_] | None = None) -> int:
        floats.append(col)
        nulls.append(np.zeros(n, dtype=bool) if null is None else null)
        return len(floats) - 1

    def add_int(col: NDArray[Any]) -> int:
        ints.append(col)
        return len(ints) - 1

    layout: list[str | tuple[str, int]] = [', "state": ', ("i", 0) if d.discrete else "null",
                                           ', "actions": [']
    for j, a in enumerate(compared):
        layout += [(", " if j else "") + f'{{"action": {fj.js(d.action_ids[a])}, "phrase": '
                   f'{fj.js(d.phrases[a])}, "q_value": ', ("f", add_float(numbers["q"][:, a])),
                   ', "distance": ', ("f", add_float(dist[:, a], ~np.isfinite(dist[:, a]))),
                   ', "policy_probability": ',
                   ("f", add_float(numbers["policy"][:, a])) if numbers["policy"] is not None
                   else "null", ', "probabilities": {']
        for k_m, m in enumerate(methods):
            sep = ", " if k_m else ""
            if m == "memory":
                e = numbers["memory_est"]
                layout += [f'{sep}"memory": {{"p": ', ("f", add_float(e.p[:, a])),
                           ', "low": ', ("f", add_float(e.low[:, a])),
                           ', "high": ', ("f", add_float(e.high[:, a])),
                           ', "evidence": ', ("i", add_int(e.evidence[:, a])), "}"]
            else:
                layout += [f'{sep}"{m}": {{"p": ', ("f", add_float(numbers[m][:, a])), "}"]
        layout.append("}}")
    layout.append('], "explanation": "')
    float_cells = fj.columns(np.column_stack(floats), 6, np.column_stack(nulls))
    int_cells = fj.columns(np.column_stack(ints).astype(np.float64), 0)
    blocks: list[str | NDArray[np.uint8]] = [
        item if isinstance(item, str)
        else (float_cells if item[0] == "f" else int_cells)[:, item[1], :] for item in layout]
    middle = fj.rows_of(blocks, n, as_bytes=True)

    if d.discrete:
        places = (d.json_places()[ux] if d.labels
                  else objects([b"from state %d" % i for i in ux.tolist()]))
        labels = d.json_labels()[ux] if d.labels else np.full(n, b"null", dtype=object)
    else:
        places, labels = None, np.full(n, b"null", dtype=object)
    expl, cf = sentence_pieces(d.json_templates, chosen, compared, values, style,
                               evidence, d.min_evidence, places, as_bytes=True,
                               ends=d.ends[ux] if (d.ends is not None and d.discrete) else None)
    if hedge_bias is not None:
        expl = _hedged(expl, hedge_bias)
    ids = objects([fj.js(a).encode() for a in d.action_ids])
    n_pieces = 5 + 5 + 1 + (k - 1) * 8 + (1 if k == 1 else 0) + 1
    parts = np.empty((n, n_pieces), dtype=object)
    parts[:, 0] = b'{"state_label": '
    parts[:, 1] = labels
    parts[:, 2] = b', "chosen_action": '
    parts[:, 3] = ids[chosen]
    parts[:, 4] = objects(middle)
    parts[:, 5:10] = expl
    c = 10
    if k == 1:
        parts[:, c] = b'", "counterfactuals": []}'
        c += 1
    else:
        parts[:, c] = b'", "counterfactuals": ["'
        c += 1
        for i in range(k - 1):
            parts[:, c:c + 7] = cf[:, i, :]
            parts[:, c + 7] = b'", "' if i < k - 2 else b'"]}'
            c += 8
    if len(inverse) == n and bool((inverse == np.arange(n)).all()):  # each row once
        parts[:, -1] = b", "
        parts[-1, -1] = b"]}"
        parts[0, 0] = head.encode() + parts[0, 0]  # no copy of the whole body for its ends
        return b"".join(parts.ravel().tolist())
    # Repeated questions: each distinct row is joined once, then placed wherever it is asked.
    distinct = [b"".join(r) for r in parts[:, :-1].tolist()]
    seq = [distinct[i] for i in inverse.tolist()]
    seq[0] = head.encode() + seq[0]
    seq[-1] = seq[-1] + b"]}"
    return b", ".join(seq)


def _hedged(expl: NDArray[np.object_], bias: float) -> NDArray[np.object_]:
    """The (N, 5) explanation pieces, each row's sentence hedged, in the first piece.

    The pieces are JSON-escaped, and `hedge` gives the escaped form of the hedged sentence
    from the escaped one: it looks for ", though " and strips trailing dots, which escaping
    neither makes nor hides, and adds only plain words. Each distinct sentence is hedged once.
    """
    joined = [b"".join(r) for r in expl.tolist()]
    words = {s: hedge(s.decode(), bias).encode() for s in set(joined)}
    out = np.full(expl.shape, b"", dtype=object)
    out[:, 0] = objects([words[s] for s in joined])
    return out
