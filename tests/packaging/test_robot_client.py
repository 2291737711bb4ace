"""examples/robot_client.py on the SDK alone: a fresh virtual environment with nothing but
`pip install openapi/client[robot]`, against a real `xrl serve --demo`."""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
from collections.abc import Iterator
from pathlib import Path

import httpx
import pytest
from serverkit import ServerProcess, free_port

ROOT = Path(__file__).resolve().parents[2]
EXAMPLE = ROOT / "examples" / "robot_client.py"


@pytest.fixture(scope="module")
def robot(tmp_path_factory: pytest.TempPathFactory) -> Iterator[tuple[Path, str]]:
    """The interpreter of a new venv that has only the SDK (and what it needs) installed, and
    the URL of a demo server, started first so that it gets ready while pip works."""
    tmp = tmp_path_factory.mktemp("sdk")
    server = ServerProcess(f"sqlite:///{tmp / 'xrl.db'}", tmp / "server.log", demo=True)
    try:
        client = shutil.copytree(ROOT / "openapi" / "client", tmp / "client",
                                 ignore=shutil.ignore_patterns("__pycache__", "build",
                                                               "*.egg-info"))
        # No pip inside the venv: this interpreter's pip installs into it (--python).
        subprocess.run([sys.executable, "-m", "venv", "--without-pip", str(tmp / "venv")],
                       check=True, timeout=120)
        python = tmp / "venv" / "bin" / "python"
        out = subprocess.run([sys.executable, "-m", "pip", "--python", str(python), "install",
                              "-q", "--disable-pip-version-check", "--no-compile",
                              f"{client}[robot]"],
                             capture_output=True, text=True, timeout=300)
        assert out.returncode == 0, out.stdout + out.stderr
        yield python, server.ready()
    finally:
        server.stop()


def run_example(python: Path, *args: str) -> subprocess.CompletedProcess[str]:
    env = {k: v for k, v in os.environ.items() if k not in ("PYTHONPATH", "VIRTUAL_ENV")}
    return subprocess.run([str(python), str(EXAMPLE), *args], cwd=python.parents[2], env=env,
                          capture_output=True, text=True, timeout=60)


def test_the_venv_has_the_sdk_and_not_the_service(robot):
    sdk_python, _ = robot
    probe = ("import importlib.util as u; "
             "print([m for m in ('xrl_explain_client', 'gymnasium', 'service', 'xrl_core', "
             "'torch', 'fastapi') if u.find_spec(m)])")
    out = subprocess.run([str(sdk_python), "-c", probe], cwd=sdk_python.parents[2],
                         env={k: v for k, v in os.environ.items() if k != "PYTHONPATH"},
                         capture_output=True, text=True, timeout=60)
    assert out.stdout.strip() == "['xrl_explain_client', 'gymnasium']", out.stderr


def test_the_robot_client_explains_and_reports_with_only_the_sdk(robot):
    sdk_python, url = robot
    r = run_example(sdk_python, "--url", url, "--episodes", "3")
    assert r.returncode == 0, r.stderr
    assert "[room 0] " in r.stdout and ": I chose to " in r.stdout, r.stdout
    assert "probability of reaching the table" in r.stdout
    assert "reported 3 episode(s)" in r.stdout and "could not report" not in r.stdout
    episodes = httpx.get(f"{url}/v1/agents/navigation-stochastic/episodes").json()
    assert episodes["count"] == 3
    r = run_example(sdk_python, "--url", url, "--episodes", "1", "--controller", "onboard",
                    "--seed", "3")
    assert r.returncode == 0, r.stderr
    assert "I chose to " in r.stdout and "reported 1 episode(s)" in r.stdout


def test_the_robot_client_acts_on_its_own_when_the_service_is_down(robot):
    sdk_python, _ = robot
    url = f"http://127.0.0.1:{free_port()}"  # nothing listens there
    r = run_example(sdk_python, "--url", url, "--episodes", "2", "--timeout", "0.2",
                    "--retries", "2", "--backoff", "0.01")
    assert r.returncode == 0, r.stderr
    assert "the explanation service is unreachable" in r.stdout
    assert "could not report 2 episode(s) after 2 tries" in r.stdout
    assert "reported 0 episode(s)" in r.stdout


def test_the_robots_rooms_are_the_demo_agents_world():
    """The example's stand-in for the robot has the doors of the task the agents learnt."""
    from xrl_core.envs import navigation

    sys.path.insert(0, str(ROOT / "openapi" / "client"))
    sys.path.insert(0, str(EXAMPLE.parent))
    import robot_client

    assert robot_client.DOORS == navigation.DOORS
    assert (robot_client.GOAL, robot_client.OUTSIDE) == (navigation.GOAL, navigation.OUTSIDE)
    assert robot_client.ACTIONS == navigation.ACTIONS
