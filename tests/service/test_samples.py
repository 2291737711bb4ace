"""Sample observations of image agents: carried by the registration, checked, stored, served."""

from __future__ import annotations

import base64
import io
import json

import numpy as np
import pytest
from fastapi.testclient import TestClient
from PIL import Image
from service_helpers import locs, messages, tabular_agent
from sqlalchemy import event, inspect

from service import db
from service.app import create_app

SHAPE = [8, 6, 3]


def png(shape=SHAPE, seed=0, mode="RGB") -> bytes:
    rng = np.random.default_rng(seed)
    pixels = rng.integers(0, 256, shape, dtype=np.uint8)
    buf = io.BytesIO()
    Image.fromarray(pixels, mode=mode).save(buf, format="PNG")
    return buf.getvalue()


def b64(data: bytes) -> str:
    return base64.b64encode(data).decode()


def camera_agent(name="cam", samples=None, **kw) -> dict:
    body = {"name": name, "goal": "sorting the objects",
            "actions": [{"id": "grab", "phrase": "grab an object"},
                        {"id": "left", "phrase": "move left"}],
            "observation": {"type": "box", "shape": SHAPE, "dtype": "uint8"},
            "r_t": 1.0, "gamma": 0.9}
    if samples is not None:
        body["samples"] = samples
    body.update(kw)
    return body


def post(client, body):
    """Posted as bytes, so that text httpx cannot encode (lone surrogates) is sent too."""
    return client.post("/v1/agents", content=json.dumps(body).encode(),
                       headers={"content-type": "application/json"})


def test_an_image_agent_carries_named_samples_readable_over_http(client):
    shots = {"start 1": png(seed=1), "start 2 (blue)": png(seed=2), "été?": png(seed=3)}
    r = post(client, camera_agent(samples=[{"name": n, "image": b64(p)} for n, p in
                                           shots.items()]))
    assert r.status_code == 201, r.text
    listed = r.json()["samples"]
    assert [s["name"] for s in listed] == list(shots)  # in the registration's order
    assert client.get("/v1/agents/cam").json()["samples"] == listed
    assert client.get("/v1/agents").json()["data"][0]["samples"] == listed
    for s in listed:
        got = client.get(s["href"])
        assert got.status_code == 200 and got.headers["content-type"] == "image/png"
        assert got.content == shots[s["name"]] and s["size"] == len(got.content)
    assert listed[1]["href"] == "/v1/agents/cam/samples/start%202%20%28blue%29"
    r = client.get("/v1/agents/cam/samples/start 3")
    assert r.status_code == 404 and "no sample 'start 3'" in r.text
    assert client.get("/v1/agents/nobody/samples/start 1").status_code == 404
    # A data: URL is taken as /explain takes one; samples are optional.
    data_url = "data:image/png;base64," + b64(png(seed=4))
    r = post(client, camera_agent("cam2", samples=[{"name": "a", "image": data_url}]))
    assert r.status_code == 201, r.text
    assert client.get("/v1/agents/cam2/samples/a").content == png(seed=4)
    assert post(client, camera_agent("cam3")).json()["samples"] == []


def test_deleting_the_agent_deletes_its_samples(client):
    body = camera_agent(samples=[{"name": "s", "image": b64(png())}])
    assert post(client, body).status_code == 201
    assert client.delete("/v1/agents/cam").status_code == 204
    assert client.get("/v1/agents/cam/samples/s").status_code == 404
    again = post(client, body)  # the name is free again, and so is the sample's
    assert again.status_code == 201, again.text


