"""Issue 12's findings about bad input: each one a 4xx naming the field, in our words (no torch
or PIL internals, no addresses), before anything is stored or cached; nobody else's request
fails for it."""

from __future__ import annotations

import base64
import io
import json
import re
import struct
import zlib

import numpy as np
import pytest
from safetensors.numpy import save as save_numpy
from service_helpers import locs, messages, tabular_agent

from xrl_core.agents.networks import MLP, weights_to_bytes

NAV = "navigation-deterministic"
INTERNALS = re.compile(r"0x[0-9a-f]{6,}|Exception raised from|\.cpp|\.so\b|Traceback|"
                       r"<PIL\.|File \"", re.I)


def json_body(obj: object) -> dict:
    """`obj` as a request body, lone surrogates included (httpx's json= cannot encode them)."""
    return {"content": json.dumps(obj).encode(), "headers": {"content-type": "application/json"}}


def assert_ours(r, field: str) -> None:
    assert r.status_code == 422, r.text
    assert any(".".join(str(x) for x in loc[1:]).startswith(field) or loc[-1] == field
               for loc in locs(r)), (field, r.text)
    assert not INTERNALS.search(r.text), r.text


# --- identifiers -----------------------------------------------------------------------------

@pytest.mark.parametrize(("body", "field"), [
    ({"agent": "a" * 65, "state": 0}, "agent"),
    ({"agent": "x\u0000", "state": 0}, "agent"),
    ({"agent": NAV, "alias": "p" * 65, "state": 0}, "alias"),
    ({"agent": NAV, "state": 0, "actions": ["l" * 65]}, "actions.0"),
    ({"agent": NAV, "state": 0, "actions": ["left"] * 1001}, "actions"),
    ({"agent": NAV, "state": 0, "methods": ["memory"] * 4}, "methods"),
    ({"agent": NAV, "state": 0, "chosen_action": "c" * 65}, "chosen_action"),
])
def test_every_identifier_has_a_length_limit(client, demo, body, field):
    assert_ours(client.post("/explain", **json_body(body)), field)


def test_a_long_agent_name_is_refused_before_it_is_parsed_whole(client, demo):
    r = client.post("/explain", json={"agent": "a" * 2_000_000, "state": 0})
    assert r.status_code == 413 and "XRL_MAX_EXPLAIN_BODY_BYTES" in r.text


def test_unknown_names_are_not_kept(client, demo):
    fresh = client.app.state.cache._fresh
    for i in range(50):
        assert client.post("/explain", json={"agent": f"ghost-{i}", "state": 0}
                           ).status_code == 404
    seen = getattr(fresh, "_local", None)
    if seen is not None and hasattr(seen, "seen"):  # SQLite: the stamp rows kept
        assert not any(k.startswith("ghost") for k in seen.seen[1])
    assert not any(k.startswith("ghost") for k in client.app.state.cache._entries)


def test_repeated_actions_and_methods_are_one_cache_entry(client, demo):
    answers = client.app.state.answers
    base = {"agent": NAV, "state": 0, "methods": ["introspection"]}
    one = client.post("/explain", json={**base, "actions": ["left"]})
    assert one.status_code == 200
    n = len(answers._answers)
    many = client.post("/explain", json={**base, "actions": ["left"] * 1000,
                                         "methods": ["introspection"] * 3})
    assert many.status_code == 200 and many.content == one.content
    assert len(answers._answers) == n


def test_the_answer_cache_is_bounded_in_bytes():
    from service.explain.cache import AnswerCache

    cache = AnswerCache(size=1_000_000, max_bytes=100_000)
    for i in range(1000):
        cache.put((i, "x" * 500), b"y" * 1000)
    assert cache.bytes <= 100_000 and 0 < len(cache._answers) < 100
    assert cache.get((999, "x" * 500)) == b"y" * 1000  # the newest stay
    cache.put(("huge",), b"z" * 200_000)  # larger than the whole cache: not kept
    assert cache.get(("huge",)) is None and cache.bytes <= 100_000


