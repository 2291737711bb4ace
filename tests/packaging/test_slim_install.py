"""`pip install xrl-explain` without extras serves: a new venv of the wheel alone holds no torch
and no MuJoCo, is under 500 MB, runs `xrl serve --demo` and answers every demo agent as the
full install does; the commands that need an extra say in one line which one."""

from __future__ import annotations

import base64
import fcntl
import hashlib
import json
import os
import shutil
import subprocess
import sys
import tomllib
import zipfile
from pathlib import Path
from typing import Any

import httpx
import pytest
from fastapi.testclient import TestClient
from serverkit import ServerProcess
from sqlalchemy import delete

from service import db
from service.app import create_app
from service.demo import SORTING_FILES, ensure_demo_agents
from service.models import Artifact
from service.registry import crud
from service.settings import Settings

ROOT = Path(__file__).resolve().parents[2]
VENVS = ROOT / ".venv-slim"
MAX_MB = 500
NOT_FOR_SERVING = ("torch", "mujoco", "safetensors", "scipy", "playwright",
                   "stable-baselines3", "sb3-contrib", "nvidia-cublas-cu12")
TRAIN = "pip install 'xrl-explain[train]'"

PNGS = [base64.b64encode((SORTING_FILES / "samples" / f"start-{i}.png").read_bytes()).decode()
        for i in (1, 2, 3)]
QUESTIONS: list[tuple[str, dict[str, Any]]] = [
    ("/explain", {"agent": "navigation-deterministic", "state": "room 0",
                  "chosen_action": "right"}),
    ("/explain", {"agent": "navigation-deterministic", "state": "room 4", "style": "q_value"}),
    ("/explain", {"agent": "navigation-stochastic", "state": "room 2",
                  "methods": ["memory", "learning", "introspection"]}),
    ("/explain/batch", {"agent": "navigation-stochastic", "states": ["room 0", "room 3", 4]}),
    *[("/explain", {"agent": "sorting", "state": png}) for png in PNGS],
    ("/explain", {"agent": "sorting", "state": PNGS[0], "style": "q_value",
                  "chosen_action": "grab"}),
    ("/explain/batch", {"agent": "sorting", "states": PNGS}),
]
"""What the test asks each demo agent: both navigation agents and the sorting DQN, in both
styles, one action, several methods, and batches."""


def venv_key() -> str:
    """The interpreter and the dependencies: a venv made for them is the venv that a new
    `pip install` of the wheel would make."""
    deps = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]["dependencies"]
    return hashlib.sha256(json.dumps([sys.version, sorted(deps)]).encode()).hexdigest()[:16]


@pytest.fixture(scope="module")
def slim(wheel: Path) -> Path:
    """The bin/ of a venv with the wheel installed as a user would (`python -m venv`, then
    `pip install` of the wheel, no extras, from the configured indexes). Its dependencies stay
    installed for the next session under a key of the dependency list, as tox keeps its envs;
    the wheel is installed again whenever its files changed."""
    venv = VENVS / venv_key()
    with zipfile.ZipFile(wheel) as z:  # the wheel's files and their hashes
        record = z.read(next(n for n in z.namelist() if n.endswith(".dist-info/RECORD")))
    VENVS.mkdir(exist_ok=True)
    with open(VENVS / "lock", "w") as lock:  # one builder at a time (pytest-xdist workers)
        fcntl.flock(lock, fcntl.LOCK_EX)
        if not (venv / "installed").exists():
            for old in VENVS.iterdir():
                if old.is_dir():
                    shutil.rmtree(old)
            subprocess.run([sys.executable, "-m", "venv", str(venv)], check=True, timeout=300)
            pip([venv / "bin" / "pip", "install", "-q", str(wheel)])
            (venv / "installed").write_bytes(record)
        elif (venv / "installed").read_bytes() != record:
            pip([venv / "bin" / "pip", "install", "-q", "--no-deps", "--force-reinstall",
                 str(wheel)])
            (venv / "installed").write_bytes(record)
    return venv / "bin"


def pip(command: list[Any]) -> None:
    out = subprocess.run([str(c) for c in command], capture_output=True, text=True, timeout=900,
                         env=clean_env())
    assert out.returncode == 0, out.stdout + out.stderr


def clean_env(**extra: str) -> dict[str, str]:
    """This environment without the checkout on the path: the venv runs its own install."""
    return {**{k: v for k, v in os.environ.items() if k != "PYTHONPATH"}, **extra}


def test_the_venv_holds_no_torch_and_is_small(slim):
    listed = subprocess.run([slim / "pip", "list", "--format=json"], capture_output=True,
                            text=True, check=True, env=clean_env()).stdout
    names = {p["name"].lower().replace("_", "-") for p in json.loads(listed)}
    assert {"xrl-explain", "onnxruntime", "fastapi"} <= names
    assert names.isdisjoint(NOT_FOR_SERVING), sorted(names & set(NOT_FOR_SERVING))
    where = subprocess.run([slim / "python", "-c", "import service; print(service.__file__)"],
                           cwd=slim, capture_output=True, text=True, check=True,
                           env=clean_env()).stdout
    assert where.startswith(str(slim.parent)), where
    size = sum(p.stat().st_size for p in slim.parent.rglob("*")
               if p.is_file() and not p.is_symlink())
    print(f"slim venv: {size / 1e6:.0f} MB")  # noqa: T201 - the number the README quotes
    assert size < MAX_MB * 1e6, f"{size / 1e6:.0f} MB"


