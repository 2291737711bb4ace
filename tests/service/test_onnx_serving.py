"""Every Q-network is served on ONNX Runtime: a worker that answers the sorting DQN never
imports torch, and a version registered before exports is exported when first loaded."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import numpy as np
from sqlalchemy import delete

from service.demo import register_sorting
from service.explain.onnx import OnnxVersion
from service.models import Artifact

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
    with app.state.sessions() as s:
        register_sorting(s)
        s.execute(delete(Artifact).where(Artifact.kind == "onnx"))
        s.commit()
    img = np.random.default_rng(1).integers(0, 256, (64, 64, 3)).tolist()
    r = client.post("/explain", json={"agent": "sorting", "state": img})
    assert r.status_code == 200, r.text
    _, lv = app.state.cache.get("sorting", None, None)
    assert isinstance(lv, OnnxVersion) and lv.has_success_estimate