# --- text the database cannot store, or a response cannot carry ----------------------------

@pytest.mark.parametrize(("change", "field"), [
    ({"observation": {"type": "discrete", "n": 2, "labels": ["\ud800", "ok"]}},
     "observation.discrete.labels.0"),
    ({"actions": [{"id": "a", "phrase": "go \udfff"}]}, "actions.0.phrase"),
    ({"goal": "reach \ud800"}, "goal"),
    ({"description": "\ud800"}, "description"),
    ({"observation": {"type": "discrete", "n": 2, "labels": ["x\u0000", "ok"]}},
     "observation.discrete.labels.0"),
])
def test_unencodable_text_is_a_422_before_commit(client, change, field):
    r = client.post("/v1/agents", **json_body(tabular_agent("sur", **change)))
    assert_ours(r, field)
    assert client.get("/v1/agents").status_code == 200  # the list answers, for everyone
    assert client.get("/v1/agents/sur").status_code == 404


def test_a_lone_surrogate_anywhere_in_explain_is_a_422(client, demo):
    for body, field in [({"agent": "nav\ud800", "states": [0]}, "agent"),
                        ({"agent": NAV, "states": ["\ud800"]}, "states.0")]:
        assert_ours(client.post("/explain/batch", **json_body(body)), field)
    r = client.post(f"/v1/agents/{NAV}/episodes",
                    **json_body({"episode_id": "e\ud800", "success": True, "steps": []}))
    assert_ours(r, "episode_id")


# --- images, specs and weights ---------------------------------------------------------------

def _chunk(kind: bytes, data: bytes) -> bytes:
    return (struct.pack(">I", len(data)) + kind + data
            + struct.pack(">I", zlib.crc32(kind + data) & 0xFFFFFFFF))


def _png_with(*chunks: bytes) -> str:
    from PIL import Image

    buf = io.BytesIO()
    Image.new("RGB", (4, 4)).save(buf, "PNG")
    png = buf.getvalue()
    return base64.b64encode(png[:33] + b"".join(chunks) + png[33:]).decode()


BOMB = zlib.compress(b"\x00" * 3_000_000)
BAD_PNGS = {
    "iCCP": _png_with(_chunk(b"iCCP", b"name\x00\x00" + BOMB)),
    "zTXt": _png_with(_chunk(b"zTXt", b"k\x00\x00" + BOMB)),
    "iTXt": _png_with(_chunk(b"iTXt", b"k\x00\x01\x00\x00\x00" + BOMB)),
    "gAMA": _png_with(_chunk(b"gAMA", b"")),
    "acTL": _png_with(_chunk(b"acTL", b"\x00")),
    "fcTL": _png_with(_chunk(b"acTL", struct.pack(">II", 1, 0)), _chunk(b"fcTL", b"\x00" * 5)),
}


@pytest.fixture
def image_agent(client):
    r = client.post("/v1/agents", json={
        "name": "cam", "goal": "sorting", "actions": [{"id": "a", "phrase": "grab a"},
                                                      {"id": "b", "phrase": "grab b"}],
        "observation": {"type": "box", "shape": [4, 4, 3], "dtype": "uint8"},
        "r_t": 1.0, "gamma": 0.9})
    assert r.status_code == 201, r.text
    r = client.post("/v1/agents/cam/versions/network",
                    data={"architecture": "mlp", "spec": '{"n_inputs": 48, "n_actions": 2, '
                          '"hidden": [8]}'},
                    files={"weights": ("w", weights_to_bytes(MLP(48, 2, hidden=[8])))})
    assert r.status_code == 201, r.text
    return "cam"