def expected_answers(tmp: Path) -> list[Any]:
    """The full install's answers (this interpreter's, in-process) to QUESTIONS."""
    url = f"sqlite:///{tmp / 'full.db'}"
    db.upgrade(url)
    engine = db.make_engine(url)
    with db.session_factory(engine)() as session:
        ensure_demo_agents(session)
    engine.dispose()
    with TestClient(create_app(Settings(database_url=url))) as client:
        return [client.post(path, json=body).json() for path, body in QUESTIONS]


def add_legacy_version(url: str, meta: dict[str, Any]) -> int:
    """A sorting version of the demo's weights without its ONNX export; its number."""
    engine = db.make_engine(url)
    with db.session_factory(engine)() as s:
        version = crud.add_network_version(s, "sorting", meta["architecture"], meta["spec"],
                                           (SORTING_FILES / "weights.safetensors").read_bytes(),
                                           "registered before exports", [])
        s.execute(delete(Artifact).where(Artifact.version_id == version.id,
                                         Artifact.kind == "onnx"))
        s.commit()
        number = version.number
    engine.dispose()
    return number


class SlimServer(ServerProcess):
    """`xrl serve` of the venv, outside the checkout."""

    def __init__(self, bin_dir: Path, tmp: Path):
        self.bin_dir = bin_dir
        super().__init__(f"sqlite:///{tmp / 'slim.db'}", tmp / "server.log", demo=True,
                         env={"PYTHONPATH": None}, cwd=tmp)

    def start(self, demo: bool = False, workers: int = 1) -> None:
        with open(self.log, "a") as out:
            self.proc = subprocess.Popen(
                [self.bin_dir / "xrl", "serve", "--port", str(self.port),
                 *(["--demo"] if demo else [])],
                cwd=self.cwd, env=self.env, stdout=out, stderr=subprocess.STDOUT, text=True)


def test_it_serves_the_demo_agents_as_the_full_install_does(slim, tmp_path):
    server = SlimServer(slim, tmp_path)
    try:
        want = expected_answers(tmp_path)  # while the server starts
        base = server.ready()
        got = [httpx.post(base + path, json=body, timeout=60) for path, body in QUESTIONS]
        assert [r.status_code for r in got] == [200] * len(QUESTIONS), [r.text for r in got]
        for (_, body), r, w in zip(QUESTIONS, got, want, strict=True):
            assert r.json() == w, body["agent"]
        # A known architecture's weights need torch to be exported: refused, saying so.
        meta = json.loads((SORTING_FILES / "agent.json").read_text())
        refused = httpx.post(f"{base}/v1/agents/sorting/versions/network", data={
            "architecture": meta["architecture"], "spec": json.dumps(meta["spec"])}, files={
            "weights": ("w", (SORTING_FILES / "weights.safetensors").read_bytes(), "x")})
        assert refused.status_code == 422
        assert f"architecture 'paper-cnn' needs PyTorch: {TRAIN}" in refused.text
        # A version registered before ONNX exports (here by the full install, its export
        # dropped) would be exported on first load: the same words, not a traceback.
        legacy = add_legacy_version(server.database_url, meta)
        r = httpx.post(base + "/explain", json={"agent": "sorting", "version": legacy,
                                                "state": PNGS[0]})
        assert r.status_code == 501
        assert r.json() == {"detail": "serving a network version registered before ONNX "
                                      f"exports needs PyTorch: {TRAIN}"}
    finally:
        server.stop()
    assert "demo agents registered: navigation-deterministic, navigation-stochastic, " \
           "sorting" in server.output()


@pytest.mark.parametrize("command", [
    ["train", "sorting"], ["reproduce", "sorting"],
    ["convert", "dqn", str(SORTING_FILES), "out.onnx"], ["convert", "sb3", "m.zip", "out.onnx"],
])
def test_a_command_that_needs_the_train_extra_says_so(slim, tmp_path, command):
    out = subprocess.run([slim / "xrl", *command], cwd=tmp_path, capture_output=True,
                         text=True, timeout=120, env=clean_env())
    assert out.returncode == 1
    assert out.stderr == f"xrl {' '.join(command[:2])} needs PyTorch: {TRAIN}\n"
    assert not (tmp_path / "out.onnx").exists()


def test_the_torch_runtime_needs_the_train_extra(slim, tmp_path):
    out = subprocess.run([slim / "xrl", "serve"], cwd=tmp_path, capture_output=True, text=True,
                         timeout=120, env=clean_env(XRL_NETWORK_RUNTIME="torch"))
    assert out.returncode == 2
    assert out.stderr == ("XRL_NETWORK_RUNTIME: Value error, the torch runtime needs PyTorch: "
                          f"{TRAIN} (got 'torch')\n")
