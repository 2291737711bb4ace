"""ONNX uploads checked before anything runs them: what the file may hold, and that it fits the
agent (input and output shapes, finite answers, the uploader's probes).

ONNX files have carried path traversals (external data read from anywhere, CVE-2022-25882,
CVE-2024-27318, CVE-2024-5187) and memory exhaustion; so a model is parsed from bytes only
and refused, before ONNX Runtime sees it, when it has any tensor with external data (anywhere:
initializers, sparse ones, every attribute of every node, sparse values and their indices), an
operator outside the default domains, a sequence, map or optional type, an opset outside
`OPSETS`, a local function, or more nodes, parameters or intermediate elements than the
budgets allow. Each refusal is a 422 naming its reason.

A Q-network is a feed-forward function of its observation, so only the operators of
`OPERATORS` are accepted (no control flow: a `Loop` whose trip count is the input would hold a
worker for as long as it likes), no operator may take an output's shape from the observation's
values (a `ConstantOfShape` of the input would size its memory by the request), and the shape
of every value is inferred (`plan`) for batches of 1, 2 and 3 observations: each must be known
before the model runs, and grow with the batch in one dimension at most, linearly. What one
observation needs, every value of the graph together, is bounded (XRL_MAX_NETWORK_ELEMENTS),
and the runner sizes its forward passes by it (`service.registry.onnx_shapes`).

The uploader's probes are checked in `service.registry.onnx_probes`; the model runs on
`service.explain.runner`'s runner, the one that serves it.
"""

from __future__ import annotations

import math
from collections.abc import Iterator
from dataclasses import dataclass
from typing import Any

import numpy as np

from service import errors
from service.explain.runner import OnnxRunner, make_session
from service.registry.onnx_shapes import plan
from service.settings import ModelLimits, RunLimits

OPSETS = (11, 23)
"""The default domain's opset versions accepted (both ends included)."""
DOMAINS = frozenset({"", "ai.onnx", "ai.onnx.ml"})
"""The default ONNX domains: any other operator domain (a runtime's custom ops) is refused."""
FORBIDDEN_OPS = frozenset({
    "SequenceAt", "SequenceConstruct", "SequenceEmpty", "SequenceErase", "SequenceInsert",
    "SequenceLength", "SequenceMap", "SplitToSequence", "ConcatFromSequence", "Optional",
    "OptionalGetElement", "OptionalHasElement", "ZipMap", "CastMap", "DictVectorizer",
})
"""Operators whose values are sequences, maps or optionals: a Q-network needs none."""
OPERATORS = frozenset({
    # layers
    "Gemm", "MatMul", "Conv", "ConvTranspose", "BatchNormalization", "LayerNormalization",
    "InstanceNormalization", "GroupNormalization", "LRN", "MaxPool", "AveragePool", "LpPool",
    "GlobalAveragePool", "GlobalMaxPool", "Dropout", "Einsum",
    # activations and element-wise arithmetic
    "Relu", "LeakyRelu", "PRelu", "Elu", "Selu", "Celu", "Gelu", "Mish", "Sigmoid",
    "HardSigmoid", "HardSwish", "Tanh", "Softplus", "Softsign", "Softmax", "LogSoftmax",
    "ThresholdedRelu", "Erf", "Exp", "Log", "Sqrt", "Abs", "Neg", "Reciprocal", "Pow", "Sign",
    "Floor", "Ceil", "Round", "Clip", "Min", "Max", "Sum", "Mean", "Add", "Sub", "Mul", "Div",
    "Mod", "Where", "Equal", "Greater", "GreaterOrEqual", "Less", "LessOrEqual", "Not", "And",
    "Or", "Xor", "IsNaN", "IsInf", "Cast", "CastLike", "Sin", "Cos", "Tan", "Atan", "Sinh",
    "Cosh", "Asinh", "Acosh", "Atanh", "Asin", "Acos",
    # reductions
    "ReduceMean", "ReduceSum", "ReduceMax", "ReduceMin", "ReduceProd", "ReduceL1", "ReduceL2",
    "ReduceLogSumExp", "ReduceSumSquare", "ArgMax", "ArgMin", "CumSum",
    # shapes (those taking a shape as an input only where it is not the observation's values:
    # onnx_shapes.SHAPE_INPUTS)
    "Constant", "Identity", "Shape", "Size", "Reshape", "Flatten", "Transpose", "Squeeze",
    "Unsqueeze", "Concat", "Split", "Slice", "Gather", "GatherElements", "Expand", "Tile",
    "ConstantOfShape", "Range", "Pad", "DepthToSpace", "SpaceToDepth",
})
"""The operators a Q-network is made of: what torch's and our exporters (xrl_core.convert)
emit for MLPs, CNNs and their heads, and the common layers beside them. No control flow
(Loop, If, Scan), nothing whose output's size depends on the input's values (NonZero,
Unique, Compress, TopK, OneHot), no recurrent or random operators."""
FIELD = "model"


