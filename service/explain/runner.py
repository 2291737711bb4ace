"""ONNX Runtime, as both the registry's checks (at upload) and /explain's network versions run
it: sessions on a model's bytes, forward passes under a watchdog, and its errors in the
client's words.

Sessions are built and run off the event loop (ONNX Runtime lets go of the GIL meanwhile), in
forward passes of as many rows as `RunLimits.max_elements` allows, each stopped by the
watchdog (`DEADLINES`) once it outlasts `RunLimits.timeout_s`, and all of them when the worker
stops. The memory arena is off: a session gives back what a pass took once it is done,
rather than keeping its peak for good.
"""

from __future__ import annotations

import logging
import re
import tempfile
import threading
import time
import weakref
from collections.abc import Iterator
from contextlib import contextmanager
from functools import cache
from typing import Any

import numpy as np
from numpy.typing import NDArray

from service import errors
from service.settings import RunLimits

log = logging.getLogger("xrl.service")

_ORT_PREFIX = re.compile(r"^\s*\[ONNXRuntimeError\]\s*:\s*\d+\s*:\s*\w+\s*:\s*")
# "path/file.cc:123 Function(args)" (where in ORT's source it failed), absolute paths (the
# server's folders), "ns::Class::method(...)" (C++ signatures): none of them the client's.
_SOURCE = re.compile(r"\S+\.(?:cc|cpp|cxx|h|hpp)(?::\d+)?(?:\s+[A-Za-z_][\w:<>~]*"
                     r"(?:\([^()]*(?:\([^()]*\)[^()]*)*\))?)?")
_PATH = re.compile(r"[\"']?(?<![\w.])/[^\s\"']+[\"']?")
_SIGNATURE = re.compile(r"(?:[\w~]+::)+[\w~<>]+(?:\([^()]*(?:\([^()]*\)[^()]*)*\))?"
                        r"(?:\s*const)?")


def ort_reason(e: BaseException) -> str:
    """ONNX Runtime's message for `e` in the client's words: its first line without the error
    code, source paths and C++ signatures (what a client needs is the reason, not our build)."""
    text = _ORT_PREFIX.sub("", str(e).splitlines()[0] if str(e) else type(e).__name__)
    text = _PATH.sub("(a path)", _SIGNATURE.sub("", _SOURCE.sub("", text)))
    text = re.sub(r"\s+", " ", text).strip(" :,")
    return text[:300] or "no reason given"


@cache
def _no_files_folder() -> str:
    """An empty folder of this process's own: where ONNX Runtime would look for external data.
    The checks refuse every model that has any (service.registry.onnx_checks); should one get
    through, it finds nothing there rather than the working directory's files."""
    return tempfile.mkdtemp(prefix="xrl-onnx-nofiles-")


def make_session(data: bytes) -> Any:
    """An ONNX Runtime session on the model's bytes: one thread, nothing read from disk, no
    memory arena."""
    import onnxruntime as ort

    opts = ort.SessionOptions()
    opts.intra_op_num_threads = 1
    opts.inter_op_num_threads = 1
    opts.execution_mode = ort.ExecutionMode.ORT_SEQUENTIAL
    opts.log_severity_level = 3
    # The arena would keep a pass's peak memory for the session's lifetime (a large batch's,
    # in every worker); without it each pass frees what it took.
    opts.enable_cpu_mem_arena = False
    opts.add_session_config_entry("session.model_external_initializers_file_folder_path",
                                  _no_files_folder())
    try:
        return ort.InferenceSession(data, sess_options=opts, providers=["CPUExecutionProvider"])
    except Exception as e:  # noqa: BLE001 - ORT raises its own Fail/InvalidGraph types
        raise errors.BadArtifact("model", f"ONNX Runtime cannot load the model: "
                                          f"{ort_reason(e)}") from e


class Deadlines:
    """The watchdog of a set of forward passes: a pass that outlasts its deadline is stopped
    (ONNX Runtime's `RunOptions.terminate`), and `close` stops every pass (at once, or after
    a grace) and then refuses new ones (the worker is stopping). One thread, woken only when
    a deadline comes sooner than the one it waits for."""

    def __init__(self) -> None:
        # Reentrant: `close` runs from a signal handler (service.runtime.serving), which may
        # interrupt the main thread while it holds the lock.
        self._cond = threading.Condition(threading.RLock())
        self._runs: dict[int, tuple[float, Any]] = {}
        self._next_id = 0
        self._wake_at = float("inf")
        self._closing_at = float("inf")
        self._thread: threading.Thread | None = None
        _ALL.add(self)

    @property
    def closed(self) -> bool:
        return time.monotonic() >= self._closing_at

    @contextmanager
    def run(self, timeout_s: float) -> Iterator[Any]:
        """The RunOptions of one pass, stopped `timeout_s` from now."""
        import onnxruntime as ort

        options = ort.RunOptions()
        due = time.monotonic() + timeout_s
        with self._cond:
            if self.closed:
                raise errors.ShuttingDown("the worker is stopping; retry")
            key = self._next_id = self._next_id + 1
            self._runs[key] = (due, options)
            if self._thread is None:
                self._thread = threading.Thread(target=self._watch, name="xrl-onnx-deadlines",
                                                daemon=True)
                self._thread.start()
            if due < self._wake_at:
                self._cond.notify()
        try:
            yield options
        finally:
            with self._cond:
                del self._runs[key]

    def _watch(self) -> None:
        with self._cond:
            while True:
                if self.closed and not self._runs:  # nothing more to watch, ever
                    self._thread = None
                    return
                now = time.monotonic()
                for due, options in list(self._runs.values()):
                    if min(due, self._closing_at) <= now:
                        options.terminate = True
                pending = [min(due, self._closing_at) for due, _ in self._runs.values()]
                pending.append(self._closing_at)
                self._wake_at = min([t for t in pending if t > now], default=float("inf"))
                self._cond.wait(None if self._wake_at == float("inf")
                                else self._wake_at - now)

    def close(self, after_s: float = 0.0) -> None:
        """Stop every pass `after_s` from now (or sooner, if already closing), and refuse
        new ones from then on."""
        with self._cond:
            self._closing_at = min(self._closing_at, time.monotonic() + after_s)
            if after_s <= 0:
                for _, options in list(self._runs.values()):
                    options.terminate = True
            self._cond.notify()


