"""Codecs of stored artifacts: tables as .npy (never pickled), each checked by its sha256."""

from __future__ import annotations

import functools
import hashlib
import io
import math
from typing import Any

import numpy as np
from numpy.typing import NDArray

MEMORY_KINDS = ("t_total", "t_success")
"""The artifacts that hold a version's memory counts (what episode uploads change)."""
MAX_COUNT = 2**53
"""Largest memory count kept: uploads and episodes beyond it are refused, so counts never
wrap round int64 and the estimators' floats hold them exactly."""


def sha256(data: bytes) -> str:
    return hashlib.sha256(data).hexdigest()


def array_to_npy(a: NDArray[Any]) -> bytes:
    """The .npy bytes np.save writes for `a` (never pickles); plain numeric arrays are written
    as a cached header and their bytes, several times faster than np.save for small tables."""
    a = np.ascontiguousarray(a)
    if a.dtype.isbuiltin and not a.dtype.hasobject:
        return _npy_header(a.dtype.str, a.shape) + a.tobytes()
    buf = io.BytesIO()
    np.save(buf, a, allow_pickle=False)
    return buf.getvalue()


@functools.lru_cache(maxsize=256)
def _npy_header(descr: str, shape: tuple[int, ...]) -> bytes:
    buf = io.BytesIO()
    np.lib.format.write_array_header_1_0(buf, {"descr": descr, "fortran_order": False,
                                               "shape": shape})
    return buf.getvalue()


@functools.lru_cache(maxsize=256)
def _npy_layout(header: bytes) -> tuple[np.dtype[Any], tuple[int, ...], bool]:
    """dtype, shape and Fortran order of a version 1.0 .npy header, parsed by numpy."""
    fp = io.BytesIO(header)
    np.lib.format.read_magic(fp)
    shape, fortran, dtype = np.lib.format.read_array_header_1_0(fp)
    return dtype, shape, fortran


def npy_to_array(data: bytes, expected_sha: str, what: str) -> NDArray[Any]:
    """Load .npy bytes (never pickles) after checking their sha256. Headers already seen are
    not parsed again; anything but a plain numeric version 1.0 file goes through np.load."""
    if sha256(data) != expected_sha:
        raise ArtifactCorrupt(what)
    if data[:8] == b"\x93NUMPY\x01\x00" and len(data) >= 10:
        end = 10 + int.from_bytes(data[8:10], "little")
        dtype, shape, fortran = _npy_layout(bytes(data[:end]))
        if (dtype.isbuiltin and not dtype.hasobject
                and len(data) - end == dtype.itemsize * math.prod(shape)):
            flat = np.frombuffer(data, dtype, offset=end).copy()
            return flat.reshape(shape, order="F" if fortran else "C")
    return np.load(io.BytesIO(data), allow_pickle=False)


class ArtifactCorrupt(RuntimeError):
    def __init__(self, what: str):
        super().__init__(f"artifact {what} does not match its sha256: the stored bytes changed")

