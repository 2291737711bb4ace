"""The screenshots of README.md and docs/pages.md, made by a real browser against a real
`xrl serve --demo`.

    .venv/bin/python scripts/screenshots.py [--out docs/screenshots] [--chromium /usr/bin/chromium]

Writes panel.png (the explanation panel), panel-phone.png (the same at phone width),
live.png (the live view after a robot's question) and study-summary.png (a study's owner
summary after a few simulated participants), in Debian's Chromium through Playwright.
"""

from __future__ import annotations

import argparse
import os
import random
import socket
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import httpx

ROOT = Path(__file__).resolve().parents[1]
ARGS = ["--headless", "--no-sandbox", "--disable-gpu", "--disable-background-networking",
        "--disable-component-update", "--disable-sync", "--no-first-run"]
NAV = "navigation-deterministic"


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return int(s.getsockname()[1])


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", type=Path, default=ROOT / "docs" / "screenshots")
    ap.add_argument("--chromium", default="/usr/bin/chromium")
    args = ap.parse_args()
    args.out.mkdir(parents=True, exist_ok=True)
    from playwright.sync_api import sync_playwright

    with tempfile.TemporaryDirectory() as tmp:
        port = free_port()
        env = {**os.environ, "XRL_DATABASE_URL": f"sqlite:///{Path(tmp) / 'xrl.db'}",
               "XRL_API_KEYS": "", "XRL_LIVE_DIR": str(Path(tmp) / "live")}
        proc = subprocess.Popen([sys.executable, "-m", "service.cli", "serve", "--demo",
                                 "--port", str(port)], cwd=ROOT, env=env,
                                stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        base = f"http://127.0.0.1:{port}"
        try:
            deadline = time.monotonic() + 120
            while True:
                try:
                    if httpx.get(base + "/readyz", timeout=1).status_code == 200:
                        break
                except httpx.HTTPError:
                    pass
                if proc.poll() is not None or time.monotonic() > deadline:
                    raise SystemExit("the server did not start")
                time.sleep(0.2)
            simulate_study(base)
            with sync_playwright() as p:
                browser = p.chromium.launch(executable_path=args.chromium, args=ARGS)
                shoot(browser, base, args.out)
                browser.close()
        finally:
            proc.terminate()
            proc.wait(timeout=20)
    for name in sorted(args.out.glob("*.png")):
        print(name.relative_to(ROOT) if name.is_relative_to(ROOT) else name)
    return 0


def simulate_study(base: str) -> None:
    """A study of the demo agent, rated by six simulated participants."""
    rooms = ["room 0", "room 1", "room 2", "room 3", "room 4"]
    r = httpx.put(f"{base}/v1/studies/demo-study", timeout=10, json={
        "agent": NAV, "states": rooms, "design": "random",
        "description": "Probability of success against Q-values (simulated participants)"})
    r.raise_for_status()
    rng = random.Random(0)
    for i in range(6):
        who = f"participant-{i + 1}"
        while True:
            t = httpx.post(f"{base}/v1/studies/demo-study/trials", json={"participant": who},
                           timeout=10)
            if t.status_code == 204:
                break
            words = t.json()["explanation"]
            score = rng.choice([3, 4, 4, 5]) if "probability" in words else rng.choice([1, 2, 3])
            httpx.post(f"{base}/v1/studies/demo-study/trials/{t.json()['trial']}/rating",
                       json={"participant": who, "rating": score}, timeout=10)


def shoot(browser: object, base: str, out: Path) -> None:
    context = browser.new_context(viewport={"width": 1000, "height": 900},  # type: ignore[attr-defined]
                                  device_scale_factor=1)
    page = context.new_page()
    page.goto(f"{base}/agents/{NAV}?state=room%200&chosen=right&method=memory")
    page.wait_for_selector("#method-memory:checked")
    page.screenshot(path=str(out / "panel.png"), full_page=True)
    page.goto(f"{base}/agents/{NAV}/live")
    page.wait_for_selector("#meta")
    httpx.post(f"{base}/explain", json={"agent": NAV, "state": "room 4",
                                        "chosen_action": "right"}, timeout=10)
    page.wait_for_selector("#sentence >> text=although")
    page.screenshot(path=str(out / "live.png"), full_page=True)
    page.goto(f"{base}/study/demo-study?owner")
    page.wait_for_selector("#summary-table")
    page.screenshot(path=str(out / "study-summary.png"), full_page=True)
    context.close()
    phone = browser.new_context(viewport={"width": 390, "height": 844},  # type: ignore[attr-defined]
                                device_scale_factor=1, is_mobile=True)
    page = phone.new_page()
    page.goto(f"{base}/agents/{NAV}?state=room%204&chosen=right")
    page.wait_for_selector("#sentence")
    page.screenshot(path=str(out / "panel-phone.png"), full_page=True)
    phone.close()


if __name__ == "__main__":
    raise SystemExit(main())