_ALL: weakref.WeakSet[Deadlines] = weakref.WeakSet()


def stop_all_passes(after_s: float) -> None:
    """Every watchdog of this process stops its passes `after_s` from now: the worker got
    SIGTERM, and a pass with minutes left must not hold its shutdown."""
    for deadlines in list(_ALL):
        deadlines.close(after_s)


DEADLINES = Deadlines()
"""The watchdog of passes outside an app's serving (uploads, the command line); each app has
its own for the versions it serves, closed when it stops (service.app)."""


class OnnxRunner:
    """Observations in, (Q-values, success estimates or None) out, on an ONNX Runtime session;
    every output checked to be (batch, n_actions) on every pass."""

    def __init__(self, session: Any, meta: dict[str, Any], n_actions: int,
                 limits: RunLimits, field: str = "state", deadlines: Deadlines = DEADLINES):
        """`field`: what a refusal names (the request's state; the upload's model);
        `deadlines`: the watchdog that stops its passes."""
        self.session = session
        self.deadlines = deadlines
        self.input = meta["input"]
        self.outputs = [meta["q_output"]] + ([meta["success_output"]]
                                             if meta.get("success_output") else [])
        self.channels_first = bool(meta.get("channels_first"))
        self.divide_by = float(meta.get("divide_by", 1.0))
        self.batch_fixed = bool(meta.get("batch_fixed"))
        self.n_actions = n_actions
        self.timeout_s = limits.timeout_s
        self.field = field
        per_row = max(1, int(meta.get("row_elements") or 1))
        self.rows = 1 if self.batch_fixed else max(1, limits.max_elements // per_row)
        """Observations per forward pass: as many as `limits.max_elements` holds."""

    def __call__(self, x: NDArray[Any]) -> tuple[NDArray[np.float64], NDArray[np.float64] | None]:
        x = np.asarray(x, dtype=np.float32)
        if self.divide_by != 1.0:
            x = x / np.float32(self.divide_by)
        if self.channels_first:
            x = x.transpose(0, 3, 1, 2)
        x = np.ascontiguousarray(x)
        if len(x) <= self.rows:
            return self._run(x)
        parts = [self._run(x[i:i + self.rows]) for i in range(0, len(x), self.rows)]
        q = np.concatenate([a for a, _ in parts])
        p = None if parts[0][1] is None else np.concatenate(
            [b for _, b in parts if b is not None])
        return q, p

    def _run(self, x: NDArray[np.float32]) -> tuple[NDArray[np.float64],
                                                    NDArray[np.float64] | None]:
        with self.deadlines.run(self.timeout_s) as options:
            try:
                res = self.session.run(self.outputs, {self.input: x}, options)
            except Exception as e:  # noqa: BLE001 - ORT's own error types
                if self.deadlines.closed:
                    raise errors.ShuttingDown("the worker is stopping; retry") from e
                if options.terminate:
                    raise errors.InvalidInput(self.field, f"the agent's model took longer than "
                                              f"{self.timeout_s:g} s to compute this input and "
                                              f"was stopped (setting "
                                              f"XRL_NETWORK_RUN_TIMEOUT_S)") from e
                raise errors.InvalidInput(self.field, f"the agent's model cannot compute this "
                                                      f"input: {ort_reason(e)}") from e
        q = self._checked(res[0], self.outputs[0], len(x))
        p = None if len(res) < 2 else self._checked(res[1], self.outputs[1], len(x))
        return q, p

    def _checked(self, out: Any, name: str, n: int) -> NDArray[np.float64]:
        """An output as (n, n_actions) float64, refused where the model gave another shape
        (one that narrows for some inputs, is reduced over the batch, or is wider)."""
        shape = list(np.shape(out))
        if shape != [n, self.n_actions]:
            raise errors.BadShape(self.field, f"the agent's model gives its output {name!r} "
                                              f"the shape {shape} for {n} observation(s); its "
                                              f"{self.n_actions} actions need "
                                              f"[{n}, {self.n_actions}]")
        return np.asarray(out, dtype=np.float64)
