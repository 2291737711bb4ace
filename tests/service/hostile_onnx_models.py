"""Hand-built hostile ONNX files (issue 24): models that read the server's files, size their
memory by the request, loop for as long as the input says, or give outputs of other shapes.
Each is a few nodes of onnx.helper, as an attacker would write them; bench/hostile.py sends
the same ones."""

from __future__ import annotations

from typing import Any

import numpy as np
from onnx import TensorProto, helper, numpy_helper
from onnx_models import B, W, model


def _external(t: Any, location: str, length: int) -> Any:
    """`t` with its data moved to `location` (read from the server's working directory)."""
    t.ClearField("raw_data")
    t.ClearField("float_data")
    t.ClearField("int64_data")
    t.ClearField("int32_data")
    t.data_location = TensorProto.EXTERNAL
    for k, v in (("location", location), ("offset", "0"), ("length", str(length))):
        e = t.external_data.add()
        e.key, e.value = k, v
    return t


def _indices(n: int, location: str | None = None) -> Any:
    """n int8 indices (one byte each), inline or as external data."""
    t = helper.make_tensor("idx", TensorProto.INT8, [n], vals=list(range(n)))
    return _external(t, location, n) if location else t


def _linear_plus(nodes: list[Any], inits: list[Any], extra: str) -> bytes:
    """`linear`, plus the value `extra` (of shape [2]) added to its Q-values."""
    return model([*nodes, helper.make_node("MatMul", ["obs", "W"], ["h"]),
                  helper.make_node("Add", ["h", extra], ["h2"]),
                  helper.make_node("Add", ["h2", "B"], ["q"])],
                 [*inits, numpy_helper.from_array(W, "W"), numpy_helper.from_array(B, "B")])


def external_anywhere(where: str, location: str = "secret.bin") -> bytes:
    """A model with one tensor whose data is the file `location`, at `where`."""
    values = numpy_helper.from_array(np.ones(2, dtype=np.float32), "vals")
    if where == "sparse_initializer.values":
        sp = helper.make_sparse_tensor(_external(values, location, 8), _indices(2), [2])
        return _sparse_init(sp)
    if where == "sparse_initializer.indices":
        return _sparse_init(helper.make_sparse_tensor(values, _indices(2, location), [2]))
    if where == "constant.value":
        c = helper.make_node("Constant", [], ["c"], value=_external(
            numpy_helper.from_array(np.ones(2, dtype=np.float32), "cv"), location, 8))
        return _linear_plus([c], [], "c")
    if where == "constant.sparse_value.values":
        sp = helper.make_sparse_tensor(_external(values, location, 8), _indices(2), [2])
        return _linear_plus([helper.make_node("Constant", [], ["c"], sparse_value=sp)], [], "c")
    if where == "constant.sparse_value.indices":
        return sparse_indices_reader(location, 2)
    raise ValueError(where)


def _sparse_init(sp: Any) -> bytes:
    g_nodes = [helper.make_node("MatMul", ["obs", "W"], ["h"]),
               helper.make_node("Add", ["h", "vals"], ["h2"]),
               helper.make_node("Add", ["h2", "B"], ["q"])]
    inputs = [helper.make_tensor_value_info("obs", TensorProto.FLOAT, ["N", 4])]
    outputs = [helper.make_tensor_value_info("q", TensorProto.FLOAT, ["N", 2])]
    g = helper.make_graph(g_nodes, "g", inputs, outputs,
                          initializer=[numpy_helper.from_array(W, "W"),
                                       numpy_helper.from_array(B, "B")],
                          sparse_initializer=[sp])
    m = helper.make_model(g, opset_imports=[helper.make_opsetid("", 17)])
    m.ir_version = 8
    return m.SerializeToString()


def sparse_indices_reader(location: str = "secret.bin", n: int = 2,
                          dense: int = 2) -> bytes:
    """H1 as found: a Constant whose sparse_value keeps its int8 indices in the file
    `location`; ONNX Runtime, loading from bytes, reads them from the working directory, and
    the file's bytes become the positions of ones in the Q-values."""
    values = numpy_helper.from_array(np.ones(n, dtype=np.float32), "vals")
    sp = helper.make_sparse_tensor(values, _indices(n, location), [dense])
    if dense == 2:  # added to an agent's two Q-values
        return _linear_plus([helper.make_node("Constant", [], ["c"], sparse_value=sp)], [], "c")
    return model([helper.make_node("Constant", [], ["c0"], sparse_value=sp),
                  helper.make_node("Identity", ["c0"], ["c"])], [],
                 # the whole vector out, a one at the position of each byte's value
                 outputs=[helper.make_tensor_value_info("c", TensorProto.FLOAT, [dense])])


