"""The peer for bench/http_load.py: MLServer serving the same Q-table's probabilities of success.

A user who wants "a Q-table's introspection probabilities over HTTP" would otherwise write an
`mlserver.MLModel` and serve it with MLServer (seldon's, from PyPI). This module does that, as
its documentation shows: a custom model (MODEL_SOURCE, written to a temporary model repository
with its model-settings.json) answering the V2 inference protocol,
`POST /v2/models/introspection/infer`, with the state id as an INT64 input tensor and the
per-action probabilities as an FP64 output, P = clip((1 - sigma)(0.5 log10(Q / R_T) + 1), 0, 1)
computed afresh for each request from the state's Q-row.

MLServer pins an older FastAPI than ours, so it lives in a virtualenv of its own, made on first
use at `.venv-mlserver/` (gitignored; XRL_MLSERVER_VENV names another folder) with the pinned
REQUIREMENTS (no torch). Its settings are its defaults but for the ports and
`metrics_endpoint: null`: the Prometheus middleware it
otherwise puts on every request is off. `parallel_workers` is its default, 1: the REST
server's process hands each request to one inference worker process (MLServer's "inference
pool"); bench/http_load.py also runs it with 0, the model on the REST server's event loop in a
single process, as ours runs. gRPC cannot be turned
off; it listens on a port of its own and costs nothing while it is not asked. `debug` stays at
its default (True), which keeps uvicorn's access log on.
"""

from __future__ import annotations

import json
import os
import shutil
import socket
import subprocess
import sys
import tempfile
import time
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from pathlib import Path

import httpx
import numpy as np

ROOT = Path(__file__).resolve().parents[1]
VENV = Path(os.environ.get("XRL_MLSERVER_VENV", "") or ROOT / ".venv-mlserver")
"""Where MLServer's virtualenv is made (XRL_MLSERVER_VENV: elsewhere, e.g. /tmp/mlserver-venv)."""
MLSERVER_VERSION = "1.7.1"
# pip cannot resolve mlserver's loose OpenTelemetry ranges on its own (ResolutionImpossible
# after backtracking), so the OpenTelemetry packages are pinned to one release train.
REQUIREMENTS = (f"mlserver=={MLSERVER_VERSION}", "opentelemetry-sdk==1.34.0",
                "opentelemetry-exporter-otlp-proto-grpc==1.34.0",
                "opentelemetry-instrumentation-fastapi==0.55b0",
                "opentelemetry-instrumentation-grpc==0.55b0",
                # uvloop 0.22+ has no implicit event loop in a new process, which its
                # inference worker relies on ("There is no current event loop").
                "uvloop==0.21.0")
MODEL = "introspection"
INFER_PATH = f"/v2/models/{MODEL}/infer"
SETTINGS = {"metrics_endpoint": None}
DEFAULT_WORKERS = 1
"""MLServer's own default for `parallel_workers`: one inference worker process."""

MODEL_SOURCE = '''
"""A Q-table's introspection probabilities of success, computed for each request."""

import numpy as np
from mlserver import MLModel
from mlserver.codecs import NumpyCodec
from mlserver.types import InferenceRequest, InferenceResponse


class Introspection(MLModel):
    async def load(self) -> bool:
        extra = self.settings.parameters.extra
        self.q_table = np.asarray(extra["q_table"], dtype=np.float64)
        self.r_t = float(extra["r_t"])
        self.sigma = float(extra["sigma"])
        return True

    async def predict(self, payload: InferenceRequest) -> InferenceResponse:
        state = NumpyCodec.decode_input(payload.inputs[0])
        ratio = self.q_table[int(state.flat[0])] / self.r_t
        p = np.zeros(ratio.shape)
        positive = ratio > 0
        p[positive] = (1.0 - self.sigma) * (0.5 * np.log10(ratio[positive]) + 1.0)
        p = np.clip(p, 0.0, 1.0)
        return InferenceResponse(model_name=self.name,
                                 outputs=[NumpyCodec.encode_output("probabilities", p)])
'''


