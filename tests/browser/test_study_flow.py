"""One participant of a designed study in Chromium (issue 28): from the link through consent,
the trials, the questionnaire and the debrief; a reload in the middle resumes; axe finds no
violation on any page, at a phone's width; the keyboard alone gets through a trial."""

from __future__ import annotations

from typing import Any

import httpx
from axe_playwright_python.sync_playwright import Axe

NAV = "navigation-deterministic"
AXE = Axe()
STUDY = {
    "agent": NAV, "states": ["room 0", "room 3"], "design": "within", "seed": 3,
    "conditions": [{"name": "none", "style": "none"},
                   {"name": "pcf", "style": "probability", "counterfactuals": True}],
    "items": [{"id": "usefulness", "text": "How useful was this explanation?",
               "low": "not at all", "high": "very"},
              {"id": "go_on", "text": "Would you let the robot go on?", "kind": "choice",
               "options": [{"value": "yes", "label": "Yes", "score": 1},
                           {"value": "no", "label": "No", "score": 0}]}],
    "questionnaire": [{"id": "trust", "text": "I trust the robot.", "min": 1, "max": 7,
                       "low": "disagree", "high": "agree"}],
    "consent": "You will read what a robot says about its actions.\n\nNo name is asked.",
    "debrief": "Thank you. Some trials showed no explanation at all: that was on purpose.",
}


def no_violations(page: Any) -> None:
    """Nothing axe finds, and nothing wider than the phone the page is shown on."""
    assert page.evaluate("document.documentElement.scrollWidth") <= 360
    results = AXE.run(page)
    bad = [(v["id"], v["impact"], [n["target"] for n in v["nodes"]][:3])
           for v in results.response["violations"]]
    assert not bad, bad


def test_a_participant_goes_from_the_link_to_the_debrief(served, page):
    assert httpx.put(f"{served.url}/v1/studies/flow-study", json=STUDY,
                     timeout=10).status_code == 201
    invited = httpx.post(f"{served.url}/v1/studies/flow-study/participants", json={},
                         timeout=10).json()
    page.set_viewport_size({"width": 360, "height": 740})  # a phone
    page.goto(served.url + invited["url"])
    page.wait_for_selector("#agree")
    assert "No name is asked." in page.inner_text("#trial")
    no_violations(page)
    page.click("#agree")
    headings = []
    for n in range(4):
        page.wait_for_selector(f"#stage:has-text('Explanation {n + 1} of 4')")
        headings.append(page.inner_text("#stage"))
        text = page.inner_text("#trial").lower()
        assert "condition" not in text and "style" not in text
        no_violations(page)
        if n == 1:  # a reload in the middle: the same trial again, nothing lost
            shown = page.inner_text("#sentence")
            page.reload()
            page.wait_for_selector(f"#stage:has-text('Explanation {n + 1} of 4')")
            assert page.inner_text("#sentence") == shown
        if n == 2:  # the keyboard alone: arrows pick a value, Enter sends
            page.focus("#rate-usefulness-1")
            page.keyboard.press("ArrowRight")
            page.focus("#rate-go_on-yes")
            page.keyboard.press("Space")
            page.keyboard.press("Enter")
        else:
            page.check(f"#rate-usefulness-{n + 2}")
            page.check("#rate-go_on-no")
            page.click("#rate button[type=submit]")
    page.wait_for_selector("#questionnaire")
    no_violations(page)
    page.check("#questionnaire-trust-6")
    page.click("#questionnaire button[type=submit]")
    page.wait_for_selector("#stage:has-text('Thank you')")
    assert "on purpose" in page.inner_text("#trial")
    no_violations(page)
    page.reload()  # after the end, the debrief again
    page.wait_for_selector("#stage:has-text('Thank you')")

    rows = httpx.get(f"{served.url}/v1/studies/flow-study/export", timeout=10).json()["data"]
    assert len(rows) == 4 * 2 + 1  # one row per response, the reload added none
    mine = {(r["trial"], r["item"]): r["response"] for r in rows}
    assert mine[(1, "usefulness")] == "2" and mine[(3, "usefulness")] == "2"
    assert mine[(3, "go_on")] == "yes" and mine[(None, "trust")] == "6"
    assert {r["participant"] for r in rows} == {invited["participant"]}
    page.goto(f"{served.url}/study/flow-study?owner")
    page.wait_for_selector("#items-table")
    no_violations(page)
