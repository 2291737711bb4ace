"""Several uvicorn workers, each with its own listening socket on the same port (SO_REUSEPORT).

uvicorn's own `--workers` has every worker accept from one shared socket, and an idle worker
accepts every connection waiting at once (asyncio takes up to the backlog per wake-up): robots
that connect together can all land on one worker while the others idle, for as long as their
keep-alive connections last. With a socket per worker the kernel spreads new connections over
the workers by a hash of their addresses (docs/benchmarks.md, "What the service does for
speed", has the measurement: with a shared socket throughput halved in some runs).

The parent only supervises: it starts the workers, starts a new one when one dies, and on
SIGTERM or SIGINT stops them all (uvicorn's graceful shutdown for `DRAIN_S`, then SIGKILL
after `GRACE_S`). It also makes the table of rate-limit counters, in a file that its workers map
into memory and share (service.runtime.ratelimit). Each worker (or the one process) makes the
app itself and then freezes the garbage collector's view of it (`made_and_frozen`). Where the
platform lacks SO_REUSEPORT, `serve` falls back to uvicorn's workers, which make the app
their own way (nothing frozen) and each keep their own counters.
"""

from __future__ import annotations

import gc
import logging
import multiprocessing
import os
import signal
import socket
import sys
import time
from multiprocessing.process import BaseProcess
from pathlib import Path
from types import FrameType
from typing import Any

import uvicorn

from service.runtime import ratelimit
from service.runtime.observability import configure_logging
from service.runtime.ratelimit import SharedFileStorage

log = logging.getLogger("xrl.serving")

DRAIN_S = 5.0
"""How long a stopping worker waits for its requests to finish (uvicorn's
timeout_graceful_shutdown); then it cancels them, stops its forward passes (the app's
`Deadlines.close`) and exits: SIGTERM stops the server within seconds even with a worker in
the middle of a long pass."""
PASS_GRACE_S = DRAIN_S - 1.0
"""How long the forward passes running at SIGTERM may go on: within the drain, so that their
requests are answered (503, Retry-After) before it ends."""
GRACE_S = 8.0
"""How long stopping workers get to exit (DRAIN_S and their shutdown) before they are
killed."""
QUICK_DEATH_S = 5.0
"""A worker that dies sooner than this after it started counts as failing to start."""
MAX_QUICK_DEATHS = 5
"""Workers failing to start this many times in a row stop the service (bad config, port)."""


def _shared_port_socket(host: str, port: int) -> socket.socket:
    """A TCP socket bound to host:port that other such sockets may share (SO_REUSEPORT)."""
    family = socket.AF_INET6 if ":" in host else socket.AF_INET
    # IPPROTO_TCP named, not 0: asyncio sets TCP_NODELAY on accepted sockets only then (else
    # Nagle and delayed ACKs add 40 ms to a keep-alive request).
    sock = socket.socket(family, socket.SOCK_STREAM, socket.IPPROTO_TCP)
    sock.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
    sock.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEPORT, 1)
    try:
        sock.bind((host, port))
    except OSError:
        sock.close()
        raise
    return sock


def made_and_frozen(app: str, app_dir: str | None) -> Any:
    """The app made by the factory `app` ("module:function"), with everything alive then moved
    out of the garbage collector's sight (gc.freeze), and the collector tuned for requests.

    A request that makes many objects (a batch of episodes) triggers full collections, and
    each one walks every object the process holds, the modules' and the app's included, several
    times a second while episodes come in. Frozen, the start-up objects are never walked
    again; they live as long as the process anyway."""
    import uvicorn.importer

    if app_dir:
        sys.path.insert(0, app_dir)
    instance = uvicorn.importer.import_from_string(app)()
    tune_collector()
    return instance


def one_torch_thread() -> None:
    """Q-networks compute on one thread per process (unless OMP_NUM_THREADS says otherwise):
    the workers are the parallelism, and a worker answers one request at a time anyway. With
    torch's default, a thread per core in every worker, the workers' threads fight over the
    cores."""
    os.environ.setdefault("OMP_NUM_THREADS", "1")  # for torch imported later, and workers
    if "torch" in sys.modules:  # imported already (the demo's registration, say)
        sys.modules["torch"].set_num_threads(int(os.environ["OMP_NUM_THREADS"]))


def tune_collector() -> None:
    """Freeze what is alive now (the start-up), and collect the youngest generation every
    10,000 new objects rather than 700: a request's objects mostly die with it, so fewer
    collections free as much."""
    gc.collect()  # the garbage of the start-up is freed, not frozen
    gc.freeze()
    gc.set_threshold(10_000, 10, 10)


def _worker(app: str, host: str, port: int, options: dict[str, Any], counters: str) -> None:
    """One worker process: its own socket, one uvicorn server on it, and the rate-limit
    counters that all the workers share (the file `counters`)."""
    ratelimit.use_shared_file(counters)
    # The parent handles Ctrl-C for everyone: a worker stops on the SIGTERM it sends.
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    configure_logging(options["log_format"], options["log_level"], options["access_log"])
    instance = made_and_frozen(app, options["app_dir"])
    sock = _shared_port_socket(host, port)
    sock.listen(2048)
    config = uvicorn.Config(instance, log_config=None, log_level=options["log_level"],
                            access_log=False,  # ours (service.runtime.observability) instead
                            **_limits())
    StoppingServer(config).run(sockets=[sock])