@pytest.mark.parametrize("chunk", sorted(BAD_PNGS))
def test_malformed_png_chunks_are_a_422(client, image_agent, chunk):
    r = client.post("/explain", json={"agent": image_agent, "state": BAD_PNGS[chunk]})
    assert_ours(r, "state")
    r = client.post("/explain/batch", json={"agent": image_agent,
                                            "states": [[[[0] * 3] * 4] * 4, BAD_PNGS[chunk]]})
    assert_ours(r, "states.1")


def box4(client) -> None:
    r = client.post("/v1/agents", json={
        "name": "box", "goal": "g", "actions": [{"id": "a", "phrase": "act"},
                                                {"id": "b", "phrase": "wait"}],
        "observation": {"type": "box", "shape": [4], "dtype": "float32"}, "r_t": 1,
        "gamma": 0.9})
    assert r.status_code == 201, r.text


def upload(client, spec: str, weights: bytes):
    return client.post("/v1/agents/box/versions/network",
                       data={"architecture": "mlp", "spec": spec},
                       files={"weights": ("w", weights)})


def test_specs_are_refused_in_our_words(client):
    box4(client)
    for spec in ["[" * 100_000, "[" * 5000, '{"n_inputs": 4, "n_actions": 2, "hidden": [1e30]}',
                 '{"n_inputs": 4, "n_actions": 2, "hidden": [-5]}']:
        r = upload(client, spec, b"\x00" * 16)
        assert_ours(r, "spec")


SPEC = '{"n_inputs": 4, "n_actions": 2, "hidden": [8]}'


@pytest.mark.parametrize("dtype", ["F8_E4M3", "BOOL", "C64", "I64"])
def test_weights_must_be_floating_point(client, dtype):
    box4(client)
    tensors = {k: v.numpy() for k, v in MLP(4, 2, hidden=[8]).state_dict().items()}
    if dtype in ("BOOL", "C64", "I64"):
        np_dtype = {"BOOL": np.bool_, "C64": np.complex64, "I64": np.int64}[dtype]
        tensors = {k: v.astype(np_dtype) for k, v in tensors.items()}
        weights = save_numpy(tensors)
    else:  # numpy has no float8: rewrite the header's dtype of a 1-byte-per-number file
        tensors = {k: v.astype(np.uint8) for k, v in tensors.items()}
        weights = save_numpy(tensors)
        size = int.from_bytes(weights[:8], "little")
        header = weights[8:8 + size].replace(b'"U8"', b'"F8_E4M3"')
        weights = len(header).to_bytes(8, "little") + header + weights[8 + size:]
    r = upload(client, SPEC, weights)
    assert_ours(r, "weights")
    assert dtype in r.text and "floating-point" in r.text
    assert client.get("/v1/agents/box/versions").json()["count"] == 0


def test_a_network_with_infinite_q_values_is_refused_at_upload(client):
    import torch

    box4(client)
    net = MLP(4, 2, hidden=[8])
    with torch.no_grad():
        net.q_out.weight.fill_(1e38)
        net.q_out.bias.fill_(1e38)
        for p in net.trunk.parameters():
            p.fill_(1e38)
    r = upload(client, SPEC, weights_to_bytes(net))
    assert_ours(r, "weights")
    assert "infinite" in r.text
    assert client.get("/v1/agents/box/versions").json()["count"] == 0


# --- counts ----------------------------------------------------------------------------------

def test_memory_counts_cannot_wrap(client, demo, nav_tables):
    big = 2**63 - 1
    q = nav_tables[NAV]["q_table"].tolist()
    t = [[big] * 3] * 7
    r = client.post(f"/v1/agents/{NAV}/versions", json={"q_table": q, "t_total": t,
                                                         "t_success": [[0] * 3] * 7})
    assert_ours(r, "t_total")
    top = 2**53
    r = client.post(f"/v1/agents/{NAV}/versions", json={
        "q_table": q, "t_total": [[top] * 3] * 7, "t_success": [[0] * 3] * 7,
        "aliases": ["production"]})
    assert r.status_code == 201, r.text
    v = r.json()["number"]
    r = client.post(f"/v1/agents/{NAV}/episodes", json={
        "episode_id": "one-more", "success": True, "steps": [{"state": 0, "action": "left"}]})
    assert_ours(r, "episodes")
    assert client.get(f"/v1/agents/{NAV}/episodes").json()["count"] == 0
    r = client.post("/explain", json={"agent": NAV, "state": 0, "version": v,
                                      "methods": ["memory"]})
    assert r.status_code == 200 and "-" not in str(
        r.json()["actions"][0]["probabilities"]["memory"]["evidence"])