def _obs_number(nodes: list[Any], inits: list[Any], out: str) -> None:
    """`out` = the observation's first number as an int64 vector [1] (of the first row)."""
    inits += [numpy_helper.from_array(np.array([0], dtype=np.int64), "zero"),
              numpy_helper.from_array(np.array([1], dtype=np.int64), "one")]
    nodes += [helper.make_node("Flatten", ["obs"], ["flat"], axis=0),
              helper.make_node("Slice", ["flat", "zero", "one", "one"], ["first"]),
              helper.make_node("Cast", ["first"], ["first_f"], to=TensorProto.FLOAT),
              helper.make_node("Reshape", ["first_f", "one"], ["first1"]),
              helper.make_node("Cast", ["first1"], [out], to=TensorProto.INT64)]


def constant_of_shape_from_input(declare_small: bool = False) -> bytes:
    """H2 as found: ConstantOfShape takes its length from the observation (registration runs
    zeros; `[5e8, 0, 0, 0]` then allocates 2 GB). `declare_small`: the file also declares
    the big value's shape as [1], which shape inference would keep if it were trusted."""
    nodes: list[Any] = []
    inits: list[Any] = []
    _obs_number(nodes, inits, "n")
    nodes += [helper.make_node("ConstantOfShape", ["n"], ["big"],
                               value=helper.make_tensor("v", TensorProto.FLOAT, [1], [0.0])),
              helper.make_node("ReduceSum", ["big"], ["s"], keepdims=0)]
    inputs = [helper.make_tensor_value_info("obs", TensorProto.FLOAT, ["N", 4])]
    outputs = [helper.make_tensor_value_info("q", TensorProto.FLOAT, ["N", 2])]
    nodes += [helper.make_node("MatMul", ["obs", "W"], ["h"]),
              helper.make_node("Add", ["h", "s"], ["q"])]
    inits.append(numpy_helper.from_array(W, "W"))
    g = helper.make_graph(nodes, "g", inputs, outputs, initializer=inits)
    if declare_small:
        g.value_info.append(helper.make_tensor_value_info("big", TensorProto.FLOAT, [1]))
    m = helper.make_model(g, opset_imports=[helper.make_opsetid("", 17)])
    m.ir_version = 8
    return m.SerializeToString()


def many_big_intermediates(count: int = 6, each: int = 4_000_000) -> bytes:
    """H2's second form: `count` values of `each` elements alive together, each under a
    per-tensor cap."""
    nodes: list[Any] = []
    inits = [numpy_helper.from_array(np.array([each], dtype=np.int64), "len")]
    for i in range(count):
        nodes += [helper.make_node("ConstantOfShape", ["len"], [f"big{i}"],
                                   value=helper.make_tensor("v", TensorProto.FLOAT, [1],
                                                            [float(i)])),
                  helper.make_node("ReduceSum", [f"big{i}"], [f"s{i}"], keepdims=0)]
    nodes.append(helper.make_node("Sum", [f"s{i}" for i in range(count)], ["s"]))
    return _linear_plus(nodes, inits, "s")


def batch_squared() -> bytes:
    """A value of (N, N) elements: memory quadratic in the batch."""
    return model([helper.make_node("Transpose", ["obs"], ["t"], perm=[1, 0]),
                  helper.make_node("MatMul", ["obs", "t"], ["nn"]),
                  helper.make_node("ReduceSum", ["nn"], ["s"], axes=[1], keepdims=1),
                  helper.make_node("MatMul", ["obs", "W"], ["h"]),
                  helper.make_node("Add", ["h", "s"], ["q"])],
                 [numpy_helper.from_array(W, "W")], opset=12)


