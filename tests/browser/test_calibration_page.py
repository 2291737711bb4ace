"""The agent page's calibration section, in a real browser against a real `xrl serve --demo`:
simulated robots ask /explain with their episode ids and report how the episodes ended; the
page then says, in words, what GET /v1/agents/{name}/calibration says in numbers."""

from __future__ import annotations

import re
from typing import Any

import httpx
import numpy as np
import pytest
from test_pages import NAV, no_serious_violations

from xrl_core.envs.navigation import ACTIONS


def calibration(served: Any, agent: str) -> dict[str, Any]:
    r = httpx.get(f"{served.url}/v1/agents/{agent}/calibration", timeout=10)
    assert r.status_code == 200, r.text
    out: dict[str, Any] = r.json()
    return out


def robots(served: Any, n: int, seed: int = 3, prefix: str = "robot") -> None:
    """`n` robots: each asks about a step of its episode (with its id), some ask and never
    report, then the others report whether the episode reached the table."""
    rng = np.random.default_rng(seed)
    episodes = []
    with httpx.Client(base_url=served.url, timeout=10) as c:
        for k in range(n):
            s, a = int(rng.integers(4)), ACTIONS[int(rng.integers(3))]
            r = c.post("/explain", json={"agent": NAV, "state": s, "chosen_action": a,
                                         "episode_id": f"{prefix}-{k}", "step": 0})
            assert r.status_code == 200, r.text
            if k % 10 != 9:  # one in ten never reports: pending
                episodes.append({"episode_id": f"{prefix}-{k}",
                                 "success": bool(rng.random() < 0.6),
                                 "steps": [{"state": s, "action": a}]})
        r = c.post(f"/v1/agents/{NAV}/episodes", json={"episodes": episodes})
        assert r.status_code == 200, r.text


def shown_percent(text: str) -> list[int]:
    return [int(x) for x in re.findall(r"(\d+)%", text)]


def test_an_agent_without_outcomes_says_so(served, page):
    page.goto(f"{served.url}/agents/navigation-stochastic")
    page.wait_for_selector("#calibration-none")
    assert "No outcomes have been reported for this version yet" in page.inner_text(
        "#calibration-none")
    cal = calibration(served, "navigation-stochastic")
    assert cal["data"] == [] and cal["statements"]["resolved"] == 0
    assert page.locator("#calibration-counts li strong").all_inner_texts() == ["0", "0", "0"]
    no_serious_violations(page)


def test_the_page_says_in_words_what_the_endpoint_says(served, page):
    robots(served, 80)
    cal = calibration(served, NAV)
    assert cal["statements"]["resolved"] == 72 and cal["statements"]["pending"] == 8
    page.goto(f"{served.url}/agents/{NAV}")
    page.wait_for_selector("#calibration-statements img")
    assert page.inner_text("#calibration-version") == f"Version {cal['version']}."
    counts = {li.get_attribute("data-count"): int(li.locator("strong").inner_text())
              for li in page.locator("#calibration-counts li").all()}
    assert counts == {k: cal["statements"][k] for k in ("resolved", "pending", "unresolved")}
    assert page.locator(".calibration-method").count() == len(cal["data"])
    for d in cal["data"]:
        block = page.locator(f".calibration-method[data-source={d['source']}]"
                             f"[data-method={d['method']}]")
        lines = block.locator(".calibration-bins li").all_inner_texts()
        assert len(lines) == len(d["bins"])
        unit = "outcome" if d["source"] == "statements" else "step"
        for line, b in zip(lines, d["bins"], strict=True):
            said, seen = shown_percent(line)
            assert abs(said - 100 * b["mean_p"]) <= 0.5 + 1e-9, (line, b)
            assert abs(seen - 100 * b["observed"]) <= 0.5 + 1e-9, (line, b)
            assert line.endswith(f"over {b['count']} {unit}{'' if b['count'] == 1 else 's'}.")
        if d["source"] == "statements":
            assert lines[0].startswith("When I said about ")
        over = block.locator(".calibration-overall").inner_text()
        assert over.startswith(f"Over {d['n']} ")
        points = round(100 * abs(d["bias"]))
        assert (f"{points} point" in over) or (points == 0 and "matched" in over)
    # The numbers behind the words, in "details": closed until asked for, by keyboard too.
    assert not page.is_visible("#calibration-scores")
    page.focus("#calibration-details summary")
    page.keyboard.press("Enter")
    assert page.is_visible("#calibration-scores")
    for d in cal["data"]:
        row = page.locator(f"#calibration-scores tr[data-source={d['source']}]"
                           f"[data-method={d['method']}]")
        assert int(row.locator(".n").inner_text()) == d["n"]
        for key in ("ece", "brier", "bias"):
            assert float(row.locator(f".{key}").inner_text()) == pytest.approx(d[key], abs=5e-5)
    # The diagrams are the endpoint's PNGs, drawn.
    for source in {d["source"] for d in cal["data"]}:
        width = page.eval_on_selector(f"#calibration-png-{source}", "img => img.naturalWidth")
        assert width == 500
    no_serious_violations(page)
    page.set_viewport_size({"width": 380, "height": 800})  # a phone: the tables scroll
    no_serious_violations(page)
    page.set_viewport_size({"width": 1000, "height": 900})
    # "Read again" reads the endpoint again (more outcomes meanwhile), from the keyboard.
    robots(served, 10, seed=4, prefix="later")
    page.focus("#calibration-refresh")
    page.keyboard.press("Enter")
    resolved = str(calibration(served, NAV)["statements"]["resolved"])
    page.wait_for_function(
        "n => document.querySelector('#calibration-counts li[data-count=resolved] strong')"
        "?.textContent === n", arg=resolved)
