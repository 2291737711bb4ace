"""What the live view's board costs POST /explain: cached answers with and without it.

    .venv/bin/python bench/live.py [--rounds 6] [--repeats 300]

Every /explain answer is handed to `service.live.LiveBoard.record`, which writes the agent's
latest answer to a file at most `live_writes_per_second` times a second (the last of a burst
later, from a timer). The same server answers the same cached question in alternating rounds
with the real board and with a board that records nothing (the same-run baseline), so
machine noise falls on both alike. Printed: the median server time (`Server-Timing`) and
requests a second of each, their ratio, and the files written.
"""

from __future__ import annotations

import argparse
import statistics
import sys
import tempfile
import threading
import time
from pathlib import Path

import httpx
import uvicorn

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from report import Report, add_docs_flag  # noqa: E402

from service import db  # noqa: E402
from service.app import create_app  # noqa: E402
from service.demo import register_navigation  # noqa: E402
from service.live import LiveBoard  # noqa: E402
from service.runtime.serving import tune_collector  # noqa: E402
from service.settings import Settings  # noqa: E402

AGENT = "navigation-stochastic"


class NoBoard(LiveBoard):
    """The baseline: a board that records nothing."""

    def record(self, agent: str, content: bytes) -> None:
        pass


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--rounds", type=int, default=6, help="Rounds of each, alternating.")
    ap.add_argument("--repeats", type=int, default=300, help="Requests per round.")
    add_docs_flag(ap)
    args = ap.parse_args()
    tmp = tempfile.TemporaryDirectory()
    url = f"sqlite:///{Path(tmp.name) / 'bench.db'}"
    db.upgrade(url)
    app = create_app(Settings(database_url=url, live_dir=str(Path(tmp.name) / "live")))
    with app.state.sessions() as s:
        register_navigation(s, AGENT, 0.1)
    tune_collector()
    board, baseline = app.state.live, NoBoard(Path(tmp.name) / "unused")
    with socket_port() as port:
        server = uvicorn.Server(uvicorn.Config(app, host="127.0.0.1", port=port,
                                               log_level="warning", lifespan="on"))
    thread = threading.Thread(target=server.run, daemon=True)
    thread.start()
    while not server.started:
        time.sleep(0.02)
    body = {"agent": AGENT, "state": "room 0", "chosen_action": "right"}
    times: dict[str, list[float]] = {"board": [], "none": []}
    rates: dict[str, list[float]] = {"board": [], "none": []}
    try:
        with httpx.Client(base_url=f"http://127.0.0.1:{port}", timeout=30) as c:
            for _ in range(50):
                c.post("/explain", json=body)  # warm-up; the answer is cached from here
            for _ in range(args.rounds):
                for name, b in (("board", board), ("none", baseline)):
                    app.state.live = b
                    start = time.perf_counter()
                    for _ in range(args.repeats):
                        r = c.post("/explain", json=body)
                        times[name].append(float(r.headers["server-timing"].split("dur=")[1]))
                    rates[name].append(args.repeats / (time.perf_counter() - start))
    finally:
        server.should_exit = True
        thread.join(timeout=10)
        app.state.engine.dispose()
    written = board.writes
    tmp.cleanup()
    med = statistics.median
    report = Report("live", "The live view's cost to `/explain` (`bench/live.py`)",
                    docs=args.docs)
    report.note(f"/explain, cached answer ({AGENT!r}, 'room 0'), {args.rounds} x "
                f"{args.repeats} requests each, alternating, one client")
    report.table("", "server ms (median)", "requests/s (median)")
    for name, words in (("none", "no board (baseline)"), ("board", "live board")):
        report.row(words, f"{med(times[name]):.4f}", f"{med(rates[name]):.0f}")
    report.note(f"ratio board / baseline: server time "
                f"{med(times['board']) / med(times['none']):.3f}, "
                f"throughput {med(rates['board']) / med(rates['none']):.3f}")
    asked = args.rounds * args.repeats + 50
    report.note(f"files written: {written} for {asked} answers given with the board")
    report.save()
    return 0


class socket_port:
    def __enter__(self) -> int:
        import socket

        with socket.socket() as s:
            s.bind(("127.0.0.1", 0))
            return int(s.getsockname()[1])

    def __exit__(self, *exc: object) -> None:
        pass


if __name__ == "__main__":
    raise SystemExit(main())