def _bad(message: str) -> errors.BadArtifact:
    return errors.BadArtifact(FIELD, message)


@dataclass
class OnnxSpec:
    """What the optional `spec` JSON says about an ONNX upload."""

    input: str | None = None
    q_output: str | None = None
    success_output: str | None = None
    channels_first: bool = False
    """The model takes images (N, C, H, W): the service transposes the agent's (H, W, C)."""
    divide_by: float = 1.0
    """The observation is divided by this first (255 for a model that wants uint8 in [0, 1])."""

    @classmethod
    def parse(cls, spec: dict[str, Any]) -> OnnxSpec:
        known = set(cls.__dataclass_fields__)
        extra = sorted(set(spec) - known)
        if extra:
            raise errors.InvalidInput("spec", f"unknown keys {extra} for architecture 'onnx'; "
                                              f"expected some of {sorted(known)}")
        for k in ("input", "q_output", "success_output"):
            if spec.get(k) is not None and not isinstance(spec[k], str):
                raise errors.InvalidInput(["spec", k], "expected the name of a model "
                                                       "input or output (a string)")
        if not isinstance(spec.get("channels_first", False), bool):
            raise errors.InvalidInput(["spec", "channels_first"], "expected true or false")
        d = spec.get("divide_by", 1.0)
        if isinstance(d, bool) or not isinstance(d, int | float) or not (
                math.isfinite(d) and d > 0):
            raise errors.InvalidInput(["spec", "divide_by"], "expected a positive number")
        return cls(**{**spec, "divide_by": float(d)})


def _tensors_of(graph: Any) -> Iterator[tuple[str, Any]]:
    """Every tensor a graph holds: initializers, sparse ones, Constant attributes, subgraphs'."""
    for t in graph.initializer:
        yield t.name, t
    for s in graph.sparse_initializer:
        yield s.values.name, s.values
        yield f"{s.values.name} (indices)", s.indices
    for node in graph.node:
        for a in node.attribute:
            if a.HasField("t"):
                yield f"{node.name or node.op_type}.{a.name}", a.t
            for t in a.tensors:
                yield f"{node.name or node.op_type}.{a.name}", t
            sparse = ([a.sparse_tensor] if a.HasField("sparse_tensor") else []) + list(
                a.sparse_tensors)
            for sp in sparse:  # ONNX Runtime reads the indices' external data as the values'
                yield f"{node.name or node.op_type}.{a.name}", sp.values
                yield f"{node.name or node.op_type}.{a.name} (indices)", sp.indices
            for g in _subgraphs(a):
                yield from _tensors_of(g)


def _subgraphs(attribute: Any) -> list[Any]:
    return ([attribute.g] if attribute.HasField("g") else []) + list(attribute.graphs)


def _nodes_of(graph: Any) -> Iterator[Any]:
    for node in graph.node:
        yield node
        for a in node.attribute:
            for g in _subgraphs(a):
                yield from _nodes_of(g)


def _value_infos(graph: Any) -> Iterator[Any]:
    yield from graph.input
    yield from graph.output
    yield from graph.value_info
    for node in graph.node:
        for a in node.attribute:
            for g in _subgraphs(a):
                yield from _value_infos(g)


def _elements(dims: Any) -> int:
    return math.prod(int(d) for d in dims)


def _check_tensor(name: str, t: Any) -> int:
    """The tensor's element count, after checking it is stored inside the file and whole."""
    from onnx import TensorProto, helper

    if t.data_location == TensorProto.EXTERNAL or len(t.external_data):
        raise _bad(f"tensor {name!r} refers to external data; the model must be one "
                   f"self-contained file (external data is never read)")
    if any(d < 0 for d in t.dims):
        raise _bad(f"tensor {name!r} has a negative dimension {list(t.dims)}")
    n = _elements(t.dims)
    if t.raw_data:
        size = helper.tensor_dtype_to_np_dtype(t.data_type).itemsize \
            if t.data_type not in (TensorProto.STRING, TensorProto.UNDEFINED) else 0
        if size == 0:
            raise _bad(f"tensor {name!r} has an unsupported data type {t.data_type}")
        if len(t.raw_data) != n * size:
            raise _bad(f"tensor {name!r} declares {n} elements of dims {list(t.dims)} but "
                       f"holds {len(t.raw_data)} bytes")
    return n