class StoppingServer(uvicorn.Server):
    """uvicorn's server that, on SIGTERM or SIGINT, also gives the process's forward passes
    `PASS_GRACE_S` to end (service.explain.runner.stop_all_passes): a pass with minutes left
    would otherwise hold the drain until uvicorn cancels its request (a 500), and the
    process's exit until the pass is done."""

    def handle_exit(self, sig: int, frame: FrameType | None) -> None:
        from service.explain.runner import stop_all_passes

        stop_all_passes(PASS_GRACE_S)
        super().handle_exit(sig, frame)


def _limits() -> dict[str, Any]:
    """uvicorn's options for the connection limits of the settings (service.runtime.protocol);
    read here, in the worker, from the environment it inherited."""
    from service.runtime.protocol import uvicorn_options
    from service.settings import get_settings

    return {**uvicorn_options(get_settings()), "timeout_graceful_shutdown": DRAIN_S}


def can_reuse_port() -> bool:
    return hasattr(socket, "SO_REUSEPORT") and sys.platform.startswith("linux")


def serve(app: str, host: str, port: int, workers: int = 1, log_format: str = "text",
          log_level: str = "info", access_log: bool = True,
          app_dir: str | Path | None = None, shared_dir: str = "",
          one_socket: bool = False) -> int:
    """Serve the app factory `app` ("module:function") on host:port with `workers` processes
    until SIGTERM or SIGINT; returns the exit status. One worker runs in this process.
    `shared_dir`: where the workers' table of rate-limit counters goes (XRL_RATE_LIMIT_DIR).
    `one_socket`: uvicorn's own workers on one shared socket instead, as where the platform
    lacks SO_REUSEPORT (bench/http_load.py measures the two side by side)."""
    configure_logging(log_format, log_level, access_log)
    one_torch_thread()
    if workers == 1:
        StoppingServer(uvicorn.Config(made_and_frozen(app, str(app_dir) if app_dir else None),
                                      host=host, port=port, log_config=None,
                                      log_level=log_level, access_log=False,
                                      **_limits())).run()
        return 0
    if one_socket or not can_reuse_port():  # uvicorn's workers make the app (nothing frozen)
        uvicorn.run(app, factory=True, host=host, port=port, workers=workers, log_config=None,
                    log_level=log_level, access_log=False,
                    app_dir=str(app_dir) if app_dir else "", **_limits())
        return 0
    if port == 0:
        log.error("several workers need a fixed port (--port): with 0 each would get its own")
        return 2
    # Bind once here first, so that a port in use fails now with a clear error. A socket that
    # is bound but not listening takes no connections from the workers' group.
    try:
        probe = _shared_port_socket(host, port)
    except OSError as e:
        log.error("cannot listen on %s:%d: %s", host, port, e)
        return 1
    ctx = multiprocessing.get_context("spawn")
    options = {"log_format": log_format, "log_level": log_level, "access_log": access_log,
               "app_dir": str(app_dir) if app_dir else None}
    counters = SharedFileStorage.make_file(folder=shared_dir)
    args = (app, host, port, options, counters)
    stopping = False

    def stop(_signum: int, _frame: Any) -> None:
        nonlocal stopping
        stopping = True

    signal.signal(signal.SIGTERM, stop)
    signal.signal(signal.SIGINT, stop)

    def start() -> tuple[BaseProcess, float]:
        p = ctx.Process(target=_worker, args=args)
        p.start()
        log.info("started worker process [%d]", p.pid)
        return p, time.monotonic()

    procs: list[tuple[BaseProcess, float]] = []
    quick_deaths = 0
    status = 0
    try:
        procs.extend(start() for _ in range(workers))
        probe.close()
        while not stopping:
            time.sleep(0.2)
            for i, (p, started) in enumerate(procs):
                if p.is_alive() or stopping:
                    continue
                quick = time.monotonic() - started < QUICK_DEATH_S
                quick_deaths = quick_deaths + 1 if quick else 0
                log.warning("worker process [%d] exited with %s; starting another", p.pid,
                            p.exitcode)
                if quick_deaths >= MAX_QUICK_DEATHS:
                    log.error("workers keep failing to start; stopping")
                    stopping, status = True, 1
                    break
                procs[i] = start()
    finally:
        probe.close()
        for p, _ in procs:
            if p.is_alive() and p.pid is not None:
                os.kill(p.pid, signal.SIGTERM)
        deadline = time.monotonic() + GRACE_S
        for p, _ in procs:
            p.join(max(0.0, deadline - time.monotonic()))
            if p.is_alive():
                log.warning("worker process [%s] did not stop in %.0f s; killing it", p.pid,
                            GRACE_S)
                p.kill()
                p.join()
        os.unlink(counters)
    return status
