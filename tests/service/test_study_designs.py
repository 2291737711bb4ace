"""User studies as HRI researchers run them (issue 28): 40 simulated participants over HTTP to a
real server with a researcher key, through a two-condition between-subjects study and a
three-condition within-subjects one; the assignment, the export and the summary checked
against SciPy computed independently from the export; withdrawal; what a token cannot do."""

from __future__ import annotations

import csv
import io
import random
from collections import Counter, defaultdict

import httpx
import numpy as np
import pytest
from scipy import stats
from serverkit import ServerProcess

from service.studies import design

NAV = "navigation-deterministic"
KEY = "researcher-key"
OWNER = {"Authorization": f"Bearer {KEY}"}
ITEMS = [
    {"id": "usefulness", "text": "How useful was this explanation?", "low": "not at all",
     "high": "very"},
    {"id": "go_on", "text": "Would you let the robot go on?", "kind": "choice",
     "options": [{"value": "yes", "label": "Yes", "score": 1},
                 {"value": "no", "label": "No", "score": 0}]},
]
QUESTIONNAIRE = [
    {"id": "trust", "text": "I trust the robot.", "min": 1, "max": 7},
    {"id": "wary", "text": "I was wary of the robot.", "min": 1, "max": 7, "reverse": True},
    {"id": "attention", "text": "Choose 2 for this one.", "min": 1, "max": 5, "expected": 2},
]
STATES = ["room 0", "room 3"]
BETWEEN = {"agent": NAV, "states": STATES, "design": "between", "seed": 7,
           "conditions": [{"name": "q", "style": "q_value"},
                          {"name": "p", "style": "probability"}],
           "items": ITEMS, "questionnaire": QUESTIONNAIRE,
           "consent": "You are asked to read what a robot says about its actions.",
           "debrief": "Thank you: the explanations differed in their wording."}
WITHIN = {**BETWEEN, "design": "within", "seed": 11,
          "conditions": [{"name": "none", "style": "none"},
                         {"name": "q", "style": "q_value"},
                         {"name": "pcf", "style": "probability", "counterfactuals": True}]}


@pytest.fixture(scope="module")
def server(tmp_path_factory: pytest.TempPathFactory):
    from dbkit import drop_database, empty_database

    folder = tmp_path_factory.mktemp("studies")
    url = empty_database(folder, migrate=False)
    # Many refused keys in a row here are the point: the limit on them is set out of the way.
    s = ServerProcess(url, folder / "server.log", demo=True, keys=KEY,
                      env={"XRL_AUTH_FAILURES_PER_MINUTE": "100000"})
    try:
        yield s.ready()
    finally:
        s.stop()
        drop_database(url)


def put(base: str, name: str, body: dict, **kw) -> httpx.Response:
    return httpx.put(f"{base}/v1/studies/{name}", json=body, timeout=30, **kw)


def participate(base: str, name: str, token: str, rng: random.Random) -> int:
    """One participant from consent to debrief: the number of responses they sent."""
    who = {"token": token}
    post = lambda path, body: httpx.post(f"{base}/v1/studies/{name}{path}",  # noqa: E731
                                         json={**who, **body}, timeout=30)
    s = post("/session", {})
    assert s.status_code == 200, s.text
    assert s.json()["stage"] == "consent" and s.json()["consent"] == BETWEEN["consent"]
    s = post("/consent", {"agree": True}).json()
    sent = 0
    while s["stage"] == "trial":
        t = s["trial"]
        again = post("/session", {}).json()  # a reload: the same trial, not a new one
        assert again["trial"] == t
        assert "style" not in t and "condition" not in t
        # What a participant sees sways them: an explanation, and the counterfactuals.
        level = float(bool(t["explanation"])) + float(bool(t["counterfactuals"]))
        answers = {"usefulness": max(1, min(5, round(1 + level + rng.gauss(0, 1)))),
                   "go_on": "yes" if rng.random() < 0.3 + 0.2 * level else "no"}
        r = post(f"/trials/{t['trial']}/responses", {"responses": answers})
        assert r.status_code == 204, r.text
        sent += len(answers)
        twice = post(f"/trials/{t['trial']}/responses", {"responses": answers})
        assert twice.status_code == 409  # a double submission records once
        s = post("/session", {}).json()
    assert s["stage"] == "questionnaire", s
    answers = {"trust": rng.randint(1, 7), "wary": rng.randint(1, 7),
               "attention": 2 if rng.random() < 0.9 else 4}
    assert post("/questionnaire", {"responses": answers}).status_code == 204
    sent += len(answers)
    end = post("/session", {}).json()
    assert end["stage"] == "debrief" and end["debrief"] == BETWEEN["debrief"]
    return sent


