"""The study page for an invited participant (issue 24, M3): `/study/{study}?token=...` asks
for and rates the trials with the token, no id to type, each explanation once."""

from __future__ import annotations

import httpx

NAV = "navigation-deterministic"


def test_an_invited_participant_rates_with_the_token_in_the_url(served, page):
    r = httpx.put(f"{served.url}/v1/studies/token-study", json={
        "agent": NAV, "states": ["room 0", "room 1"], "design": "fixed",
        "styles": ["probability"]}, timeout=10)
    assert r.status_code == 201, r.text
    invited = httpx.post(f"{served.url}/v1/studies/token-study/participants",
                         json={"participant": "invited-7"}, timeout=10)
    assert invited.status_code == 201, invited.text
    sent: list[dict] = []
    page.on("request", lambda req: sent.append(req.post_data_json or {})
            if req.method == "POST" and "/v1/studies/" in req.url else None)
    page.goto(f"{served.url}{invited.json()['url']}")
    seen = []
    for rating in (3, 4):
        page.wait_for_selector("#trial #sentence")
        assert page.is_hidden("#join")  # no id to type: the token names the participant
        seen.append(page.inner_text("#sentence"))
        page.check(f"#rate-usefulness-{rating}")
        page.click("#rate button[type=submit]")
        page.wait_for_function("s => { const e = document.querySelector('#sentence');"
                               " return !e || e.textContent !== s; }", arg=seen[-1])
    page.wait_for_selector("text=You have answered every question")
    assert sent and all(b.get("token") == invited.json()["token"] and "participant" not in b
                        for b in sent), sent
    export = httpx.get(f"{served.url}/v1/studies/token-study/ratings", timeout=10).json()
    assert [(x["participant"], x["state"], x["rating"]) for x in export["data"]] == [
        ("invited-7", "room 0", 3), ("invited-7", "room 1", 4)]
