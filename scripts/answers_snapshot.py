"""Every demo agent asked a broad set of questions through a real app; the answers saved.

    python scripts/answers_snapshot.py save /tmp/answers-before
    python scripts/answers_snapshot.py save /tmp/answers-after
    python scripts/answers_snapshot.py compare /tmp/answers-before /tmp/answers-after

`save` asks /explain (per state, style, methods, chosen action and actions compared),
/explain/batch over the same states and options, with an `episode_id` (the statements then
recorded), a study's trials and the live view, on a fresh SQLite file, and writes each
response's bytes as `NNNNN.body` beside its request (`NNNNN.request.json`). `compare` reports
each answer whose bytes differ, and whether its parsed JSON differs too (and where).
"""

from __future__ import annotations

import argparse
import itertools
import json
import sys
import tempfile
from pathlib import Path
from typing import Any

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from fastapi.testclient import TestClient  # noqa: E402
from sqlalchemy import text  # noqa: E402

from service import db  # noqa: E402
from service.app import create_app  # noqa: E402
from service.demo import (  # noqa: E402
    DEMO_AGENTS,
    register_navigation,
    register_sorting,
    sorting_samples,
)
from service.settings import Settings  # noqa: E402

NAV_ACTIONS = ["left", "right", "stay"]
SORT_ACTIONS = ["grab", "drop", "right", "left"]


def _options(actions: list[str], methods: list[list[str] | None]) -> list[dict[str, Any]]:
    """Every combination of style, methods, chosen action and actions compared."""
    out = []
    compared: list[list[str] | None] = [None, actions[:2], actions[-2:]]
    for style, m, chosen, acts in itertools.product(
            ("probability", "q_value"), methods, [None, *actions], compared):
        o: dict[str, Any] = {"style": style}
        if m is not None:
            o["methods"] = m
        if chosen is not None:
            o["chosen_action"] = chosen
        if acts is not None:
            o["actions"] = acts
        out.append(o)
    return out


TAB_METHODS: list[list[str] | None] = [
    None, ["memory"], ["learning"], ["introspection"], ["introspection", "memory", "learning"]]


def _hedged_agent(client: TestClient) -> None:
    """A tabular agent whose introspection is badly calibrated and hedged (hedge_ece), with
    memory counts from its episodes (some states never tried: thin-evidence hedges too)."""
    body = {"name": "hedged", "goal": "reaching the goal", "r_t": 1.0, "gamma": 0.9,
            "actions": [{"id": a, "phrase": p} for a, p in
                        (("left", "move to the left"), ("right", "move to the right"),
                         ("stay", "stay here"))],
            "observation": {"type": "discrete", "n": 4, "labels": ["a", "b", "c", "d"],
                            "goal_states": ["d"]},
            "default_method": "best_calibrated", "hedge_ece": 0.2, "calibration_min_n": 20}
    assert client.post("/v1/agents", json=body).status_code == 201, body
    q = 10 ** ((0.8 - 1) / 0.5)
    version = {"q_table": [[q, q * 0.9, q * 0.5], [q * 0.2, q, q], [0.01, 0.02, 0.0],
                           [0.0, 0.0, 0.0]],
               "p_table": [[0.3, 0.2, 0.1], [0.3, 0.3, 0.3], [0.5, 0.0, 1.0], [0, 0, 0]]}
    r = client.post("/v1/agents/hedged/versions", json=version)
    assert r.status_code == 201, r.text
    for k in range(40):
        r = client.post("/explain", json={"agent": "hedged", "state": 0,
                                          "chosen_action": "right", "episode_id": f"w{k}"})
        assert r.status_code == 200, r.text
    r = client.post("/v1/agents/hedged/episodes", json={"episodes": [
        {"episode_id": f"w{k}", "success": k % 10 < 3,
         "steps": [{"state": 0, "action": "right"}] + ([{"state": 1, "action": "left"}]
                                                        if k % 7 == 0 else [])}
        for k in range(40)]})
    assert r.status_code == 200, r.text


