"""Every Q-network is served on ONNX Runtime: a worker that answers the sorting DQN never
imports torch, a version registered before exports is exported when first loaded, and the
demo's shipped ONNX file computes what its shipped weights do."""

from __future__ import annotations

import base64
import io
import json
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import onnxruntime as ort
import pytest
import torch
from PIL import Image
from sqlalchemy import delete

from service.demo import SORTING_DEMO, SORTING_FILES, register_sorting, sorting_agent
from service.explain.onnx import OnnxVersion
from service.models import Artifact
from service.registry import crud
from xrl_core.agents.networks import build_network, load_weights

ROOT = Path(__file__).resolve().parents[2]

SERVE = """
import sys
import numpy as np
from fastapi.testclient import TestClient
from service.app import create_app
from service.settings import Settings
app = create_app(Settings(database_url=sys.argv[1]))
with TestClient(app) as c:
    img = np.random.default_rng(0).integers(0, 256, (64, 64, 3)).tolist()
    r = c.post("/explain", json={"agent": "sorting", "state": img})
    assert r.status_code == 200, r.text
    print(r.json()["chosen_action"], "torch" in sys.modules, "onnxruntime" in sys.modules)
"""


def test_a_worker_answers_the_sorting_dqn_without_torch(app, database_url):
    with app.state.sessions() as s:
        register_sorting(s)
    out = subprocess.run([sys.executable, "-c", SERVE, database_url], capture_output=True,
                         text=True, timeout=300, cwd=ROOT,
                         env={**os.environ, "PYTHONPATH": str(ROOT)})
    assert out.returncode == 0, out.stderr
    chosen, torch_loaded, ort_loaded = out.stdout.split()
    assert chosen in {"grab", "drop", "right", "left"}
    assert (torch_loaded, ort_loaded) == ("False", "True")


def test_a_version_registered_before_exports_is_exported_on_first_load(app, client):
    meta = json.loads((SORTING_FILES / "agent.json").read_text())
    with app.state.sessions() as s:
        crud.create_agent(s, sorting_agent())
        crud.add_network_version(s, SORTING_DEMO, meta["architecture"], meta["spec"],
                                 (SORTING_FILES / "weights.safetensors").read_bytes(),
                                 "the demo's weights", ["production"])
        s.execute(delete(Artifact).where(Artifact.kind == "onnx"))
        s.commit()
    img = np.random.default_rng(1).integers(0, 256, (64, 64, 3)).tolist()
    r = client.post("/explain", json={"agent": "sorting", "state": img})
    assert r.status_code == 200, r.text
    _, lv = app.state.cache.get("sorting", None, None)
    assert isinstance(lv, OnnxVersion) and lv.has_success_estimate


def test_the_shipped_onnx_file_computes_the_shipped_weights_on_the_samples():
    meta = json.loads((SORTING_FILES / "agent.json").read_text())
    net = load_weights(build_network(meta["architecture"], meta["spec"]),
                       (SORTING_FILES / "weights.safetensors").read_bytes())
    shown = json.loads((SORTING_FILES / "samples" / "samples.json").read_text())
    obs = np.stack([np.asarray(Image.open(SORTING_FILES / "samples" / s["file"]))
                    for s in shown]).astype(np.float32)
    with torch.inference_mode():
        q, p = (t.double().numpy() for t in net.forward_both(
            torch.from_numpy(obs).permute(0, 3, 1, 2) / 255.0))
    session = ort.InferenceSession(str(SORTING_FILES / "model.onnx"),
                                   providers=["CPUExecutionProvider"])
    q_onnx, p_onnx = session.run(["q", "p"], {"obs": obs})
    assert obs.shape == (3, 64, 64, 3) and np.ptp(q[:, 0]) > 0  # three different images
    np.testing.assert_allclose(q_onnx, q, rtol=0, atol=1e-5)
    np.testing.assert_allclose(p_onnx, p, rtol=0, atol=1e-5)


def test_the_demo_serves_the_onnx_file_as_it_is(app, client):
    with app.state.sessions() as s:
        register_sorting(s)
    version = client.get("/v1/agents/sorting/versions/1").json()
    model = (SORTING_FILES / "model.onnx").read_bytes()
    assert [(a["kind"], a["size"]) for a in version["artifacts"]] == [("onnx", len(model))]
    assert set(version["methods"]) == {"introspection", "learning"}
    png = (SORTING_FILES / "samples" / "start-1.png").read_bytes()
    r = client.post("/explain", json={"agent": "sorting", "state": base64.b64encode(png).decode()})
    assert r.status_code == 200, r.text
    obs = np.asarray(Image.open(io.BytesIO(png)), dtype=np.float32)[None]
    (q,) = ort.InferenceSession(model, providers=["CPUExecutionProvider"]).run(["q"], {"obs": obs})
    assert [a["q_value"] for a in r.json()["actions"]] == pytest.approx(q[0].tolist(), abs=1e-6)