def test_the_agent_list_reads_samples_versions_and_aliases_in_queries_of_a_fixed_number(
        app, client):
    statements: list[str] = []

    def listed() -> list[dict]:
        statements.clear()
        page = client.get("/v1/agents")
        assert page.status_code == 200, page.text
        return page.json()["data"]

    def add_agents(first: int, last: int) -> None:
        for i in range(first, last):
            shots = [{"name": f"s{j}", "image": b64(png(seed=10 * i + j))} for j in range(2)]
            assert post(client, camera_agent(f"cam-{i}", samples=shots)).status_code == 201
            assert post(client, tabular_agent(f"nav-{i}", n=2)).status_code == 201
            for _ in range(1 + i % 2):
                r = client.post(f"/v1/agents/nav-{i}/versions", json={
                    "q_table": [[0.1, 0.2, 0.3], [0.4, 0.5, 0.6]], "aliases": [f"a{i}"]})
                assert r.status_code == 201, r.text

    def count(conn, cursor, statement, parameters, context, executemany) -> None:
        statements.append(statement)

    add_agents(0, 1)
    event.listen(app.state.engine, "before_cursor_execute", count)
    try:
        small = listed()
        few = len(statements)
        add_agents(1, 5)
        large = listed()
        many = len(statements)
    finally:
        event.remove(app.state.engine, "before_cursor_execute", count)
    assert few > 0 and many == few, statements
    assert len(large) == 10 and large[:1] + large[5:6] == small
    for agent in large:  # each as it is listed, as its own GET gives it
        assert client.get(f"/v1/agents/{agent['name']}").json() == agent
    by_name = {a["name"]: a for a in large}
    assert [s["name"] for s in by_name["cam-3"]["samples"]] == ["s0", "s1"]
    assert by_name["cam-3"]["samples"][1]["href"] == "/v1/agents/cam-3/samples/s1"
    assert by_name["nav-3"]["versions"] == 2 and by_name["nav-3"]["samples"] == []
    assert by_name["nav-3"]["aliases"] == {"a3": 2, "latest": 2}
    assert by_name["cam-2"]["versions"] == 0 and by_name["cam-2"]["aliases"] == {}


GOOD = b64(png())


@pytest.mark.parametrize(("samples", "field", "words"), [
    ([{"name": "x", "image": b64(b"not a png at all")}], "samples.0.image", "not a PNG"),
    ([{"name": "x", "image": "%%% not base64"}], "samples.0.image", "base64"),
    ([{"name": "x", "image": b64(png([6, 8, 3]))}], "samples.0.image", "expected 6x8"),
    ([{"name": "x", "image": b64(png([8, 6], mode="L"))}], "samples.0.image", "1 channel"),
    ([{"name": "a", "image": GOOD}, {"name": "a", "image": GOOD}], "samples.1.name",
     "given twice"),
    ([{"name": str(i), "image": GOOD} for i in range(3)], "samples", "XRL_MAX_SAMPLES"),
    ([{"name": "big", "image": b64(png([64, 64, 3]))}], "samples.0.image",
     "XRL_MAX_SAMPLE_BYTES"),
    ([{"name": "x\u0000", "image": GOOD}], "samples.0.name", "NUL"),
    ([{"name": "x\ud800", "image": GOOD}], "samples.0.name", "unicode string"),
    ([{"name": "x" * 65, "image": GOOD}], "samples.0.name", "at most 64"),
    ([{"name": "", "image": GOOD}], "samples.0.name", "at least 1"),
    ([{"name": "a/b", "image": GOOD}], "samples.0.name", "'/'"),
    ([{"name": "tab\there", "image": GOOD}], "samples.0.name", "control"),
    ([{"name": " padded", "image": GOOD}], "samples.0.name", "spaces"),
    ([{"name": "..", "image": GOOD}], "samples.0.name", "dots"),
    ([{"name": "x", "image": 7}], "samples.0.image", "string"),
])
def test_bad_samples_are_a_422_naming_them_and_nothing_is_stored(settings, samples, field,
                                                                 words):
    settings.max_samples = 2
    settings.max_sample_bytes = 1000  # the 8x6 PNGs are about 200 bytes, the 64x64 one 12 KB
    with TestClient(create_app(settings)) as client:
        r = post(client, camera_agent(samples=samples))
        assert r.status_code == 422, r.text
        assert any(".".join(str(x) for x in loc[1:]) == field for loc in locs(r)), r.text
        assert words in messages(r), r.text
        assert client.get("/v1/agents").json()["count"] == 0


def test_samples_are_for_image_agents(client):
    body = camera_agent(samples=[{"name": "s", "image": GOOD}],
                        observation={"type": "discrete", "n": 2})
    r = post(client, body)
    assert r.status_code == 422 and "box observations" in r.text
    assert client.get("/v1/agents").json()["count"] == 0


def test_the_migration_adds_and_removes_the_table(database_url):
    engine = db.make_engine(database_url)
    assert "samples" in inspect(engine).get_table_names()
    uniques = {tuple(u["column_names"]) for u in inspect(engine).get_unique_constraints("samples")}
    assert ("agent_id", "name") in uniques
    db.downgrade(database_url, "5d8b1e3f0a27")
    assert "samples" not in inspect(engine).get_table_names()
    db.upgrade(database_url)
    engine.dispose()