def questions(client: TestClient) -> list[tuple[str, str, dict[str, Any] | None]]:
    """(method, path, body) of every question asked."""
    asked: list[tuple[str, str, dict[str, Any] | None]] = []
    rng = np.random.default_rng(0)
    for agent in [*DEMO_AGENTS, "hedged"]:
        n = 7 if agent != "hedged" else 4
        labels = ([f"room {i}" for i in range(6)] + ["outside"] if agent != "hedged"
                  else ["a", "b", "c", "d"])
        states: list[Any] = [*range(n), labels[0], labels[-1]]
        for o in _options(NAV_ACTIONS, TAB_METHODS):
            for s in states:
                asked.append(("POST", "/explain", {"agent": agent, "state": s, **o}))
            b = {k: v for k, v in o.items() if k != "chosen_action"}
            if "chosen_action" in o:
                b["chosen_actions"] = [o["chosen_action"]] * (len(states) * 2)
            asked.append(("POST", "/explain/batch",
                          {"agent": agent, "states": states * 2, **b}))
            asked.append(("POST", "/explain/batch",
                          {"agent": agent, "states": [states[1]],
                           **({**b, "chosen_actions": b["chosen_actions"][:1]}
                              if "chosen_actions" in b else b)}))
    images: list[Any] = [s.image for s in sorting_samples()][:3]
    images += [rng.integers(0, 256, size=(64, 64, 3)).tolist() for _ in range(2)]
    for o in _options(SORT_ACTIONS, [None, ["introspection"]]):
        for s in images[:2] + images[3:4]:
            asked.append(("POST", "/explain", {"agent": "sorting", "state": s, **o}))
        b = {k: v for k, v in o.items() if k != "chosen_action"}
        if "chosen_action" in o:
            b["chosen_actions"] = [o["chosen_action"]] * len(images)
        asked.append(("POST", "/explain/batch", {"agent": "sorting", "states": images, **b}))
    return asked


def save(folder: Path) -> None:
    folder.mkdir(parents=True, exist_ok=True)
    with tempfile.TemporaryDirectory() as tmp:
        url = f"sqlite:///{tmp}/xrl.db"
        db.upgrade(url)
        app = create_app(Settings(database_url=url, live_dir=f"{tmp}/live",
                                  max_body_bytes=20_000_000))
        with TestClient(app) as client:
            with app.state.sessions() as session:
                from xrl_core.experiments.navigation import train_navigation

                for name, sigma in DEMO_AGENTS.items():
                    register_navigation(session, name, sigma,
                                        tables=train_navigation(sigma, 300, 0))
                register_sorting(session)
            _hedged_agent(client)
            # Episodes for the stochastic agent: its answers carry a calibration.
            r = client.post("/v1/agents/navigation-stochastic/episodes", json={"episodes": [
                {"episode_id": f"n{k}", "success": k % 3 != 0,
                 "steps": [{"state": 0, "action": "right"}, {"state": 2, "action": "left"},
                           {"state": 1, "action": "right"}]} for k in range(30)]})
            assert r.status_code == 200, r.text
            n = 0

            def keep(request: dict[str, Any], body: bytes) -> None:
                nonlocal n
                (folder / f"{n:05d}.request.json").write_text(json.dumps(request))
                (folder / f"{n:05d}.body").write_bytes(body)
                n += 1

            for method, path, body in questions(client):
                r = client.request(method, path, json=body)
                assert r.status_code == 200, (path, body, r.text[:500])
                keep({"method": method, "path": path, "body": _short(body)}, r.content)
            # Statements: a single question and a batch with an episode_id, as recorded.
            for agent in DEMO_AGENTS:
                r = client.post("/explain", json={"agent": agent, "state": "room 2",
                                                  "episode_id": "s1", "step": 0})
                keep({"path": "/explain", "body": {"agent": agent, "episode_id": "s1"}},
                     r.content)
                r = client.post("/explain/batch", json={
                    "agent": agent, "states": [0, 1, 2, 3, 4, 5, 6], "episode_id": "s2",
                    "methods": ["learning", "memory"]})
                keep({"path": "/explain/batch", "body": {"agent": agent, "episode_id": "s2"}},
                     r.content)
            with app.state.sessions() as session:
                rows = session.execute(text(
                    "SELECT agent_id, version_id, episode_id, step, method, chosen, "
                    "probabilities, p_memory, p_learning, p_introspection FROM statements "
                    "ORDER BY agent_id, episode_id, step")).all()
            keep({"path": "statements"}, json.dumps(
                [[*r[:6], json.loads(r[6]) if isinstance(r[6], str) else r[6], *r[7:]]
                 for r in rows]).encode())
            # The live view: after a single question, then after a batch (its last state).
            for agent in DEMO_AGENTS:
                for path, body in (("/explain", {"agent": agent, "state": "room 3"}),
                                   ("/explain/batch", {"agent": agent, "states": [0, 5, 4]})):
                    assert client.post(path, json=body).status_code == 200
                    app.state.live.flush()
                    live = client.get(f"/v1/agents/{agent}/live")
                    assert live.status_code == 200, live.text
                    doc = live.json()
                    keep({"path": f"live after {path}", "body": body},
                         json.dumps(doc["answer"]).encode())
            # A study's trials, every style in turn.
            for agent in DEMO_AGENTS:
                study = f"study-{agent}"
                r = client.put(f"/v1/studies/{study}", json={
                    "agent": agent, "states": ["room 0", 1, "room 2", 3, "room 4", 5],
                    "design": "fixed"})
                assert r.status_code == 201, r.text
                while True:
                    r = client.post(f"/v1/studies/{study}/trials", json={"participant": "p"})
                    if r.status_code == 204:
                        break
                    assert r.status_code == 200, r.text
                    keep({"path": "trial", "body": {"study": study}}, r.content)
                    trial = r.json()["trial"]
                    assert client.post(f"/v1/studies/{study}/trials/{trial}/rating",
                                       json={"participant": "p", "rating": 3}
                                       ).status_code == 204
    print(f"{n} answers saved in {folder}")


