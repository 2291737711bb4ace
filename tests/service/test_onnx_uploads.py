"""ONNX uploads: a valid model is served on ONNX Runtime; each unsafe or ill-fitting file is a
422 with its reason; probes catch a model that computes other Q-values than its trainer's."""

from __future__ import annotations

import json
from typing import Any

import numpy as np
import onnx_models as om
import pytest
from service_helpers import messages, upload, vector_agent

from service.app import create_app
from service.settings import Settings


@pytest.fixture
def vec(client: Any) -> Any:
    assert client.post("/v1/agents", json=vector_agent()).status_code == 201
    return client


def test_an_onnx_q_network_is_registered_and_explained(vec: Any) -> None:
    x = np.array([0.3, -1.0, 2.0, 0.5], dtype=np.float32)
    probes = [{"observation": x.tolist(), "q_values": om.q_of(x[None])[0].tolist()}]
    r = upload(vec, om.linear(), probes=json.dumps(probes))
    assert r.status_code == 201, r.text
    art = r.json()["artifacts"][0]
    assert art["kind"] == "onnx" and art["meta"]["q_output"] == "q"
    assert art["meta"]["probes"] == 1
    assert r.json()["methods"] == ["introspection"]
    out = vec.post("/explain", json={"agent": "vec", "state": x.tolist()}).json()
    q = om.q_of(x[None])[0]
    assert [a["q_value"] for a in out["actions"]] == pytest.approx(q.tolist(), abs=1e-6)
    assert out["chosen_action"] == ["left", "right"][int(np.argmax(q))]


def test_two_outputs_are_q_and_the_success_head_or_as_the_spec_names_them(vec: Any) -> None:
    r = upload(vec, om.two_heads())
    assert r.status_code == 201, r.text
    assert set(r.json()["methods"]) == {"introspection", "learning"}
    r = upload(vec, om.two_heads(("p", "q")),
               spec=json.dumps({"q_output": "q", "success_output": "p"}))
    assert r.status_code == 201, r.text
    x = [0.3, -1.0, 2.0, 0.5]
    out = vec.post("/explain", json={"agent": "vec", "state": x}).json()
    q = om.q_of(np.array([x]))[0]
    for row, qk in zip(out["actions"], q, strict=True):
        assert row["q_value"] == pytest.approx(float(qk), abs=1e-6)
        assert row["probabilities"]["learning"]["p"] == pytest.approx(
            1 / (1 + np.exp(-qk)), abs=1e-6)
    bad = upload(vec, om.two_heads(), spec=json.dumps({"q_output": "value"}))
    assert bad.status_code == 422 and "spec.q_output: the model has no output 'value'" in \
        messages(bad)


@pytest.mark.parametrize("data, words", [
    (om.with_external_data(), "refers to external data"),
    (om.custom_op(), "operator domain 'com.microsoft'"),
    (om.linear(opset=7), "the model's opset is 7; accepted are 11 to 23"),
    (om.linear(opset=99), "the model's opset is 99"),
    (om.sequence_output(), "makes sequences, maps or optionals"),
    (om.huge_intermediate(), "would have 10000000000 elements"),
    (om.lying_tensor(), "declares 8000000 elements of dims [4000000, 2] but holds 32 bytes"),
    (om.local_function(), "local functions"),
    (b"not an onnx file at all", "not a valid ONNX file"),
    (b"", "the file is empty"),
])
def test_unsafe_files_are_refused_with_their_reason(vec: Any, data: bytes, words: str) -> None:
    r = upload(vec, data)
    assert r.status_code == 422, r.text
    assert words in messages(r) and messages(r).startswith("model: ")
    assert vec.get("/v1/agents/vec").json()["versions"] == 0


def test_budgets_are_settings(database_url: str) -> None:
    from fastapi.testclient import TestClient

    app = create_app(Settings(database_url=database_url, max_model_bytes=200,
                              max_model_nodes=5, max_network_parameters=9))
    with TestClient(app) as client:
        client.post("/v1/agents", json=vector_agent())
        r = upload(client, om.chain(1))
        assert r.status_code == 422 and "more than the limit of 200 (XRL_MAX_MODEL_BYTES)" in \
            messages(r)
    app = create_app(Settings(database_url=database_url, max_model_nodes=5,
                              max_network_parameters=9))
    with TestClient(app) as client:
        r = upload(client, om.chain(10))
        assert "the graph has 13 nodes, more than the limit of 5" in messages(r)
        r = upload(client, om.linear())
        assert "holds 10 parameters, more than the limit of 9" in messages(r)