def invite(base: str, name: str) -> tuple[str, str]:
    r = httpx.post(f"{base}/v1/studies/{name}/participants", json={}, headers=OWNER,
                   timeout=30)
    assert r.status_code == 201, r.text
    return r.json()["participant"], r.json()["token"]


def export(base: str, name: str) -> list[dict]:
    r = httpx.get(f"{base}/v1/studies/{name}/export", params={"format": "csv"},
                  headers=OWNER, timeout=30)
    assert r.status_code == 200, r.text
    return list(csv.DictReader(io.StringIO(r.text)))


def expected_summary(rows: list[dict], conditions: list[str], between: bool) -> dict:
    """Per item: SciPy's numbers from the export alone, as a researcher would compute them."""
    out = {}
    for item in ("usefulness", "go_on", "trust", "wary", "attention"):
        per: dict[str, dict[str, list[float]]] = defaultdict(lambda: defaultdict(list))
        questionnaire = item in ("trust", "wary", "attention")
        for r in rows:
            if r["item"] == item:
                per[r["condition"] if (between or not questionnaire) else ""][
                    r["participant"]].append(float(r["score"]))
        names = conditions if (between or not questionnaire) else [""]
        means = {c: {p: float(np.mean(v)) for p, v in per[c].items()} for c in names}
        described = []
        for c in names:
            v = np.array(list(means[c].values()))
            low, high = stats.t.interval(0.95, len(v) - 1, loc=v.mean(), scale=stats.sem(v))
            described.append({"condition": c or "all", "n": len(v), "mean": v.mean(),
                              "median": float(np.median(v)), "low": low, "high": high})
        test = None
        if len(names) > 1 and between:
            a, b = (list(means[c].values()) for c in names)
            u = stats.mannwhitneyu(a, b, alternative="two-sided")
            test = {"name": "mann-whitney-u", "statistic": u.statistic, "p": u.pvalue,
                    "effect_size": 2 * u.statistic / (len(a) * len(b)) - 1}
        elif len(names) > 1:
            ps = sorted(set.intersection(*(set(means[c]) for c in names)))
            f = stats.friedmanchisquare(*([means[c][p] for p in ps] for c in names))
            test = {"name": "friedman", "statistic": f.statistic, "p": f.pvalue,
                    "effect_size": f.statistic / (len(ps) * (len(names) - 1))}
        out[item] = {"conditions": described, "test": test}
    return out


def assert_summary_matches(summary: dict, rows: list[dict], conditions: list[str],
                           between: bool) -> None:
    want = expected_summary(rows, conditions, between)
    assert summary["count"] == len(rows)
    assert summary["participants"] == len({r["participant"] for r in rows})
    got = {i["item"]: i for i in summary["items"]}
    assert set(got) == set(want)
    for item, w in want.items():
        for g, e in zip(got[item]["conditions"], w["conditions"], strict=True):
            assert g["condition"] == e["condition"] and g["n"] == e["n"], (item, g, e)
            for k in ("mean", "median", "low", "high"):
                assert g[k] == pytest.approx(e[k], rel=1e-9, abs=1e-12), (item, k, g, e)
        if w["test"] is None:
            assert got[item]["test"] is None, got[item]
            continue
        g = got[item]["test"]
        assert g["name"] == w["test"]["name"], (item, g)
        for k in ("statistic", "p", "effect_size"):
            assert g[k] == pytest.approx(float(w["test"][k]), rel=1e-9, abs=1e-12), (item, k)