def parse_model(data: bytes, max_bytes: int, max_nodes: int, max_parameters: int) -> Any:
    """The ModelProto of `data`, refused (BadArtifact) unless every rule of this module holds."""
    import onnx
    from google.protobuf.message import DecodeError

    if len(data) > max_bytes:
        raise _bad(f"the file has {len(data)} bytes, more than the limit of {max_bytes} "
                   f"(XRL_MAX_MODEL_BYTES)")
    if not data:
        raise _bad("the file is empty; expected an .onnx model")
    try:
        model = onnx.load_model_from_string(data)
    except (DecodeError, ValueError, RuntimeError) as e:
        raise _bad(f"not a valid ONNX file: {e}") from e
    if not model.HasField("graph") or not len(model.graph.output):
        raise _bad("not a valid ONNX file: it has no graph with outputs")
    if len(model.training_info):
        raise _bad("the model carries training information (initialisation graphs); export "
                   "it for inference only")
    if len(model.functions):
        raise _bad(f"the model defines {len(model.functions)} local functions; export it "
                   f"without them (plain operators of the default domains)")
    default = None
    for op in model.opset_import:
        if op.domain not in DOMAINS:
            raise _bad(f"the model imports the operator domain {op.domain!r}; only the default "
                       f"ONNX domains are accepted ({sorted(d for d in DOMAINS if d)} and '')")
        if op.domain in ("", "ai.onnx"):
            default = op.version
    if default is None or not OPSETS[0] <= default <= OPSETS[1]:
        raise _bad(f"the model's opset is {default}; accepted are {OPSETS[0]} to {OPSETS[1]} "
                   f"of the default domain (re-export it with opset_version in that range)")
    nodes = 0
    for node in _nodes_of(model.graph):
        nodes += 1
        if node.domain not in DOMAINS:
            raise _bad(f"operator {node.op_type!r} of domain {node.domain!r} is outside the "
                       f"default ONNX domains")
        if node.op_type in FORBIDDEN_OPS:
            raise _bad(f"operator {node.op_type!r} makes sequences, maps or optionals; a "
                       f"Q-network needs tensors only")
        if not onnx.defs.has(node.op_type, node.domain):
            raise _bad(f"unknown operator {node.op_type!r} in domain {node.domain or 'ai.onnx'!r}")
        if node.op_type not in OPERATORS or node.domain not in ("", "ai.onnx"):
            raise _bad(f"operator {node.op_type!r} is not one a Q-network is made of: it "
                       f"must be a feed-forward function of its observation (layers, "
                       f"activations, shapes; no control flow, nothing whose output's size "
                       f"depends on the input's values)")
        if any(_subgraphs(a) for a in node.attribute):
            raise _bad(f"operator {node.op_type!r} carries a subgraph; a Q-network needs none")
    if nodes > max_nodes:
        raise _bad(f"the graph has {nodes} nodes, more than the limit of {max_nodes} "
                   f"(XRL_MAX_MODEL_NODES)")
    for vi in _value_infos(model.graph):
        kind = vi.type.WhichOneof("value")
        if kind not in (None, "tensor_type"):
            raise _bad(f"value {vi.name!r} is of {kind.replace('_type', '')} type; only "
                       f"tensors are accepted")
    parameters = sum(_check_tensor(name, t) for name, t in _tensors_of(model.graph))
    if parameters > max_parameters:
        raise _bad(f"the model holds {parameters} parameters, more than the limit of "
                   f"{max_parameters} (XRL_MAX_NETWORK_PARAMETERS)")
    return model


def _dims(vi: Any) -> list[int | str | None]:
    """A value's shape: ints where fixed, names where symbolic, None where unknown."""
    out: list[int | str | None] = []
    for d in vi.type.tensor_type.shape.dim:
        which = d.WhichOneof("value")
        out.append(d.dim_value if which == "dim_value" else d.dim_param or None)
    return out


def _pick(names: list[str], wanted: str | None, what: str, key: str) -> str:
    if wanted is not None:
        if wanted not in names:
            raise errors.InvalidInput(["spec", key], f"the model has no {what} {wanted!r}; "
                                                     f"its {what}s are {names}")
        return wanted
    return names[0]


