"""What a rate-limited request pays for its check, per storage of XRL_RATE_LIMIT_STORAGE.

Each figure is the time of one `Limiter.wait(item, caller, take=True)` (what the RateLimit
middleware awaits per request: `limits`' sliding-window counter, one hit), the best of
`--repeat` runs of `--hits` hits spread over `--callers` callers, in one process:
- `memory://`: `limits`' own storage, this process only (the baseline; one worker alone);
- the default: the table in a file that the workers of one `xrl serve` share
  (service.runtime.ratelimit.SharedFileStorage), behind an flock per hit;
- `redis://`: a Redis on this machine (Debian's redis-server, started here on a free port,
  when it is installed), what a fleet of servers shares.
"ratio" is each storage's time per hit over memory's, measured in the same run.

    .venv/bin/python bench/ratelimit.py
"""

from __future__ import annotations

import argparse
import asyncio
import os
import shutil
import socket
import subprocess
import tempfile
import time

from http_load import free_port
from report import Report, add_docs_flag

from service.runtime.ratelimit import Limiter, SharedFileStorage, make_storage, per_minute_item


def start_redis(folder: str) -> tuple[subprocess.Popen[bytes], str] | None:
    binary = shutil.which("redis-server") or "/usr/bin/redis-server"
    if not os.path.exists(binary):
        return None
    port = free_port()
    proc = subprocess.Popen([binary, "--port", str(port), "--bind", "127.0.0.1", "--save", "",
                             "--appendonly", "no", "--dir", folder],
                            stdout=subprocess.DEVNULL, stderr=subprocess.STDOUT)
    for _ in range(200):
        try:
            socket.create_connection(("127.0.0.1", port), timeout=0.5).close()
            return proc, f"redis://127.0.0.1:{port}/0"
        except OSError:
            time.sleep(0.05)
    proc.kill()
    return None


async def per_hit_us(limiter: Limiter, hits: int, callers: int, repeat: int) -> float:
    item = per_minute_item(1e9)  # never refuses: every hit counts and is allowed
    names = [f"key:{i:032x}" for i in range(callers)]
    best = float("inf")
    for _ in range(repeat):
        start = time.perf_counter()
        for i in range(hits):
            await limiter.wait(item, names[i % callers], take=True)
        best = min(best, (time.perf_counter() - start) / hits)
    return best * 1e6


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--hits", type=int, default=20_000)
    parser.add_argument("--callers", type=int, default=100)
    parser.add_argument("--repeat", type=int, default=5)
    add_docs_flag(parser)
    args = parser.parse_args()
    with tempfile.TemporaryDirectory() as folder:
        table = SharedFileStorage.make_file(folder=folder)
        storages = {"memory://": make_storage("memory://"),
                    "shared file (default)": SharedFileStorage(f"xrl-file://{table}")}
        redis = start_redis(folder)
        if redis:
            storages["redis:// (local)"] = make_storage(redis[1])
        try:
            results = {name: asyncio.run(per_hit_us(Limiter(s), args.hits, args.callers,
                                                    args.repeat))
                       for name, s in storages.items()}
        finally:
            if redis:
                redis[0].terminate()
                redis[0].wait()
    report = Report("ratelimit", "The rate limit's check (`bench/ratelimit.py`)",
                    docs=args.docs)
    report.note(f"rate limit check, {args.hits} hits over {args.callers} callers, best of "
                f"{args.repeat}")
    report.table("storage", "us/hit", "ratio")
    for name, us in results.items():
        report.row(name, f"{us:.1f}", f"{us / results['memory://']:.2f}x")
    if not redis:
        report.note("no redis-server: apt-get install redis-server to measure it")
    report.save()


if __name__ == "__main__":
    main()
