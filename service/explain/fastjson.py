"""Writing the JSON of a large /explain/batch answer with array operations.

Per-row `json.dumps` of 10,000 distinct results costs about half a second in Python; here the
numeric part of every row is laid out as one byte matrix (numbers in fixed-width columns,
padded with spaces, which JSON allows between tokens), and the strings are pieces joined once.
The parsed result is the same as the per-row encoder's (numbers rounded to 6 decimals).
"""

from __future__ import annotations

import json
from collections.abc import Sequence
from typing import Any

import numpy as np
from numpy.typing import NDArray

SPACE, DOT, MINUS, ZERO = 32, 46, 45, 48
MAX_ABS = 1e12
"""Beyond this the fixed-point layout would overflow int64: the caller falls back."""


def fits(*arrays: NDArray[Any]) -> bool:
    return all(not a.size or float(np.nanmax(np.abs(np.where(np.isfinite(a), a, 0.0)))) < MAX_ABS
               for a in arrays)


_PAIRS = np.frombuffer(b"".join(f"{k:02d}".encode() for k in range(100)), dtype=np.uint16)
"""Two ASCII digits "00".."99" per uint16, in the machine's byte order."""


def numbers(v: NDArray[np.float64], decimals: int = 6,
            null: NDArray[np.bool_] | None = None) -> NDArray[np.uint8]:
    """(N,) numbers as an (N, W) byte matrix of right-aligned fixed-point text ("null" where
    `null`), rounded as np.round(v, decimals) rounds. `decimals` is 6 or 0."""
    if decimals not in (0, 6):
        raise ValueError("decimals must be 0 or 6")
    v = np.asarray(v, dtype=np.float64)
    if null is not None:
        v = np.where(null, 0.0, v)
    scale = 10**decimals
    m = np.rint(np.abs(v) * scale).astype(np.int64)
    ip, fp = np.divmod(m, scale) if decimals else (m, m)
    top = int(ip.max(initial=0))
    digits = len(str(top))
    neg = v < 0
    frac_width = decimals + 1 if decimals else 0
    width = max(digits + int(neg.any()) + frac_width, 4 if null is not None else 0)
    width += width % 2  # even, so the fraction's digit pairs land on uint16 boundaries
    out = np.full((len(v), width), SPACE, dtype=np.uint8)
    if decimals:
        pairs = out.view(np.uint16)
        hi, rest = np.divmod(fp, 10_000)
        mid, lo = np.divmod(rest, 100)
        first = (width - 6) // 2
        pairs[:, first] = _PAIRS[hi]
        pairs[:, first + 1] = _PAIRS[mid]
        pairs[:, first + 2] = _PAIRS[lo]
        out[:, width - 7] = DOT
    units = width - 1 - frac_width  # column of the units digit
    out[:, units] = ZERO + ip % 10
    power = 10
    for j in range(1, digits):
        out[:, units - j] = np.where(ip >= power, ZERO + (ip // power) % 10, SPACE)
        power *= 10
    if neg.any():
        rows = np.flatnonzero(neg)
        nd = np.ones(len(rows), dtype=np.int64)
        power = 10
        for _ in range(1, digits):
            nd += ip[rows] >= power
            power *= 10
        out[rows, units - nd] = MINUS
    if null is not None and null.any():
        out[null] = SPACE
        out[null, :4] = np.frombuffer(b"null", dtype=np.uint8)
    return out


def columns(v: NDArray[np.float64], decimals: int = 6,
            null: NDArray[np.bool_] | None = None) -> NDArray[np.uint8]:
    """(N, C) numbers as an (N, C, W) byte array, one shared width: one pass for them all."""
    n, c = v.shape
    flat = numbers(v.reshape(-1), decimals, None if null is None else null.reshape(-1))
    return flat.reshape(n, c, -1)


def rows_of(blocks: Sequence[str | NDArray[np.uint8]], n: int,
            as_bytes: bool = False) -> list[Any]:
    """Lay text (the same on every row) and (N, w) byte blocks side by side; one str (or
    bytes) per row."""
    raws = [np.frombuffer(b.encode(), dtype=np.uint8) if isinstance(b, str) else b
            for b in blocks]
    width = sum(r.shape[-1] for r in raws)
    matrix = np.empty((n, width), dtype=np.uint8)
    c = 0
    for r in raws:
        w = r.shape[-1]
        matrix[:, c:c + w] = r
        c += w
    rows: list[bytes] = matrix.view(f"S{width}").ravel().tolist()
    return rows if as_bytes else [r.decode() for r in rows]


def js(s: str) -> str:
    """A JSON string literal."""
    return json.dumps(s, ensure_ascii=False)


def escape(s: str) -> str:
    """The inside of a JSON string literal."""
    return js(s)[1:-1]