# --- the batch bounds ------------------------------------------------------------------------

def test_a_batch_whose_observations_are_too_big_decoded_is_refused(client, image_agent):
    # 100 small PNGs (a short string each) decode to 100 x 4 x 4 x 3 float64 numbers.
    client.app.state.settings.max_batch_observation_bytes = 10_000
    tiny = _png_with()
    r = client.post("/explain/batch", json={"agent": image_agent, "states": [tiny] * 100})
    assert_ours(r, "states")
    assert "XRL_MAX_BATCH_OBSERVATION_BYTES" in r.text
    r = client.post("/explain/batch", json={"agent": image_agent, "states": [tiny] * 20})
    assert r.status_code == 200, r.text


def test_a_batch_whose_answer_would_be_huge_is_refused(client, demo):
    client.app.state.settings.max_batch_answer_bytes = 100_000
    r = client.post("/explain/batch", json={"agent": NAV, "states": [0] * 1000})
    assert_ours(r, "states")
    assert "XRL_MAX_BATCH_ANSWER_BYTES" in r.text
    assert client.post("/explain/batch", json={"agent": NAV, "states": [0] * 10}
                       ).status_code == 200


def test_check_batch_size_counts_observations_and_answers():
    from service import errors
    from service.explain.questions import check_batch_size

    class D:
        discrete = False
        observation = {"shape": [84, 84, 3]}
        action_ids = ["a", "b", "c"]

    check_batch_size(D(), [0] * 10, None, 64 * 2**20, 32 * 2**20)  # type: ignore[arg-type]
    with pytest.raises(errors.BadShape, match="XRL_MAX_BATCH_OBSERVATION_BYTES"):
        check_batch_size(D(), [0] * 1000, None, 64 * 2**20, 32 * 2**20)  # type: ignore[arg-type]
    D.discrete = True
    with pytest.raises(errors.BadShape, match="XRL_MAX_BATCH_ANSWER_BYTES"):
        check_batch_size(D(), [0] * 100_000, ["a"] * 50, 1, 32 * 2**20)  # type: ignore[arg-type]


# --- HTTP odds and ends ----------------------------------------------------------------------

def test_no_redirect_is_built_from_the_host_header(client):
    r = client.get("/v1/agents/", headers={"host": "evil.example"}, follow_redirects=False)
    assert "evil.example" not in r.headers.get("location", "")
    assert r.status_code == 400  # local mode answers no other name (issue 24, M6)
    r = client.get("/v1/agents/", headers={"host": "localhost:1"}, follow_redirects=False)
    assert "location" not in r.headers and r.status_code == 404


def test_probes_answer_head(client):
    for path in ("/healthz", "/readyz"):
        r = client.head(path)
        assert r.status_code == 200 and r.content == b""


def test_json_routes_refuse_other_content_types(client, demo):
    for path, body in [("/explain", {"agent": NAV, "state": 0}),
                       ("/explain/batch", {"agent": NAV, "states": [0]}),
                       ("/v1/agents", tabular_agent("x"))]:
        r = client.post(path, content=json.dumps(body), headers={"content-type": "text/plain"})
        assert r.status_code == 415, (path, r.text)
        assert "application/json" in messages(r)
    r = client.post("/explain", content=json.dumps({"agent": NAV, "state": 0}),
                    headers={"content-type": "application/json; charset=utf-8"})
    assert r.status_code == 200
