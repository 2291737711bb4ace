"""The registry's .npy reader and writer: the bytes np.save writes, and what np.load reads."""

import io

import numpy as np
import pytest

from service.registry.artifacts import ArtifactCorrupt, array_to_npy, npy_to_array, sha256

ARRAYS = [
    np.arange(150, dtype=np.int64).reshape(50, 3),
    np.random.default_rng(0).random((7, 5)),
    np.zeros((0, 3)),
    np.arange(6, dtype=">i4").reshape(2, 3),
    np.asfortranarray(np.random.default_rng(1).random((3, 4))),
    np.array([True, False]),
    np.array(2.5),
]


def saved(a, **kwargs):
    buf = io.BytesIO()
    np.save(buf, a, allow_pickle=False, **kwargs)
    return buf.getvalue()


@pytest.mark.parametrize("a", ARRAYS, ids=lambda a: f"{a.dtype}{a.shape}")
def test_written_bytes_are_np_save_bytes(a):
    assert array_to_npy(a) == saved(np.ascontiguousarray(a))


@pytest.mark.parametrize("a", ARRAYS, ids=lambda a: f"{a.dtype}{a.shape}")
def test_read_arrays_are_np_load_arrays(a):
    data = saved(a)  # Fortran order included: np.save keeps it
    out, want = npy_to_array(data, sha256(data), "x"), np.load(io.BytesIO(data))
    assert out.dtype == want.dtype and out.shape == want.shape
    assert np.array_equal(out, want) and out.flags.writeable
    assert out.flags.f_contiguous == want.flags.f_contiguous


def test_structured_and_object_arrays():
    rec = np.zeros(3, dtype=[("a", "<i4"), ("b", "<f8")])
    data = array_to_npy(rec)
    assert data == saved(rec) and np.array_equal(npy_to_array(data, sha256(data), "x"), rec)
    with pytest.raises(ValueError):
        array_to_npy(np.array([{}], dtype=object))


def test_pickles_and_changed_bytes_are_refused():
    pickled = io.BytesIO()
    np.save(pickled, np.array([{"x": 1}], dtype=object), allow_pickle=True)
    data = pickled.getvalue()
    with pytest.raises(ValueError):
        npy_to_array(data, sha256(data), "x")
    good = saved(np.arange(4))
    with pytest.raises(ArtifactCorrupt):
        npy_to_array(good[:-1] + b"\x01", sha256(good), "x")
    short = good[:-8]  # a header that promises more bytes than follow
    with pytest.raises(ValueError):
        npy_to_array(short, sha256(short), "x")
