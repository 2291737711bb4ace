"""The core stands alone: importing all of xrl_core loads no service, web or database code;
and serving loads none of the training stack (torch, MuJoCo, SciPy...)."""

import os
import subprocess
import sys

FORBIDDEN = ("service", "fastapi", "sqlalchemy", "starlette", "uvicorn")

CHECK = f"""
import importlib, pkgutil, sys
import xrl_core
names = ["xrl_core"] + [m.name for m in pkgutil.walk_packages(xrl_core.__path__, "xrl_core.")]
for name in names:
    importlib.import_module(name)
assert "xrl_core.cli" in names
loaded = sorted({{m.split(".")[0] for m in sys.modules}} & set({FORBIDDEN!r}))
print(len(names), " ".join(loaded))
"""


def test_importing_every_core_module_loads_no_service_code():
    out = subprocess.run([sys.executable, "-c", CHECK], capture_output=True, text=True,
                         timeout=300, env={**os.environ, "MUJOCO_GL": "egl"})
    assert out.returncode == 0, out.stderr
    count, *loaded = out.stdout.split()
    assert int(count) > 10
    assert loaded == [], f"xrl_core imports {loaded}"


TRAINING = ("torch", "mujoco", "matplotlib", "scipy", "safetensors", "stable_baselines3")
"""What serving never loads: `pip install xrl-explain` installs none of it but matplotlib, whose
one use (the reliability diagram's PNG) imports it then (tests/packaging/test_slim_install.py
serves from such an install)."""

SERVE = f"""
import base64, sys
from pathlib import Path
from fastapi.testclient import TestClient
import service.cli
from service import db
from service.app import create_app
from service.demo import SORTING_FILES, ensure_demo_agents
from service.settings import Settings
url = f"sqlite:///{{Path(sys.argv[1]) / 'demo.db'}}"
db.upgrade(url)
engine = db.make_engine(url)
with db.session_factory(engine)() as session:
    added = ensure_demo_agents(session)
engine.dispose()
png = base64.b64encode((SORTING_FILES / "samples" / "start-1.png").read_bytes()).decode()
with TestClient(create_app(Settings(database_url=url))) as client:
    for agent, state in (("navigation-deterministic", "room 0"),
                         ("navigation-stochastic", "room 2"), ("sorting", png)):
        r = client.post("/explain", json={{"agent": agent, "state": state}})
        assert r.status_code == 200, r.text
loaded = sorted({{m.split(".")[0] for m in sys.modules}} & set({TRAINING!r}))
print(",".join(added), " ".join(loaded))
"""


def test_serving_the_demo_agents_loads_no_training_stack(tmp_path):
    out = subprocess.run([sys.executable, "-c", SERVE, str(tmp_path)], capture_output=True,
                         text=True, timeout=300, env={**os.environ, "MUJOCO_GL": "egl"})
    assert out.returncode == 0, out.stderr
    added, *loaded = out.stdout.split()
    assert added == "navigation-deterministic,navigation-stochastic,sorting"
    assert loaded == [], f"serving imports {loaded}"
