"""The pages for people, in a real browser against a real `xrl serve --demo`."""

from __future__ import annotations

import base64
import time
from typing import Any
from urllib.parse import quote

import httpx
import numpy as np
import pytest
from axe_playwright_python.sync_playwright import Axe
from PIL import Image

from xrl_core.explain import format_percent

NAV = "navigation-deterministic"
AXE = Axe()


def no_serious_violations(page: Any) -> None:
    results = AXE.run(page)
    bad = [(v["id"], v["impact"], [n["target"] for n in v["nodes"]][:3])
           for v in results.response["violations"] if v["impact"] in ("serious", "critical")]
    assert not bad, bad


def explain(served: Any, **body: Any) -> dict[str, Any]:
    r = httpx.post(f"{served.url}/explain", json=body, timeout=10)
    assert r.status_code == 200, r.text
    out: dict[str, Any] = r.json()
    return out


def panel(page: Any, timeout: float = 8000) -> dict[str, Any]:
    """What the panel shows: the sentence, the counterfactuals, the bars' values."""
    page.wait_for_selector("#sentence", timeout=timeout)
    return {
        "sentence": page.inner_text("#sentence"),
        "counterfactuals": page.locator("ul.counterfactuals li").all_inner_texts(),
        "bars": dict(zip(page.locator("#bars li").evaluate_all(
            "els => els.map(e => e.dataset.action)"),
            page.locator("#bars .value").all_inner_texts(), strict=True)),
    }


def api_view(answer: dict[str, Any]) -> dict[str, Any]:
    m = answer["method"]
    return {"sentence": answer["explanation"], "counterfactuals": answer["counterfactuals"],
            "bars": {a["action"]: format_percent(a["probabilities"][m]["p"])
                     for a in answer["actions"]}}


def test_the_agents_page_lists_the_demo_agents(served, page):
    page.goto(served.url + "/")
    page.wait_for_selector("ul.agents li")
    names = page.locator("ul.agents h2").all_inner_texts()
    assert names == [NAV, "navigation-stochastic", "sorting"]
    assert "Goal: reaching the table" in page.inner_text("ul.agents")
    assert "production \u2192 version 1" in page.inner_text("ul.agents")
    no_serious_violations(page)


def test_the_panel_shows_the_api_answer_and_switches_method(served, page):
    page.goto(f"{served.url}/agents/{NAV}?state={quote('room 0')}&chosen=right")
    page.wait_for_selector("#method-memory")
    assert panel(page) == api_view(explain(served, agent=NAV, alias="production",
                                           state="room 0", chosen_action="right"))
    assert page.inner_text("#bars li[data-action=right] .evidence").startswith("tried ")
    # The bars are drawn to the answer's numbers (the page's policy allows no inline styles,
    # so they are set through the CSSOM).
    answer = explain(served, agent=NAV, state="room 0", chosen_action="right")
    for a in answer["actions"]:
        track = page.locator(f"#bars li[data-action={a['action']}] .track").bounding_box()
        fill = page.locator(f"#bars li[data-action={a['action']}] .fill").bounding_box()
        assert fill["width"] / track["width"] == pytest.approx(
            a["probabilities"]["introspection"]["p"], abs=0.01)
    no_serious_violations(page)
    before = page.inner_text("#sentence")
    page.check("#method-memory")
    page.wait_for_function("s => document.querySelector('#sentence').textContent !== s", arg=before)
    memory = explain(served, agent=NAV, alias="production", state="room 0", chosen_action="right",
                     methods=["memory", "learning", "introspection"])
    assert memory["method"] == "memory"
    assert panel(page) == api_view(memory)
    # The URL holds the question: the same link gives the same panel.
    assert "method=memory" in page.url
    again = page.context.new_page()
    again.goto(page.url)
    again.wait_for_selector("#method-memory:checked")
    assert panel(again) == api_view(memory)
    # The Q-value style, and a restricted comparison.
    page.check("#style-q_value")
    page.wait_for_function("() => document.querySelector('#sentence').textContent"
                           ".includes('Q-value')")
    q = explain(served, agent=NAV, alias="production", state="room 0", chosen_action="right",
                methods=["memory", "learning", "introspection"], style="q_value")
    assert page.inner_text("#sentence") == q["explanation"]


def test_a_chosen_action_at_zero_is_worded_with_although(served, page):
    page.goto(f"{served.url}/agents/{NAV}?state={quote('room 4')}&chosen=right")
    sentence = panel(page)["sentence"]
    assert sentence.startswith("I chose to move to the right, although it has only a 0% "
                               "probability of reaching the table")
    assert sentence.endswith("; moving to the left has 100%.")