def loop_trip_count_from_input() -> bytes:
    """H3 as found: a Loop whose trip count is the observation's first number."""
    nodes: list[Any] = []
    inits: list[Any] = [numpy_helper.from_array(np.array(True), "cond")]
    _obs_number(nodes, inits, "trips1")
    inits.append(numpy_helper.from_array(np.array([], dtype=np.int64), "scalar"))
    nodes.append(helper.make_node("Reshape", ["trips1", "scalar"], ["trips"]))
    body = helper.make_graph(
        [helper.make_node("Identity", ["c_in"], ["c_out"]),
         helper.make_node("Add", ["acc_in", "one_f"], ["acc_out"])], "body",
        [helper.make_tensor_value_info("i", TensorProto.INT64, []),
         helper.make_tensor_value_info("c_in", TensorProto.BOOL, []),
         helper.make_tensor_value_info("acc_in", TensorProto.FLOAT, [1])],
        [helper.make_tensor_value_info("c_out", TensorProto.BOOL, []),
         helper.make_tensor_value_info("acc_out", TensorProto.FLOAT, [1])],
        initializer=[numpy_helper.from_array(np.array([1.0], dtype=np.float32), "one_f")])
    inits.append(numpy_helper.from_array(np.array([0.0], dtype=np.float32), "acc0"))
    nodes += [helper.make_node("Loop", ["trips", "cond", "acc0"], ["acc"], body=body),
              helper.make_node("MatMul", ["obs", "W"], ["h"]),
              helper.make_node("Add", ["h", "acc"], ["q"])]
    inits.append(numpy_helper.from_array(W, "W"))
    return model(nodes, inits)


def batch_reduced() -> bytes:
    """M1: Q-values averaged over the batch: (1, 2) whatever the batch."""
    return model([helper.make_node("MatMul", ["obs", "W"], ["h"]),
                  helper.make_node("ReduceMean", ["h"], ["q"], axes=[0], keepdims=1)],
                 [numpy_helper.from_array(W, "W")], opset=12,
                 outputs=[helper.make_tensor_value_info("q", TensorProto.FLOAT, None)])


def wider(n: int = 3) -> bytes:
    """M1: n Q-values per observation (the agent has 2 actions), its output's shape not
    declared."""
    w = np.ones((4, n), dtype=np.float32)
    return model([helper.make_node("MatMul", ["obs", "W"], ["q"])],
                 [numpy_helper.from_array(w, "W")],
                 outputs=[helper.make_tensor_value_info("q", TensorProto.FLOAT, None)])


def gather_by_input() -> bytes:
    """Q-values looked up by the observation's first number: an index out of range makes
    ONNX Runtime fail at run time (its message must reach the client without our build's
    paths, L3)."""
    table = numpy_helper.from_array(W, "table")  # 4 rows of 2 Q-values
    return model([helper.make_node("Slice", ["obs", "zero", "one", "one"], ["first"]),
                  helper.make_node("Cast", ["first"], ["idx"], to=TensorProto.INT64),
                  helper.make_node("Gather", ["table", "idx"], ["rows"], axis=0),
                  helper.make_node("Squeeze", ["rows", "one"], ["q"])],
                 [table, numpy_helper.from_array(np.array([0], dtype=np.int64), "zero"),
                  numpy_helper.from_array(np.array([1], dtype=np.int64), "one")])


def slow(layers: int = 40, width: int = 1024, n_in: int = 4, n_actions: int = 2) -> bytes:
    """A legitimate-looking feed-forward network that is slow: `layers` (width x width)
    MatMuls sharing one weight (small file, many multiplications per observation); a batch of
    a few thousand observations takes many seconds."""
    rng = np.random.default_rng(0)
    inits = [numpy_helper.from_array((rng.standard_normal((n_in, width)) * 0.03)
                                     .astype(np.float32), "W1"),
             numpy_helper.from_array((rng.standard_normal((width, width)) * 0.03)
                                     .astype(np.float32), "Wh"),
             numpy_helper.from_array((rng.standard_normal((width, n_actions)) * 0.03)
                                     .astype(np.float32), "W3")]
    nodes = [helper.make_node("MatMul", ["obs", "W1"], ["h0"])]
    nodes += [helper.make_node("MatMul", [f"h{i}", "Wh"], [f"h{i + 1}"]) for i in range(layers)]
    nodes.append(helper.make_node("MatMul", [f"h{layers}", "W3"], ["q"]))
    return model(nodes, inits,
                 inputs=[helper.make_tensor_value_info("obs", TensorProto.FLOAT, ["N", n_in])],
                 outputs=[helper.make_tensor_value_info("q", TensorProto.FLOAT,
                                                        ["N", n_actions])])


def padded(size: int) -> bytes:
    """`linear` with an unused initializer that makes the file about `size` bytes."""
    pad = numpy_helper.from_array(np.zeros(max(1, size // 4), dtype=np.float32), "pad")
    return model([helper.make_node("MatMul", ["obs", "W"], ["h"]),
                  helper.make_node("Add", ["h", "B"], ["q"])],
                 [numpy_helper.from_array(W, "W"), numpy_helper.from_array(B, "B"), pad])
