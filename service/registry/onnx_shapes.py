"""The shapes of an ONNX upload's values, inferred before anything runs it (`plan`): none may
come from the observation's values, each must be known for batches of 1, 2 and 3
observations and grow with the batch in one dimension at most, linearly, and what one
observation needs, every value together, is bounded (XRL_MAX_NETWORK_ELEMENTS). What the
file may hold otherwise is `service.registry.onnx_checks`'s."""

from __future__ import annotations

import math
from typing import Any

from service import errors

FIELD = "model"


def _bad(message: str) -> errors.BadArtifact:
    return errors.BadArtifact(FIELD, message)


SHAPE_INPUTS = {
    "Reshape": (1,), "Expand": (1,), "Tile": (1,), "ConstantOfShape": (0,), "Range": (0, 1, 2),
    "Slice": (1, 2, 3, 4), "Pad": (1, 2, 3), "Squeeze": (1,), "Unsqueeze": (1,), "Split": (1,),
    "ReduceMean": (1,), "ReduceSum": (1,), "ReduceMax": (1,), "ReduceMin": (1,),
    "ReduceProd": (1,), "ReduceL1": (1,), "ReduceL2": (1,), "ReduceLogSumExp": (1,),
    "ReduceSumSquare": (1,), "CumSum": (1,),
}
"""The inputs (by position) of allowed operators that say an output's shape: they may come
from constants and from the input's shape (Shape, Size), never from its values."""
SHAPE_ONLY = frozenset({"Shape", "Size"})
"""Operators whose outputs depend on their input's shape only, not on its values."""
BATCHES = (1, 2, 3)
"""The batch sizes the shapes are inferred for: a value must be the same for all of them, or
grow in one dimension by exactly the batch size."""


def _value_dependent(graph: Any) -> set[str]:
    """The names of the values that depend on the observation's values (not only its shape):
    the graph's inputs and everything computed from them but through Shape or Size. Nodes
    may come in any order (ONNX Runtime sorts them), so it is worked out to a fixed point."""
    init = {t.name for t in graph.initializer} | {
        s.values.name for s in graph.sparse_initializer}
    tainted = {vi.name for vi in graph.input if vi.name not in init}
    changed = True
    while changed:
        changed = False
        for node in graph.node:
            if node.op_type in SHAPE_ONLY or not any(i in tainted for i in node.input):
                continue
            for o in node.output:
                if o and o not in tainted:
                    tainted.add(o)
                    changed = True
    return tainted


def _shapes_at(model: Any, in_name: str, shape: list[int], batch: int) -> dict[str, list[int]]:
    """Every node output's shape, inferred with the input fixed to (batch, *shape); refused
    where one is not known before the model runs."""
    import onnx

    m = onnx.ModelProto()
    m.CopyFrom(model)
    g = m.graph
    # Shapes the file declares are dropped: inference would keep a declared shape it cannot
    # check (a ConstantOfShape's output declared [1]), and ONNX Runtime does not trust them.
    del g.value_info[:]
    for o in g.output:
        o.type.tensor_type.ClearField("shape")
    for vi in g.input:
        if vi.name == in_name:
            vi.type.tensor_type.ClearField("shape")
            for d in [batch, *shape]:
                vi.type.tensor_type.shape.dim.add().dim_value = d
    try:
        inferred = onnx.shape_inference.infer_shapes(m, check_type=True, strict_mode=True,
                                                     data_prop=True)
    except Exception as e:  # noqa: BLE001 - onnx raises several types for bad graphs
        raise _bad(f"the graph's shapes do not check: {str(e).splitlines()[0][:300]}") from e
    known: dict[str, list[int]] = {}
    for vi in [*inferred.graph.value_info, *inferred.graph.output]:
        t = vi.type.tensor_type
        if vi.type.WhichOneof("value") == "tensor_type" and t.HasField("shape") and all(
                d.WhichOneof("value") == "dim_value" for d in t.shape.dim):
            known[vi.name] = [int(d.dim_value) for d in t.shape.dim]
    out: dict[str, list[int]] = {}
    for node in inferred.graph.node:
        for o in node.output:
            if not o:
                continue
            if o not in known:
                raise _bad(f"the shape of value {o!r} (output of {node.op_type!r}) cannot be "
                           f"known before the model runs; a Q-network's shapes follow its "
                           f"input's shape only")
            out[o] = known[o]
    return out


def plan(model: Any, in_name: str, shape: list[int], batch_fixed: bool, max_elements: int,
         outputs: list[str], n_actions: int) -> int:
    """The elements one observation needs, every value of the graph together, after refusing
    a graph whose shapes depend on the observation's values, are unknown before it runs, grow
    other than linearly with the batch, or need more than `max_elements` for one observation,
    and one whose `outputs` are not (batch, n_actions). `shape`: the input's shape without
    the batch, as the model takes it."""
    tainted = _value_dependent(model.graph)
    for node in model.graph.node:
        for i in SHAPE_INPUTS.get(node.op_type, ()):
            if i < len(node.input) and node.input[i] in tainted:
                raise _bad(f"operator {node.op_type!r} ({node.name or node.output[0]!r}) takes "
                           f"an output's shape from the observation's values (its input "
                           f"{i}, {node.input[i]!r}); a Q-network's shapes may follow its "
                           f"input's shape only")
    sized = [_shapes_at(model, in_name, shape, b) for b in (BATCHES[:1] if batch_fixed
                                                                else BATCHES)]
    for b, shapes in zip(BATCHES, sized, strict=False):
        for o in outputs:
            if shapes.get(o) != [b, n_actions]:
                raise errors.BadShape(FIELD, f"output {o!r} has shape {shapes.get(o)} for {b} "
                                             f"observation(s); the agent's {n_actions} actions "
                                             f"need [{b}, {n_actions}]")
    total = math.prod(shape)
    for name, one in sized[0].items():
        n = math.prod(one)
        if n > max_elements:
            raise _bad(f"value {name!r} would have {n} elements for one observation, more than "
                       f"the limit of {max_elements} (XRL_MAX_NETWORK_ELEMENTS)")
        for b, more in zip(BATCHES[1:], sized[1:], strict=False):
            grown = [(k, d, e) for k, (d, e) in enumerate(zip(one, more[name], strict=False))
                     if d != e]
            if len(more[name]) != len(one) or len(grown) > 1 or (
                    grown and grown[0][2] != b * grown[0][1]):
                raise _bad(f"value {name!r} has shape {one} for one observation and "
                           f"{more[name]} for {b}: only one dimension may grow with the "
                           f"batch, by the batch size")
        total += n
    if total > max_elements:
        raise _bad(f"the graph's values together have {total} elements for one observation, "
                   f"more than the limit of {max_elements} (XRL_MAX_NETWORK_ELEMENTS)")
    return total