def test_the_image_agents_panel_explains_an_uploaded_png(served, page, tmp_path):
    rng = np.random.default_rng(0)
    png = tmp_path / "camera.png"
    Image.fromarray(rng.integers(0, 255, (64, 64, 3), dtype=np.uint8)).save(png)
    page.goto(f"{served.url}/agents/sorting")
    page.set_input_files("#state", str(png))
    shown = panel(page, timeout=30_000)  # a worker's first image loads the Q-network
    data = "data:image/png;base64," + base64.b64encode(png.read_bytes()).decode()
    assert shown == api_view(explain(served, agent="sorting", alias="production", state=data))
    no_serious_violations(page)


def test_a_sample_picked_on_the_image_agents_panel_is_explained_as_the_api_does(served, page):
    agent = httpx.get(f"{served.url}/v1/agents/sorting", timeout=10).json()
    names = [s["name"] for s in agent["samples"]]
    assert len(names) == 3  # start states of the task, registered by `xrl serve --demo`
    page.goto(f"{served.url}/agents/sorting")
    page.wait_for_selector("#sample")
    assert page.locator("#sample option").all_inner_texts()[1:] == names
    page.select_option("#sample", names[1])
    shown = panel(page, timeout=30_000)  # a worker's first image loads the Q-network
    png = httpx.get(served.url + agent["samples"][1]["href"], timeout=10).content
    data = "data:image/png;base64," + base64.b64encode(png).decode()
    assert shown == api_view(explain(served, agent="sorting", alias="production", state=data))
    assert page.locator("#sample-preview").is_visible()
    no_serious_violations(page)
    # The URL names the sample: the same link gives the same panel.
    assert "sample=" in page.url
    again = page.context.new_page()
    again.goto(page.url)
    assert panel(again, timeout=30_000) == shown
    assert again.input_value("#sample") == names[1]


def test_the_live_view_shows_each_new_explanation(served, page):
    agent = "navigation-stochastic"
    page.goto(f"{served.url}/agents/{agent}/live")
    # A robot asking several times a second: the view ends on the latest question.
    for state in ["room 0", "room 1", "room 2", "room 3", "room 4"] * 2:
        explain(served, agent=agent, state=state)
        time.sleep(0.05)
    last = explain(served, agent=agent, state="room 1", chosen_action="stay")
    # How soon it shows (a target of a second) is no test's to time on a shared machine.
    page.wait_for_function("s => { const e = document.querySelector('#sentence');"
                           " return e && e.textContent === s; }", arg=last["explanation"],
                           timeout=10_000)
    no_serious_violations(page)
    # Survives the service restarting: the page reconnects and shows the next question.
    served.restart()
    nxt = explain(served, agent=agent, state="room 3", chosen_action="left")
    page.wait_for_function("s => document.querySelector('#sentence').textContent === s",
                           arg=nxt["explanation"], timeout=10_000)


def test_a_study_participants_ratings_appear_in_the_export(served, page):
    r = httpx.put(f"{served.url}/v1/studies/browser-study", json={
        "agent": NAV, "states": ["room 0", "room 4"], "design": "fixed",
        "styles": ["q_value", "probability"]}, timeout=10)
    assert r.status_code == 201, r.text
    page.goto(f"{served.url}/study/browser-study")
    no_serious_violations(page)
    page.fill("#participant", "p-17")
    page.click("#join button")
    seen = []
    for rating in (2, 5):
        page.wait_for_selector("#trial #sentence")
        seen.append(page.inner_text("#sentence"))
        text = page.inner_text("#trial").lower()
        assert "style" not in text and "condition" not in text
        page.check(f"#rate-usefulness-{rating}")
        no_serious_violations(page)
        page.click("#rate button[type=submit]")
        page.wait_for_function("s => { const e = document.querySelector('#sentence');"
                               " return !e || e.textContent !== s; }", arg=seen[-1])
    page.wait_for_selector("text=You have answered every question")
    export = httpx.get(f"{served.url}/v1/studies/browser-study/ratings", timeout=10).json()
    assert [(x["participant"], x["style"], x["state"], x["rating"], x["explanation"])
            for x in export["data"]] == [("p-17", "q_value", "room 0", 2, seen[0]),
                                         ("p-17", "probability", "room 4", 5, seen[1])]
    csv = httpx.get(f"{served.url}/v1/studies/browser-study/ratings?format=csv", timeout=10)
    assert csv.headers["content-type"].startswith("text/csv") and "p-17,study" in csv.text
    # The owner's view: the mean per style, its interval, the count.
    page.goto(f"{served.url}/study/browser-study?owner")
    page.wait_for_selector("#summary-table")
    rows = page.locator("#summary-table tbody tr").all_inner_texts()
    assert rows[0].split("\t")[1:] == ["2.00", "-", "1"]
    no_serious_violations(page)


