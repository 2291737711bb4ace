"""Hand-built ONNX files for the upload tests: a valid tiny Q-network, and crafted bad ones."""

from __future__ import annotations

from typing import Any

import numpy as np
import onnx
from onnx import TensorProto, helper, numpy_helper

W = np.array([[1.0, -1.0], [0.5, 0.25], [0.0, 1.0], [-0.5, 0.5]], dtype=np.float32)
B = np.array([0.1, 0.2], dtype=np.float32)


def q_of(x: np.ndarray) -> np.ndarray:
    """The linear model's Q-values, computed in numpy: what its probes expect."""
    return x.astype(np.float32) @ W + B


def model(nodes: list[Any], inits: list[Any], *, inputs: Any = None, outputs: Any = None,
          opset: int = 17, extra_opsets: list[Any] | None = None, **kw: Any) -> bytes:
    inputs = inputs or [helper.make_tensor_value_info("obs", TensorProto.FLOAT, ["N", 4])]
    outputs = outputs or [helper.make_tensor_value_info("q", TensorProto.FLOAT, ["N", 2])]
    g = helper.make_graph(nodes, "g", inputs, outputs, initializer=inits)
    m = helper.make_model(g, opset_imports=[helper.make_opsetid("", opset),
                                            *(extra_opsets or [])], **kw)
    m.ir_version = 8
    return m.SerializeToString()


def linear(**kw: Any) -> bytes:
    """obs (N, 4) -> q = obs @ W + B (N, 2)."""
    return model([helper.make_node("MatMul", ["obs", "W"], ["h"]),
                  helper.make_node("Add", ["h", "B"], ["q"])],
                 [numpy_helper.from_array(W, "W"), numpy_helper.from_array(B, "B")], **kw)


def two_heads(order: tuple[str, str] = ("q", "p")) -> bytes:
    """q as `linear`, p = sigmoid(q); outputs in `order`."""
    outs = [helper.make_tensor_value_info(n, TensorProto.FLOAT, ["N", 2]) for n in order]
    return model([helper.make_node("MatMul", ["obs", "W"], ["h"]),
                  helper.make_node("Add", ["h", "B"], ["q"]),
                  helper.make_node("Sigmoid", ["q"], ["p"])],
                 [numpy_helper.from_array(W, "W"), numpy_helper.from_array(B, "B")],
                 outputs=outs)


def with_external_data() -> bytes:
    t = numpy_helper.from_array(W, "W")
    t.ClearField("raw_data")
    t.data_location = TensorProto.EXTERNAL
    for k, v in (("location", "../../../../etc/passwd"), ("offset", "0"), ("length", "32")):
        e = t.external_data.add()
        e.key, e.value = k, v
    return model([helper.make_node("MatMul", ["obs", "W"], ["h"]),
                  helper.make_node("Add", ["h", "B"], ["q"])],
                 [t, numpy_helper.from_array(B, "B")])


def custom_op() -> bytes:
    return model([helper.make_node("FusedGemm", ["obs", "W", "B"], ["q"],
                                   domain="com.microsoft")],
                 [numpy_helper.from_array(W, "W"), numpy_helper.from_array(B, "B")],
                 extra_opsets=[helper.make_opsetid("com.microsoft", 1)])


def sequence_output() -> bytes:
    seq = helper.make_tensor_sequence_value_info("q", TensorProto.FLOAT, None)
    return model([helper.make_node("SequenceConstruct", ["obs"], ["q"])], [], outputs=[seq])


def huge_intermediate() -> bytes:
    """A few bytes that ask for a 10^10-element tensor (memory exhaustion)."""
    shape = numpy_helper.from_array(np.array([100_000, 100_000], dtype=np.int64), "shape")
    return model([helper.make_node("ConstantOfShape", ["shape"], ["big"]),
                  helper.make_node("ReduceSum", ["big"], ["s"], keepdims=0),
                  helper.make_node("MatMul", ["obs", "W"], ["h"]),
                  helper.make_node("Add", ["h", "s"], ["q"])],
                 [shape, numpy_helper.from_array(W, "W")])


def lying_tensor() -> bytes:
    """An initializer that declares more elements than it holds."""
    t = numpy_helper.from_array(W, "W")
    t.dims[0] = 4_000_000
    return model([helper.make_node("MatMul", ["obs", "W"], ["h"]),
                  helper.make_node("Add", ["h", "B"], ["q"])],
                 [t, numpy_helper.from_array(B, "B")])


def local_function() -> bytes:
    f = helper.make_function("my.fns", "Lin", ["x"], ["y"],
                             [helper.make_node("Identity", ["x"], ["y"])],
                             [helper.make_opsetid("", 17)])
    g = helper.make_graph([helper.make_node("Lin", ["obs"], ["q"], domain="my.fns")], "g",
                          [helper.make_tensor_value_info("obs", TensorProto.FLOAT, ["N", 4])],
                          [helper.make_tensor_value_info("q", TensorProto.FLOAT, ["N", 2])])
    m = helper.make_model(g, functions=[f], opset_imports=[helper.make_opsetid("", 17),
                                                           helper.make_opsetid("my.fns", 1)])
    return m.SerializeToString()


def reciprocal() -> bytes:
    """q = 1 / (obs - 1) summed into two columns: finite at zero, infinite at obs = 1."""
    one = numpy_helper.from_array(np.ones(4, dtype=np.float32), "one")
    return model([helper.make_node("Sub", ["obs", "one"], ["d"]),
                  helper.make_node("Reciprocal", ["d"], ["r"]),
                  helper.make_node("MatMul", ["r", "W"], ["q"])],
                 [one, numpy_helper.from_array(W, "W")])


def chain(n: int) -> bytes:
    """`linear` then n Identity nodes."""
    nodes = [helper.make_node("MatMul", ["obs", "W"], ["h"]),
             helper.make_node("Add", ["h", "B"], ["x0"])]
    nodes += [helper.make_node("Identity", [f"x{i}"], [f"x{i + 1}"]) for i in range(n)]
    nodes.append(helper.make_node("Identity", [f"x{n}"], ["q"]))
    return model(nodes, [numpy_helper.from_array(W, "W"), numpy_helper.from_array(B, "B")])


def check(data: bytes) -> None:
    onnx.checker.check_model(onnx.load_model_from_string(data))
