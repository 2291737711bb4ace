"""The sorting task's DQN through the API: registered as paper-cnn + safetensors, explained
from a 64x64 camera image (base64 PNG or array)."""

from __future__ import annotations

import os

os.environ.setdefault("MUJOCO_GL", "egl")

import base64  # noqa: E402
import io  # noqa: E402
import json  # noqa: E402

import gymnasium as gym  # noqa: E402
import numpy as np  # noqa: E402
import torch  # noqa: E402
from PIL import Image  # noqa: E402

import xrl_core.envs  # noqa: E402,F401
from service.demo import SORTING_FILES, sorting_agent  # noqa: E402
from xrl_core.agents.networks import build_network, load_weights  # noqa: E402
from xrl_core.success import introspection_probability  # noqa: E402


def register(client) -> dict:
    meta = json.loads((SORTING_FILES / "agent.json").read_text())
    r = client.post("/v1/agents", json=sorting_agent().model_dump(mode="json"))
    assert r.status_code == 201, r.text
    weights = (SORTING_FILES / "weights.safetensors").read_bytes()
    r = client.post("/v1/agents/sorting/versions/network",
                    data={"architecture": meta["architecture"], "spec": json.dumps(meta["spec"]),
                          "aliases": "production"},
                    files={"weights": ("weights.safetensors", weights, "application/octet-stream")})
    assert r.status_code == 201, r.text
    assert set(r.json()["methods"]) == {"introspection", "learning"}
    return meta


def png_base64(image: np.ndarray) -> str:
    buf = io.BytesIO()
    Image.fromarray(image).save(buf, format="PNG")
    return base64.b64encode(buf.getvalue()).decode()


def test_a_sorting_agent_explains_a_camera_image(client):
    meta = register(client)
    env = gym.make("xrl/ObjectSorting-v0")
    obs, _ = env.reset(seed=3)
    env.close()
    assert obs.shape == (64, 64, 3) and obs.dtype == np.uint8

    r = client.post("/explain", json={"agent": "sorting", "state": png_base64(obs)})
    assert r.status_code == 200, r.text
    out = r.json()
    # The same numbers as the network computes here, from the same pixels.
    net = load_weights(build_network(meta["architecture"], meta["spec"]),
                       (SORTING_FILES / "weights.safetensors").read_bytes())
    with torch.no_grad():
        x = torch.from_numpy(obs[None]).permute(0, 3, 1, 2).float() / 255.0
        q, p = (t.numpy()[0] for t in net.forward_both(x))
    ids = ["grab", "drop", "right", "left"]
    assert out["chosen_action"] == ids[int(np.argmax(q))]
    for row in out["actions"]:
        k = ids.index(row["action"])
        assert row["q_value"] == np.round(q[k], 6)
        expected = float(introspection_probability(q[k], 3.0))
        assert abs(row["probabilities"]["introspection"]["p"] - expected) < 1e-6
        assert abs(row["probabilities"]["learning"]["p"] - float(p[k])) < 1e-6
        assert "memory" not in row["probabilities"]  # no tabular memory for images
    assert out["explanation"].endswith("probability of sorting all the objects successfully.")
    assert len(out["counterfactuals"]) == 3

    # An array of the same pixels gives the same answer; a wrong shape is refused.
    same = client.post("/explain", json={"agent": "sorting", "state": obs.tolist()})
    assert same.status_code == 200 and same.json()["actions"] == out["actions"]
    bad = client.post("/explain", json={"agent": "sorting", "state": obs[:32].tolist()})
    assert bad.status_code == 422 and "state" in bad.text


def test_the_demo_samples_are_start_states_explained_as_uploads(app, client, nav_tables):
    from service.demo import ensure_demo_agents, register_navigation, sorting_samples
    from service.registry import crud

    meta = json.loads((SORTING_FILES / "samples" / "samples.json").read_text())
    register(client)
    agent = client.get("/v1/agents/sorting").json()
    assert [s["name"] for s in agent["samples"]] == [m["name"] for m in meta]
    assert len(meta) == 3
    env = gym.make("xrl/ObjectSorting-v0")
    shown = []
    for sample, m in zip(agent["samples"], meta, strict=True):
        shot = client.get(sample["href"]).content
        pixels = np.asarray(Image.open(io.BytesIO(shot)))
        obs, _ = env.reset(seed=m["seed"])
        # The start state of that seed, as rendered here (the offscreen renderer may differ
        # by a shade between machines).
        assert pixels.shape == obs.shape and np.abs(pixels.astype(int) - obs).mean() < 1.0
        shown.append(pixels.astype(int))
        r = client.post("/explain", json={"agent": "sorting",
                                          "state": base64.b64encode(shot).decode()})
        assert r.status_code == 200, r.text
        same = client.post("/explain", json={"agent": "sorting", "state": pixels.tolist()})
        assert same.json() == r.json()
    env.close()
    assert min(np.abs(shown[i] - shown[j]).mean() for i in range(3) for j in range(i)) > 1.0

    # A demo database made before agents carried samples gets them at the next start.
    assert client.delete("/v1/agents/sorting").status_code == 204
    with app.state.sessions() as session:
        for name, sigma in (("navigation-deterministic", 0.0), ("navigation-stochastic", 0.1)):
            register_navigation(session, name, sigma, tables=nav_tables[name])
        crud.create_agent(session, sorting_agent().model_copy(update={"samples": []}))
        assert client.get("/v1/agents/sorting").json()["samples"] == []
        assert ensure_demo_agents(session) == []
    again = client.get("/v1/agents/sorting").json()["samples"]
    assert [s["name"] for s in again] == [s.name for s in sorting_samples()]
    assert [s["sha256"] for s in again] == [s["sha256"] for s in agent["samples"]]