def test_double_clicks_on_the_study_page_send_each_request_once(served, page):
    r = httpx.put(f"{served.url}/v1/studies/double-click", timeout=10,
                  json={"agent": NAV, "states": ["room 0", "room 1"]})
    assert r.status_code == 201, r.text
    sent: list[str] = []
    page.on("request", lambda q: sent.append(q.url.rsplit("/double-click", 1)[1])
            if q.method == "POST" else None)
    page.goto(f"{served.url}/study/double-click")
    page.fill("#participant", "p-double")
    page.dblclick("#join button")
    for rating in (4, 2):
        page.wait_for_selector("#trial #sentence")
        heading = page.inner_text("#trial h2")
        page.check(f"#rate-usefulness-{rating}")
        page.dblclick("#rate button[type=submit]")
        page.wait_for_function("s => document.querySelector('#trial h2').textContent !== s",
                               arg=heading)
    page.wait_for_selector("text=You have answered every question")
    assert [x for x in sent if x == "/session"] == ["/session"] * 3  # two shown, then "done"
    assert len([x for x in sent if x.endswith("/responses")]) == 2
    export = httpx.get(f"{served.url}/v1/studies/double-click/ratings", timeout=10).json()
    assert [(x["state"], x["rating"]) for x in export["data"]] == [("room 0", 4), ("room 1", 2)]


def test_markup_sent_to_the_service_stays_text(served, page):
    evil = '<img src=x onerror="window.__xss=1">'
    script = "<script>window.__xss=2</script>"
    agent = {"name": "xss-bot", "goal": script, "r_t": 1.0, "gamma": 0.9,
             "observation": {"type": "discrete", "n": 2, "labels": [evil, "b"]},
             "actions": [{"id": "a", "phrase": evil}, {"id": "b", "phrase": "do b"}]}
    assert httpx.post(f"{served.url}/v1/agents", json=agent, timeout=10).status_code == 201
    assert httpx.post(f"{served.url}/v1/agents/xss-bot/versions", timeout=10, json={
        "q_table": [[0.5, 0.2], [0.1, 0.3]], "aliases": ["production"]}).status_code == 201
    r = httpx.put(f"{served.url}/v1/studies/xss-study", timeout=10,
                  json={"agent": "xss-bot", "states": [0]})
    assert r.status_code == 201
    trial = httpx.post(f"{served.url}/v1/studies/xss-study/trials", timeout=10,
                       json={"participant": script}).json()
    httpx.post(f"{served.url}/v1/studies/xss-study/trials/{trial['trial']}/rating", timeout=10,
               json={"participant": script, "rating": 3})
    explain(served, agent="xss-bot", state=0)
    for path, ready in [("/", "ul.agents li"), ("/agents/xss-bot", "#sentence"),
                        ("/agents/xss-bot/live", "#sentence"),
                        ("/study/xss-study?owner", "#latest td")]:
        page.goto(served.url + path)
        page.wait_for_selector(ready)
        assert page.evaluate("window.__xss") is None, path
        assert page.locator("script:not([src])").count() == 0, path
        assert page.locator("img").count() == 0, path
    assert script in page.inner_text("#latest")  # shown, as text
    page.goto(served.url + "/agents/xss-bot")
    page.wait_for_selector("#sentence")
    assert evil in page.inner_text("#sentence")


def test_phone_width_and_keyboard(served, browser):
    context = browser.new_context(viewport={"width": 360, "height": 740}, is_mobile=True)
    page = context.new_page()
    page.goto(f"{served.url}/agents/{NAV}")
    page.wait_for_selector("#sentence")
    assert page.evaluate("document.documentElement.scrollWidth") <= 360
    no_serious_violations(page)
    # Keyboard only: pick another room, then rate the explanation.
    before = page.inner_text("#sentence")
    page.focus("#state")
    page.keyboard.press("ArrowDown")
    page.wait_for_function("s => document.querySelector('#sentence').textContent !== s",
                           arg=before)
    page.focus("#rate-r1")
    page.keyboard.press("ArrowRight")
    page.keyboard.press("ArrowRight")
    page.keyboard.press("ArrowRight")
    page.keyboard.press("Enter")
    page.wait_for_selector("text=Thank you: your rating was saved.")
    context.close()


def test_swagger_try_it_out_works_as_it_opens(served, page):
    spec = httpx.get(f"{served.url}/openapi.json", timeout=10).json()
    body = spec["paths"]["/explain"]["post"]["requestBody"]["content"]["application/json"]
    first = next(iter(body["examples"].values()))["value"]
    assert first["agent"] == NAV and first["state"] == "room 0"
    assert explain(served, **first)["explanation"] in spec["info"]["description"]
    page.goto(served.url + "/docs")
    op = page.locator("#operations-explain-explain")
    op.locator(".opblock-summary").click()
    op.locator("button.try-out__btn").click()
    op.locator("button.execute").click()
    status = op.locator(".live-responses-table .response .response-col_status").first
    status.wait_for()
    assert status.inner_text().strip() == "200"
    assert explain(served, **first)["explanation"] in op.locator(
        ".live-responses-table .microlight").first.inner_text()