def test_forty_participants_through_a_between_and_a_within_study(server):
    base = server
    assert put(base, "between-1", BETWEEN).status_code == 401  # a researcher key is needed
    assert put(base, "between-1", BETWEEN, headers=OWNER).status_code == 201
    assert put(base, "within-1", WITHIN, headers=OWNER).status_code == 201
    rng = random.Random(28)
    runs = {"between-1": (16, ["q", "p"], True), "within-1": (24, ["none", "q", "pcf"], False)}
    codes: dict[str, list[str]] = {}
    for name, (n, conditions, between) in runs.items():
        sent = 0
        codes[name] = []
        for _ in range(n):
            code, token = invite(base, name)
            codes[name].append(code)
            sent += participate(base, name, token, rng)
        rows = export(base, name)
        # One row per response: as many as were sent, none twice.
        assert len(rows) == sent
        assert len({(r["participant"], r["trial"], r["item"]) for r in rows}) == len(rows)
        orders = Counter(next(r["order"] for r in rows if r["participant"] == c)
                         for c in codes[name])
        expected = {">".join(o) for o in design.orders("between" if between else "within",
                                                      conditions)}
        # Balanced: every condition (between) or Latin-square order (within) equally often.
        assert set(orders) == expected and set(orders.values()) == {n // len(expected)}, orders
        if not between:
            assert len(expected) == 6  # an odd number of conditions: the square and its mirror
        trial_rows = [r for r in rows if r["trial"]]
        assert {r["condition"] for r in trial_rows} == set(conditions)
        summary = httpx.get(f"{base}/v1/studies/{name}/summary", headers=OWNER,
                            timeout=30).json()
        assert_summary_matches(summary, rows, conditions, between)
        failed = {r["participant"] for r in rows if r["item"] == "attention"
                  and r["response"] != "2"}
        assert summary["attention_failed"] == sorted(failed)

    # Withdrawal: the participant's rows leave the export and the summary.
    gone = codes["between-1"][3]
    r = httpx.delete(f"{base}/v1/studies/between-1/participants/{gone}", headers=OWNER,
                     timeout=30)
    assert r.status_code == 200 and r.json()["responses"] > 0, r.text
    rows = export(base, "between-1")
    assert rows and gone not in {r["participant"] for r in rows}
    summary = httpx.get(f"{base}/v1/studies/between-1/summary", headers=OWNER, timeout=30)
    assert_summary_matches(summary.json(), rows, ["q", "p"], True)
    assert summary.json()["participants"] == 15


def test_participant_tokens_cannot_create_export_or_withdraw(server):
    base = server
    assert put(base, "tokens-1", BETWEEN, headers=OWNER).status_code == 201
    code, token = invite(base, "tokens-1")
    as_token = {"Authorization": f"Bearer {token}"}
    assert httpx.post(f"{base}/v1/studies/tokens-1/consent", json={"token": token, "agree": True},
                      timeout=30).status_code == 200
    for method, path, body in [
        ("PUT", "/v1/studies/tokens-2", BETWEEN),
        ("PUT", "/v1/studies/tokens-1", {**BETWEEN, "debrief": "changed"}),
        ("GET", "/v1/studies/tokens-1/export", None),
        ("GET", "/v1/studies/tokens-1/export?format=csv", None),
        ("GET", "/v1/studies/tokens-1/summary", None),
        ("GET", "/v1/studies/tokens-1/codebook", None),
        ("GET", "/v1/studies/tokens-1", None),
        ("POST", "/v1/studies/tokens-1/participants", {}),
        ("DELETE", f"/v1/studies/tokens-1/participants/{code}", None),
    ]:
        for headers in ({}, as_token):
            r = httpx.request(method, base + path, json=body, headers=headers, timeout=30)
            assert r.status_code == 401, (method, path, headers, r.text)
    # Nor can a token name another participant: naming one needs the researcher's key.
    r = httpx.post(f"{base}/v1/studies/tokens-1/session", json={"participant": code},
                   timeout=30)
    assert r.status_code == 401
    # Started, the study is locked: its definition cannot change, even with the key.
    r = put(base, "tokens-1", {**BETWEEN, "debrief": "changed"}, headers=OWNER)
    assert r.status_code == 409 and "locked" in r.json()["detail"]
    book = httpx.get(f"{base}/v1/studies/tokens-1/codebook", headers=OWNER, timeout=30).json()
    assert list(book["columns"])[:3] == ["study", "version", "participant"]
    assert [i["id"] for i in book["questionnaire"]] == ["trust", "wary", "attention"]


def test_an_unlocked_study_changes_one_version_on(server):
    base = server
    assert put(base, "draft-1", BETWEEN, headers=OWNER).status_code == 201
    assert put(base, "draft-1", BETWEEN, headers=OWNER).status_code == 409  # the same again
    r = put(base, "draft-1", {**BETWEEN, "debrief": "Thanks."}, headers=OWNER)
    assert r.status_code == 200 and r.json()["version"] == 2 and not r.json()["locked"]
    r = httpx.post(f"{base}/v1/studies/draft-1/lock", headers=OWNER, timeout=30)
    assert r.json()["locked"]
    assert put(base, "draft-1", BETWEEN, headers=OWNER).status_code == 409


def test_the_balanced_latin_square():
    for n in range(1, 7):
        rows = design.balanced_latin_square(n)
        assert len(rows) == (n if n % 2 == 0 else 2 * n)
        for pos in range(n):  # each condition at each position equally often
            assert len(set(Counter(r[pos] for r in rows).values())) == 1
        follows = Counter((r[i], r[i + 1]) for r in rows for i in range(n - 1))
        if n > 1:  # each ordered pair adjacent equally often: carry-over balanced
            assert len(follows) == n * (n - 1) and len(set(follows.values())) == 1
    # Block randomisation: any complete block of slots holds each condition once.
    for seed in range(5):
        got = [design.sequence("between", ["a", "b", "c"], seed, s)[0] for s in range(30)]
        assert all(sorted(got[i:i + 3]) == ["a", "b", "c"] for i in range(0, 30, 3))


def test_items_are_checked(server):
    base = server
    bad = {**BETWEEN, "items": [{"id": "x", "text": "?", "kind": "choice", "options": []}]}
    r = put(base, "bad-1", bad, headers=OWNER)
    assert r.status_code == 422 and "two options" in r.text
    r = put(base, "bad-1", {**BETWEEN, "conditions": BETWEEN["conditions"][:1]}, headers=OWNER)
    assert r.status_code == 422 and "two conditions" in r.text
    assert put(base, "items-1", BETWEEN, headers=OWNER).status_code == 201
    _, token = invite(base, "items-1")
    s = httpx.post(f"{base}/v1/studies/items-1/consent", json={"token": token, "agree": True},
                   timeout=30).json()
    trial = s["trial"]["trial"]
    for answers, field in [({"usefulness": 9, "go_on": "yes"}, "usefulness"),
                           ({"usefulness": 3, "go_on": "maybe"}, "go_on"),
                           ({"usefulness": 3}, "go_on"),
                           ({"usefulness": 3, "go_on": "yes", "extra": 1}, "extra")]:
        r = httpx.post(f"{base}/v1/studies/items-1/trials/{trial}/responses",
                       json={"token": token, "responses": answers}, timeout=30)
        assert r.status_code == 422 and r.json()["detail"][0]["loc"][-1] == field, r.text
    r = httpx.post(f"{base}/v1/studies/items-1/questionnaire",
                   json={"token": token, "responses": {"trust": 1, "wary": 1, "attention": 2}},
                   timeout=30)
    assert r.status_code == 409 and "after the last trial" in r.text