def check_model(data: bytes, spec_obj: dict[str, Any], observation: dict[str, Any],
                n_actions: int, limits: ModelLimits,
                run_limits: RunLimits | None = None) -> tuple[dict[str, Any], Any]:
    """The artifact's meta for an ONNX upload and a runner on it, refused unless the model is
    safe (`parse_model`, `plan`) and maps the agent's observations onto one Q-value per
    action."""
    from onnx import TensorProto

    spec = OnnxSpec.parse(spec_obj)
    model = parse_model(data, limits.max_bytes, limits.max_nodes, limits.max_parameters)
    g = model.graph
    init = {t.name for t in g.initializer}
    inputs = [vi for vi in g.input if vi.name not in init]
    if len(inputs) != 1 and spec.input is None:
        raise _bad(f"the model has {len(inputs)} inputs {[i.name for i in inputs]}; expected "
                   f"one, the observation batch")
    in_name = _pick([i.name for i in inputs], spec.input, "input", "input")
    if len(inputs) != 1:
        raise _bad(f"the model has {len(inputs)} inputs; expected one, the observation batch")
    vi = inputs[0]
    if vi.type.tensor_type.elem_type != TensorProto.FLOAT:
        raise _bad(f"input {in_name!r} is of ONNX type {vi.type.tensor_type.elem_type}; "
                   f"expected float32 (type 1)")
    shape = list(observation["shape"])
    if spec.channels_first:
        if len(shape) != 3:
            raise errors.InvalidInput(["spec", "channels_first"], f"needs image observations "
                                      f"(H, W, C); the agent's shape is {shape}")
        shape = [shape[2], shape[0], shape[1]]
    want = ["batch", *shape]
    dims = _dims(vi)
    layout = "(N, C, H, W)" if spec.channels_first else f"(N, *{tuple(observation['shape'])})"
    if dims and len(dims) != len(want):
        raise errors.BadShape(FIELD, f"input {in_name!r} has {len(dims)} dimensions "
                                     f"{dims}; the agent's observations need {len(want)}: "
                                     f"{layout} = {want}")
    for i, (d, w) in enumerate(zip(dims, want, strict=False)):
        if i and isinstance(d, int) and d != w:
            raise errors.BadShape(FIELD, f"input {in_name!r} dimension {i} is {d}; the agent's "
                                         f"observations {layout} need {w} there")
    batch_fixed = bool(dims) and isinstance(dims[0], int)
    if batch_fixed and dims[0] != 1:
        raise errors.BadShape(FIELD, f"input {in_name!r} dimension 0 (the batch) is {dims[0]}; "
                                     f"expected a symbolic batch dimension, or 1")

    outs = [o.name for o in g.output]
    if len(outs) > 2 and spec.q_output is None:
        raise errors.InvalidInput("spec", f"the model has {len(outs)} outputs {outs}; name the "
                                          f"Q-values in spec.q_output (and the success head in "
                                          f"spec.success_output)")
    q_name = _pick(outs, spec.q_output, "output", "q_output")
    p_name: str | None = None
    if spec.success_output is not None:
        p_name = _pick(outs, spec.success_output, "output", "success_output")
    elif spec.q_output is None and len(outs) == 2:
        p_name = outs[1]
    for o in g.output:
        if o.name in (q_name, p_name):
            od = _dims(o)
            if od and (len(od) != 2 or (isinstance(od[1], int) and od[1] != n_actions)):
                raise errors.BadShape(FIELD, f"output {o.name!r} has shape {od}; the agent's "
                                             f"{n_actions} actions need (N, {n_actions})")
    row_elements = plan(model, in_name, shape, batch_fixed, limits.max_elements,
                        [o for o in (q_name, p_name) if o is not None], n_actions)
    meta = {"architecture": "onnx", "input": in_name, "q_output": q_name,
            "success_output": p_name, "success_head": p_name is not None,
            "channels_first": spec.channels_first, "divide_by": spec.divide_by,
            "batch_fixed": batch_fixed, "opset": _default_opset(model),
            "nodes": sum(1 for _ in _nodes_of(g)),
            "parameters": sum(_check_tensor(n, t) for n, t in _tensors_of(g)),
            "row_elements": row_elements}
    run = OnnxRunner(make_session(data), meta, n_actions, run_limits or RunLimits(),
                     field=FIELD)
    q, _ = run(np.zeros([1, *observation["shape"]], dtype=np.float32))  # shapes: the runner's
    if not np.isfinite(q).all():
        raise _bad("the model gives non-finite Q-values for an all-zero observation")
    return meta, run


def _default_opset(model: Any) -> int:
    return next(int(o.version) for o in model.opset_import if o.domain in ("", "ai.onnx"))