def test_a_model_that_does_not_fit_the_agent_says_which_dimension(vec: Any) -> None:
    from onnx import TensorProto, helper

    five = [helper.make_tensor_value_info("obs", TensorProto.FLOAT, ["N", 5])]
    r = upload(vec, om.linear(inputs=five))
    assert r.status_code == 422
    assert "input 'obs' dimension 1 is 5; the agent's observations (N, *(4,)) need 4" in \
        messages(r)
    three = [helper.make_tensor_value_info("q", TensorProto.FLOAT, ["N", 3])]
    r = upload(vec, om.linear(outputs=three))
    assert "output 'q' has shape ['N', 3]; the agent's 2 actions need (N, 2)" in messages(r)
    rank = [helper.make_tensor_value_info("obs", TensorProto.FLOAT, ["N", 2, 2])]
    r = upload(vec, om.linear(inputs=rank))
    assert "has 3 dimensions" in messages(r)
    ints = [helper.make_tensor_value_info("obs", TensorProto.INT64, ["N", 4])]
    r = upload(vec, om.linear(inputs=ints))
    assert "expected float32" in messages(r)
    r = upload(vec, om.linear(), spec=json.dumps({"layers": 3}))
    assert "spec: unknown keys ['layers']" in messages(r)
    r = vec.post("/v1/agents/vec/versions/network", data={"architecture": "onnx"},
                 files={"weights": ("w", b"x", "application/octet-stream")})
    assert "model: architecture 'onnx' needs its file in the field 'model'" in messages(r)


def test_probes_refuse_a_model_that_computes_other_q_values(vec: Any) -> None:
    x = np.array([0.3, -1.0, 2.0, 0.5], dtype=np.float32)
    wrong = (om.q_of(x[None])[0] + np.array([0.0, 0.25])).tolist()
    r = upload(vec, om.linear(), probes=json.dumps([{"observation": x.tolist(),
                                                     "q_values": wrong}]))
    assert r.status_code == 422
    assert "probes: the served model differs from the probes by up to 0.25 (probe 0, " \
           "action 'right'" in messages(r)
    r = upload(vec, om.linear(), probes=json.dumps([{"observation": [1, 2],
                                                     "q_values": [0, 0]}]))
    assert "probes.0.observation: has shape [2]" in messages(r)
    r = upload(vec, om.linear(), probes="{")
    assert "probes: expected a JSON list" in messages(r)


def test_non_finite_q_values_for_one_request_are_a_422_not_a_500(vec: Any) -> None:
    assert upload(vec, om.reciprocal()).status_code == 201
    ok = vec.post("/explain", json={"agent": "vec", "state": [0, 0, 0, 0]})
    assert ok.status_code == 200
    r = vec.post("/explain", json={"agent": "vec", "state": [1, 1, 1, 1]})
    assert r.status_code == 422 and "non-finite Q-values" in messages(r)


def test_image_models_take_the_agents_layout_or_say_channels_first(client: Any) -> None:
    from onnx import TensorProto, helper, numpy_helper

    agent = {**vector_agent("img"), "observation": {"type": "box", "shape": [8, 8, 3],
                                                    "dtype": "uint8"}}
    assert client.post("/v1/agents", json=agent).status_code == 201
    # (N, 3, 8, 8) -> mean over C, H, W of each channel weighted: q_k = sum(x * w_k)
    w = np.stack([np.full((3, 8, 8), 1 / 192, np.float32),
                  np.linspace(0, 1, 192, dtype=np.float32).reshape(3, 8, 8) / 96])
    nchw = om.model(
        [helper.make_node("Flatten", ["obs"], ["f"]),
         helper.make_node("MatMul", ["f", "Wt"], ["q"])],
        [numpy_helper.from_array(w.reshape(2, -1).T.copy(), "Wt")],
        inputs=[helper.make_tensor_value_info("obs", TensorProto.FLOAT, ["N", 3, 8, 8])])
    r = upload(client, nchw, name="img")
    assert "input 'obs' dimension 1 is 3; the agent's observations (N, *(8, 8, 3)) need 8" in \
        messages(r)
    rng = np.random.default_rng(0)
    img = rng.integers(0, 256, (8, 8, 3)).astype(np.uint8)
    expected = np.einsum("chw,kchw->k", img.transpose(2, 0, 1) / 255.0, w)
    probes = json.dumps([{"observation": img.tolist(), "q_values": expected.tolist()}])
    r = upload(client, nchw, name="img", probes=probes,
               spec=json.dumps({"channels_first": True}))
    assert r.status_code == 422 and "check the input scaling (spec.divide_by)" in messages(r)
    r = upload(client, nchw, name="img", probes=probes,
               spec=json.dumps({"channels_first": True, "divide_by": 255}))
    assert r.status_code == 201, r.text
    out = client.post("/explain", json={"agent": "img", "state": img.tolist()}).json()
    assert [a["q_value"] for a in out["actions"]] == pytest.approx(expected.tolist(), abs=1e-5)


def test_an_unknown_field_of_the_upload_form_is_a_422_that_names_it(vec: Any) -> None:
    r = upload(vec, om.linear(), alias="production")  # `aliases`, misspelt
    assert r.status_code == 422, r.text
    assert "alias: unknown field" in messages(r), r.text
    assert vec.get("/v1/agents/vec/versions").json()["count"] == 0
