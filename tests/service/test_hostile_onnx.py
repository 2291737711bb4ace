"""Issue 24's ONNX findings, each as an attacker sends it: a model that reads the server's
files (H1), sizes its memory by the request (H2), loops as long as the input says (H3), gives
outputs of other shapes (M1), is built or run on the event loop (M2), or makes ONNX Runtime
say where our build lives (L3); and a model within XRL_MAX_MODEL_BYTES refused by the body
limit first (L4). The real-server parts (SIGTERM with a pass stuck, /healthz during a long
pass) are in tests/load/test_hostile_onnx_server.py."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import hostile_onnx_models as hm
import numpy as np
import onnx_models as om
import pytest
from fastapi.testclient import TestClient
from service_helpers import messages, upload, vector_agent

from service import errors
from service.app import create_app
from service.explain.runner import OnnxRunner, make_session
from service.settings import RunLimits, Settings

C_PLUS_PLUS = ("onnxruntime_src", ".cc:", "::", "/tmp", "/work", "/usr")
"""What ONNX Runtime's own messages carry and a client's must not: source paths, C++
signatures, the server's folders."""


@pytest.fixture
def vec(client: Any) -> Any:
    assert client.post("/v1/agents", json=vector_agent()).status_code == 201
    return client


def refused(client: Any, data: bytes, words: str) -> None:
    r = upload(client, data)
    assert r.status_code == 422, r.text
    assert messages(r).startswith("model: ") and words in messages(r), messages(r)
    assert client.get("/v1/agents/vec").json()["versions"] == 0


# --- H1: external data anywhere --------------------------------------------------------------

@pytest.mark.parametrize("where", [
    "sparse_initializer.values", "sparse_initializer.indices", "constant.value",
    "constant.sparse_value.values", "constant.sparse_value.indices"])
def test_h1_external_data_anywhere_in_the_model_is_refused(vec: Any, where: str,
                                                            tmp_path: Path,
                                                            monkeypatch: Any) -> None:
    (tmp_path / "secret.bin").write_bytes(b"DATABASE_PASSWORD=hunter2")
    monkeypatch.chdir(tmp_path)  # the file is there to read, as .env is beside `make serve`
    refused(vec, hm.external_anywhere(where), "refers to external data")


def test_h1_onnx_runtime_itself_finds_no_file_of_the_working_directory(
        tmp_path: Path, monkeypatch: Any) -> None:
    """Should a model with external data get past the checks, the sessions look for it in an
    empty folder of their own, never the working directory: the model as found (its sparse
    indices in `secret.bin`) does not load."""
    import onnxruntime as ort

    (tmp_path / "secret.bin").write_bytes(b"SECRETKEY")
    monkeypatch.chdir(tmp_path)
    data = hm.sparse_indices_reader(n=4, dense=256)
    opts = ort.SessionOptions()
    opts.log_severity_level = 4
    plain = ort.InferenceSession(data, opts, providers=["CPUExecutionProvider"])
    leaked = plain.run(["c"], {"obs": np.zeros((1, 4), np.float32)})[0]
    assert sorted(np.flatnonzero(leaked)) == sorted(b"SECR")  # what an unguarded load reads
    with pytest.raises(errors.BadArtifact) as e:
        make_session(data)
    assert "External data path does not exist" in e.value.message
    assert not any(s in e.value.message for s in C_PLUS_PLUS), e.value.message


# --- H2: memory sized by the request -----------------------------------------------------------

def test_h2_a_shape_taken_from_the_observations_values_is_refused(vec: Any) -> None:
    refused(vec, hm.constant_of_shape_from_input(),
            "operator 'ConstantOfShape' ('big') takes an output's shape from the "
            "observation's values")
    # Declaring the big value's shape small in the file changes nothing: declared shapes
    # are not trusted.
    refused(vec, hm.constant_of_shape_from_input(declare_small=True),
            "takes an output's shape from the observation's values")


def test_h2_many_big_intermediates_are_refused_by_their_sum(vec: Any) -> None:
    refused(vec, hm.many_big_intermediates(6, 4_000_000),
            "the graph's values together have 24000017 elements for one observation, more "
            "than the limit of 16000000 (XRL_MAX_NETWORK_ELEMENTS)")


def test_h2_a_value_that_grows_with_the_square_of_the_batch_is_refused(vec: Any) -> None:
    refused(vec, hm.batch_squared(), "value 'nn' has shape [1, 1] for one observation and "
                                     "[2, 2] for 2: only one dimension may grow with the batch")


