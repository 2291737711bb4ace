"""ONNX uploads checked before anything runs them: what the file may hold, and that it fits the
agent (input and output shapes, finite answers, the uploader's probes).

ONNX files have carried path traversals (external data read from anywhere, CVE-2022-25882,
CVE-2024-27318, CVE-2024-5187) and memory exhaustion; so a model is parsed from bytes only
and refused, before ONNX Runtime sees it, when it has any tensor with external data, an
operator outside the default domains, a sequence, map or optional type, an opset outside
`OPSETS`, a local function, or more nodes, parameters or intermediate elements than the
budgets allow. Each refusal is a 422 naming its reason.

Longer than the guide (about 460 lines) because it holds two jobs that belong apart: the
checks above, and `make_session`/`OnnxRunner`, which run a model (the checks' probes and
service.explain.onnx's serving both use them). Moving the runner to service/explain is open
work.
"""

from __future__ import annotations

import math
from collections.abc import Iterator
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from service import errors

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
MAX_ELEMENTS = 50_000_000
"""Most elements any tensor the shape inference can size may have, for one observation."""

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
        yield s.indices.name, s.indices
    for node in graph.node:
        for a in node.attribute:
            if a.HasField("t"):
                yield f"{node.name or node.op_type}.{a.name}", a.t
            for t in a.tensors:
                yield f"{node.name or node.op_type}.{a.name}", t
            if a.HasField("sparse_tensor"):
                yield f"{node.name or node.op_type}.{a.name}", a.sparse_tensor.values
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


def _check_sizes(model: Any, batch_dim: str) -> None:
    """Refuse a graph whose shape inference, for one observation, sizes a tensor too large."""
    import onnx

    try:
        inferred = onnx.shape_inference.infer_shapes(model, data_prop=True)
    except Exception as e:  # noqa: BLE001 - onnx raises several types for bad graphs
        raise _bad(f"the graph's shapes do not check: {str(e).splitlines()[0][:300]}") from e
    for vi in _value_infos(inferred.graph):
        dims = _dims(vi)
        fixed = [1 if d == batch_dim else d for d in dims]
        if dims and all(isinstance(d, int) for d in fixed):
            n = math.prod(int(str(d)) for d in fixed)
            if n > MAX_ELEMENTS:
                raise _bad(f"value {vi.name!r} would have {n} elements for one observation, "
                           f"more than the limit of {MAX_ELEMENTS}")


def _pick(names: list[str], wanted: str | None, what: str, key: str) -> str:
    if wanted is not None:
        if wanted not in names:
            raise errors.InvalidInput(["spec", key], f"the model has no {what} {wanted!r}; "
                                                     f"its {what}s are {names}")
        return wanted
    return names[0]


def check_model(data: bytes, spec_obj: dict[str, Any], observation: dict[str, Any],
                n_actions: int, *, max_bytes: int, max_nodes: int,
                max_parameters: int) -> tuple[dict[str, Any], Any]:
    """The artifact's meta for an ONNX upload and a session on it, refused unless the model is
    safe (`parse_model`) and maps the agent's observations onto one Q-value per action."""
    from onnx import TensorProto

    spec = OnnxSpec.parse(spec_obj)
    model = parse_model(data, max_bytes, max_nodes, max_parameters)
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
    batch_name = dims[0] if dims and isinstance(dims[0], str) else "\0batch"
    _check_sizes(model, str(batch_name))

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
    meta = {"architecture": "onnx", "input": in_name, "q_output": q_name,
            "success_output": p_name, "success_head": p_name is not None,
            "channels_first": spec.channels_first, "divide_by": spec.divide_by,
            "batch_fixed": batch_fixed, "opset": _default_opset(model),
            "nodes": sum(1 for _ in _nodes_of(g)),
            "parameters": sum(_check_tensor(n, t) for n, t in _tensors_of(g))}
    session = make_session(data)
    run = OnnxRunner(session, meta)
    q, p = run(np.zeros([1, *observation["shape"]], dtype=np.float32))
    if q.shape != (1, n_actions):
        raise errors.BadShape(FIELD, f"output {q_name!r} gives shape {list(q.shape)} for one "
                                     f"observation; the agent's {n_actions} actions need "
                                     f"[1, {n_actions}]")
    if p is not None and p.shape != (1, n_actions):
        raise errors.BadShape(FIELD, f"output {p_name!r} gives shape {list(p.shape)} for one "
                                     f"observation; expected [1, {n_actions}]")
    if not np.isfinite(q).all():
        raise _bad("the model gives non-finite Q-values for an all-zero observation")
    return meta, run


def _default_opset(model: Any) -> int:
    return next(int(o.version) for o in model.opset_import if o.domain in ("", "ai.onnx"))


def make_session(data: bytes) -> Any:
    """An ONNX Runtime session on the model's bytes: one thread, nothing read from disk."""
    import onnxruntime as ort

    opts = ort.SessionOptions()
    opts.intra_op_num_threads = 1
    opts.inter_op_num_threads = 1
    opts.execution_mode = ort.ExecutionMode.ORT_SEQUENTIAL
    opts.log_severity_level = 3
    try:
        return ort.InferenceSession(data, sess_options=opts, providers=["CPUExecutionProvider"])
    except Exception as e:  # noqa: BLE001 - ORT raises its own Fail/InvalidGraph types
        raise _bad(f"ONNX Runtime cannot load the model: {str(e).splitlines()[0][:300]}") from e


class OnnxRunner:
    """Observations in, (Q-values, success estimates or None) out, on an ONNX Runtime session."""

    def __init__(self, session: Any, meta: dict[str, Any]):
        self.session = session
        self.input = meta["input"]
        self.outputs = [meta["q_output"]] + ([meta["success_output"]]
                                             if meta.get("success_output") else [])
        self.channels_first = bool(meta.get("channels_first"))
        self.divide_by = float(meta.get("divide_by", 1.0))
        self.batch_fixed = bool(meta.get("batch_fixed"))

    def __call__(self, x: NDArray[Any]) -> tuple[NDArray[np.float64], NDArray[np.float64] | None]:
        x = np.asarray(x, dtype=np.float32)
        if self.divide_by != 1.0:
            x = x / np.float32(self.divide_by)
        if self.channels_first:
            x = x.transpose(0, 3, 1, 2)
        x = np.ascontiguousarray(x)
        if self.batch_fixed and len(x) != 1:
            parts = [self._run(x[i:i + 1]) for i in range(len(x))]
            q = np.concatenate([a for a, _ in parts])
            p = None if parts[0][1] is None else np.concatenate(
                [b for _, b in parts if b is not None])
            return q, p
        return self._run(x)

    def _run(self, x: NDArray[np.float32]) -> tuple[NDArray[np.float64],
                                                    NDArray[np.float64] | None]:
        try:
            res = self.session.run(self.outputs, {self.input: x})
        except Exception as e:  # noqa: BLE001 - ORT's own error types
            raise errors.InvalidInput("state", f"the agent's model cannot compute this input: "
                                               f"{str(e).splitlines()[0][:300]}") from e
        q = np.asarray(res[0], dtype=np.float64).reshape(len(x), -1)
        p = None if len(res) < 2 else np.asarray(res[1], dtype=np.float64).reshape(len(x), -1)
        return q, p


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