def infer_body(state: int) -> dict:
    """A V2 inference request asking about one state."""
    return {"inputs": [{"name": "state", "shape": [1], "datatype": "INT64", "data": [state]}]}


def ensure_venv() -> Path:
    """The `mlserver` command of .venv-mlserver, made (python3 -m venv, pip) unless it holds
    REQUIREMENTS already."""
    mlserver, marker = VENV / "bin" / "mlserver", VENV / "bench-requirements.txt"
    wanted = "\n".join(REQUIREMENTS)
    if mlserver.exists() and marker.exists() and marker.read_text() == wanted:
        return mlserver
    print(f"making {VENV} with mlserver {MLSERVER_VERSION} (a minute or two, once)", flush=True)
    subprocess.run([sys.executable, "-m", "venv", "--clear", str(VENV)], check=True)
    subprocess.run([str(VENV / "bin" / "pip"), "install", "--quiet", *REQUIREMENTS], check=True)
    marker.write_text(wanted)
    return mlserver


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return int(s.getsockname()[1])


@contextmanager
def running(q_table: np.ndarray, r_t: float, sigma: float,
            parallel_workers: int = DEFAULT_WORKERS) -> Iterator[str]:
    """MLServer serving the model on a free port, stopped on exit: yields its base URL.
    `parallel_workers`: 1 (MLServer's default) or 0 (the model on the REST server's loop)."""
    mlserver = ensure_venv()
    repo = Path(tempfile.mkdtemp(prefix="mlserver-peer-"))
    (repo / "model.py").write_text(MODEL_SOURCE)
    (repo / "model-settings.json").write_text(json.dumps({
        "name": MODEL, "implementation": "model.Introspection",
        "parameters": {"extra": {"q_table": np.asarray(q_table).tolist(),
                                 "r_t": r_t, "sigma": sigma}}}))
    port = free_port()
    (repo / "settings.json").write_text(json.dumps({
        **SETTINGS, "parallel_workers": parallel_workers, "host": "127.0.0.1",
        "http_port": port, "grpc_port": free_port()}))
    # Its own interpreter and packages: our PYTHONPATH stays out.
    env = {k: v for k, v in os.environ.items() if k != "PYTHONPATH"}
    log = repo / "mlserver.log"
    with log.open("wb") as out:
        server = subprocess.Popen([str(mlserver), "start", str(repo)], cwd=repo, env=env,
                                  stdout=out, stderr=subprocess.STDOUT)
    base = f"http://127.0.0.1:{port}"
    try:
        wait_ready(f"{base}/v2/models/{MODEL}/ready", server, log)
        yield base
    finally:
        server.terminate()
        try:
            server.wait(timeout=30)
        except subprocess.TimeoutExpired:
            server.kill()
            server.wait()
        shutil.rmtree(repo, ignore_errors=True)


def wait_ready(url: str, server: subprocess.Popen, log: Path, timeout: float = 120) -> None:
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        if server.poll() is not None:
            tail = log.read_text(errors="replace")[-3000:]
            raise RuntimeError(f"MLServer exited with {server.returncode} before it was "
                               f"ready:\n{tail}")
        try:
            if httpx.get(url, timeout=1).status_code == 200:
                return
        except httpx.HTTPError:
            pass
        time.sleep(0.2)
    raise RuntimeError(f"MLServer not ready after {timeout:.0f} s")


def probabilities(base: str, state: int) -> list[float]:
    """MLServer's answer about one state: the per-action probabilities."""
    answer = httpx.post(f"{base}{INFER_PATH}", json=infer_body(state), timeout=10)
    answer.raise_for_status()
    return [float(p) for p in answer.json()["outputs"][0]["data"]]


Wrk = Callable[[str, int, int, Path, list[dict]], dict]


def load(base: str, wrk: Wrk, connections: int, duration: int, tmp: Path,
         states: list[int]) -> dict:
    """A wrk run on MLServer's V2 infer endpoint cycling through `states`, with http_load's
    `wrk` (so the same clients, timing and result keys as every other row)."""
    return wrk(f"{base}{INFER_PATH}", connections, duration, tmp, [infer_body(s) for s in states])