def test_h2_the_element_budget_is_a_setting_and_batches_run_in_chunks_of_it(
        database_url: str, tmp_path: Path) -> None:
    """A batch is computed in forward passes of as many rows as XRL_NETWORK_RUN_ELEMENTS
    holds, and the answers are those of one pass."""
    settings = Settings(database_url=database_url, live_dir=str(tmp_path / "live"),
                        max_network_elements=9, network_run_elements=30)
    with TestClient(create_app(settings)) as client:
        client.post("/v1/agents", json=vector_agent())
        r = upload(client, om.linear())  # 4 + 2 + 2 elements for one observation
        assert r.status_code == 201, r.text
        assert r.json()["artifacts"][0]["meta"]["row_elements"] == 8
        r = upload(client, om.two_heads())  # 4 + 2 + 2 + 2
        assert r.status_code == 422
        assert "together have 10 elements for one observation, more than the limit of 9" \
            in messages(r)
        states = np.random.default_rng(0).standard_normal((10, 4)).round(3)
        out = client.post("/explain/batch", json={"agent": "vec", "version": 1,
                                                  "states": states.tolist()})
        assert out.status_code == 200, out.text
        got = [[a["q_value"] for a in row["actions"]] for row in out.json()["results"]]
        np.testing.assert_allclose(got, om.q_of(states), atol=1e-5)
        runner = client.app.state.cache.get("vec", 1, None)[1].run  # type: ignore[attr-defined]
        assert runner.rows == 3  # 30 // 8: four passes for the ten states


# --- H3: a Loop whose trip count is the input ---------------------------------------------------

def test_h3_control_flow_is_refused(vec: Any) -> None:
    refused(vec, hm.loop_trip_count_from_input(),
            "operator 'Loop' is not one a Q-network is made of: it must be a feed-forward "
            "function of its observation")


def test_h3_a_pass_longer_than_the_deadline_is_stopped_with_a_422(database_url: str,
                                                                   tmp_path: Path) -> None:
    settings = Settings(database_url=database_url, live_dir=str(tmp_path / "live"),
                        network_run_timeout_s=0.05)
    with TestClient(create_app(settings)) as client:
        client.post("/v1/agents", json=vector_agent())
        assert upload(client, hm.slow(layers=40)).status_code == 201
        states = np.zeros((3000, 4)).tolist()
        r = client.post("/explain/batch", json={"agent": "vec", "states": states})
        assert r.status_code == 422, r.text
        assert "the agent's model took longer than 0.05 s to compute this input and was " \
               "stopped (setting XRL_NETWORK_RUN_TIMEOUT_S)" in messages(r)
        assert client.get("/healthz").status_code == 200


def test_h3_a_stopping_app_stops_its_passes_and_refuses_new_ones(vec: Any) -> None:
    assert upload(vec, om.linear()).status_code == 201
    _, lv = vec.app.state.cache.get("vec", 1, None)
    vec.app.state.deadlines.close()  # what the app's shutdown does
    with pytest.raises(errors.ShuttingDown):
        lv.values(np.zeros((1, 4)))
    r = vec.post("/explain/batch", json={"agent": "vec", "states": [[0.0] * 4]})
    assert r.status_code == 503 and r.headers["retry-after"] == "1"


# --- M1: the output's shape, on every run --------------------------------------------------------

def test_m1_outputs_of_other_shapes_are_refused_at_upload(vec: Any) -> None:
    refused(vec, hm.batch_reduced(), "output 'q' has shape [1, 2] for 2 observation(s); the "
                                     "agent's 2 actions need [2, 2]")
    refused(vec, hm.wider(3), "output 'q' has shape [1, 3] for 1 observation(s); the agent's "
                              "2 actions need [1, 2]")


@pytest.mark.parametrize("n_actions, batch", [(3, 1), (1, 1), (2, 0)])
def test_m1_the_runner_checks_every_output_against_batch_and_actions(n_actions: int,
                                                                     batch: int) -> None:
    """Whatever got a model past the upload (a stored one, a runtime that computes other
    shapes than inference said), a pass whose output is not (batch, actions) is a 422 that
    says so, never an IndexError or Q-values used as they come."""
    meta = {"input": "obs", "q_output": "q", "row_elements": 8}
    run = OnnxRunner(make_session(om.linear()), meta, n_actions, RunLimits())
    x = np.ones((max(batch, 1), 4))
    if batch == 0:  # the right shape: answered
        assert run(x)[0].shape == (1, 2)
        return
    with pytest.raises(errors.BadShape) as e:
        run(x)
    assert e.value.message == (f"the agent's model gives its output 'q' the shape [1, 2] for "
                               f"1 observation(s); its {n_actions} actions need "
                               f"[1, {n_actions}]")


def test_m1_a_stored_model_from_before_the_checks_is_checked_when_it_loads(vec: Any) -> None:
    """A version whose artifact has no `row_elements` (stored before these checks) is checked
    as an upload is, the first time a worker loads it: a wider output is a 422, not a 500."""
    from sqlalchemy import select

    from service.models import Artifact

    assert upload(vec, om.linear()).status_code == 201
    with vec.app.state.sessions() as s:
        art = s.scalars(select(Artifact).where(Artifact.kind == "onnx")).one()
        data = hm.wider(3)
        from service.registry.artifacts import sha256
        art.data, art.sha256 = data, sha256(data)
        art.meta = {k: v for k, v in art.meta.items() if k != "row_elements"}
        s.commit()
    vec.app.state.cache.clear()
    r = vec.post("/explain", json={"agent": "vec", "state": [1.0, 0.0, 0.0, 0.0]})
    assert r.status_code == 422, r.text
    assert "output 'q' has shape [1, 3] for 1 observation(s)" in messages(r)