def _short(body: dict[str, Any] | None) -> Any:
    """The request as saved: images shortened (they are the same in both runs)."""
    if body is None:
        return None
    out = dict(body)
    for k in ("state", "states"):
        v = out.get(k)
        if isinstance(v, list) and v and not isinstance(v[0], int | str):
            out[k] = f"<{len(v)} arrays>"
        elif isinstance(v, str) and len(v) > 100:
            out[k] = f"<png {hash(v) & 0xffff:x}>"
        elif isinstance(v, list):
            out[k] = [f"<png {hash(x) & 0xffff:x}>" if isinstance(x, str) and len(x) > 100
                      else x if isinstance(x, int | str) else "<array>" for x in v]
    return out


def _where(a: Any, b: Any, path: str = "") -> str | None:
    """The first place where two parsed answers differ."""
    if type(a) is not type(b):
        return f"{path}: {a!r:.80} != {b!r:.80}"
    if isinstance(a, dict):
        if list(a) != list(b):
            if set(a) == set(b):
                return None if all(_where(a[k], b[k]) is None for k in a) else \
                    next(w for k in a if (w := _where(a[k], b[k], f"{path}.{k}")))
            return f"{path}: keys {sorted(set(a) ^ set(b))}"
        return next((w for k in a if (w := _where(a[k], b[k], f"{path}.{k}"))), None)
    if isinstance(a, list):
        if len(a) != len(b):
            return f"{path}: {len(a)} items != {len(b)}"
        return next((w for i, (x, y) in enumerate(zip(a, b, strict=True))
                     if (w := _where(x, y, f"{path}[{i}]"))), None)
    return None if a == b else f"{path}: {a!r:.120} != {b!r:.120}"


def compare(before: Path, after: Path) -> None:
    names = sorted(p.name for p in before.glob("*.body"))
    same_bytes = same_json = 0
    kinds: dict[str, int] = {}
    for name in names:
        a, b = (before / name).read_bytes(), (after / name).read_bytes()
        req = (before / name.replace(".body", ".request.json")).read_text()
        if a == b:
            same_bytes += 1
            continue
        ja, jb = json.loads(a), json.loads(b)
        # A key missing on one side and null on the other is the same to a client's parser;
        # listed apart (the model's serialisation writes every field).
        where = _where(_no_nulls(ja), _no_nulls(jb))
        if where is None:
            same_json += 1
            kind = "same JSON" if ja == jb else "same JSON but null fields written/omitted"
            kinds[kind] = kinds.get(kind, 0) + 1
            continue
        print(f"{name} {req[:200]}\n  {where}")
    print(f"{len(names)} answers: {same_bytes} the same bytes, {same_json} the same content "
          f"in other bytes {kinds}, {len(names) - same_bytes - same_json} different")


def _no_nulls(x: Any, within: str = "") -> Any:
    """The answer without the fields the model writes as null where the answer has none (its
    calibration; the methods not reported)."""
    if isinstance(x, dict):
        return {k: _no_nulls(v, k) for k, v in x.items()
                if v is not None or (k != "calibration" and within != "probabilities")}
    if isinstance(x, list):
        return [_no_nulls(v) for v in x]
    return x


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    sub = p.add_subparsers(dest="command", required=True)
    s = sub.add_parser("save")
    s.add_argument("folder", type=Path)
    c = sub.add_parser("compare")
    c.add_argument("before", type=Path)
    c.add_argument("after", type=Path)
    args = p.parse_args()
    if args.command == "save":
        save(args.folder)
    else:
        compare(args.before, args.after)


if __name__ == "__main__":
    main()