# --- M2: off the event loop; an alias PUT keeps the built models ---------------------------------

def test_m2_an_alias_put_does_not_build_the_model_again(vec: Any) -> None:
    assert upload(vec, om.linear()).status_code == 201
    assert upload(vec, om.two_heads()).status_code == 201
    cache = vec.app.state.cache
    x = [0.3, -1.0, 2.0, 0.5]
    first = vec.post("/explain", json={"agent": "vec", "version": 1, "state": x}).json()
    assert vec.post("/explain", json={"agent": "vec", "version": 2, "state": x}).status_code \
        == 200
    loads = cache.loads
    r = vec.put("/v1/agents/vec/aliases/production", json={"version": 1})
    assert r.status_code in (200, 201), r.text
    again = vec.post("/explain", json={"agent": "vec", "alias": "production", "state": x})
    assert again.status_code == 200 and again.json()["actions"] == first["actions"]
    assert cache.loads == loads  # the sessions of versions 1 and 2 were kept
    r = vec.put("/v1/agents/vec/aliases/production", json={"version": 2})
    moved = vec.post("/explain", json={"agent": "vec", "alias": "production", "state": x})
    assert moved.json()["version"] == 2 and cache.loads == loads


def test_m2_the_first_use_builds_the_session_in_the_thread_pool(vec: Any) -> None:
    """/explain of a version not loaded yet loads it off the event loop: `loaded` says
    the cache would have to read and build, which sends `get` to the thread pool."""
    assert upload(vec, om.linear()).status_code == 201
    cache = vec.app.state.cache
    cache.clear()
    row = vec.portal.call(cache.stamps, "vec")
    assert not cache.loaded("vec", None, None, row)
    assert vec.post("/explain", json={"agent": "vec", "state": [0.0] * 4}).status_code == 200
    assert cache.loaded("vec", None, None, vec.portal.call(cache.stamps, "vec"))


# --- L3: no C++ in the messages ------------------------------------------------------------------

def test_l3_onnx_runtimes_messages_reach_clients_without_paths_or_signatures(vec: Any) -> None:
    assert upload(vec, hm.gather_by_input()).status_code == 201
    r = vec.post("/explain", json={"agent": "vec", "state": [9.0, 0.0, 0.0, 0.0]})
    assert r.status_code == 422, r.text
    text = messages(r)
    assert text.startswith("state: the agent's model cannot compute this input: ")
    assert "indices element out of data bounds, idx=9" in text
    assert not any(s in text for s in C_PLUS_PLUS), text


# --- L4: the model's limit is the one a large model meets -----------------------------------------

def test_l4_a_model_within_xrl_max_model_bytes_is_not_refused_by_the_body_limit(
        database_url: str, tmp_path: Path) -> None:
    settings = Settings(database_url=database_url, live_dir=str(tmp_path / "live"),
                        max_body_bytes=1_000_000, max_model_bytes=3_000_000)
    with TestClient(create_app(settings)) as client:
        client.post("/v1/agents", json=vector_agent())
        big = hm.padded(2_000_000)
        assert 1_000_000 < len(big) < 3_000_000
        r = upload(client, big)
        assert r.status_code == 201, r.text
        r = upload(client, hm.padded(3_200_000))  # over the model's limit, within the body's
        assert r.status_code == 422
        assert "more than the limit of 3000000 (XRL_MAX_MODEL_BYTES)" in messages(r)
        r = upload(client, hm.padded(4_200_000))  # over both: the body's limit, both named
        assert r.status_code == 413
        assert "(setting XRL_MAX_MODEL_BYTES + XRL_MAX_BODY_BYTES)" in r.json()["detail"]
        # Everywhere else the ordinary body limit holds.
        r = client.post("/v1/agents", content=b"{" + b" " * 1_100_000 + b"}",
                        headers={"content-type": "application/json"})
        assert r.status_code == 413 and "XRL_MAX_BODY_BYTES)" in r.json()["detail"]


def test_the_settings_of_onnx_models_are_documented() -> None:
    docs = (Path(__file__).resolve().parents[2] / "docs").rglob("*.md")
    text = "\n".join(p.read_text() for p in docs)
    for name in ("XRL_MAX_NETWORK_ELEMENTS", "XRL_NETWORK_RUN_TIMEOUT_S",
                 "XRL_NETWORK_RUN_ELEMENTS", "XRL_MAX_MODEL_BYTES"):
        assert name in text, name
