"""The README's first request gives the answer the README shows: its curl body, asked of the
demo agent as `xrl serve --demo` registers it, answers with the README's sentences word for
word (and the room-4 and Q-value sentences it quotes)."""

from __future__ import annotations

import json
import re
from pathlib import Path

from dbkit import empty_database
from fastapi.testclient import TestClient

from service.app import create_app
from service.demo import DEMO_AGENTS, register_navigation
from service.settings import Settings

README = (Path(__file__).resolve().parents[2] / "README.md").read_text()


def test_the_first_request_answers_as_the_readme_shows(tmp_path):
    body = json.loads(re.search(r"curl -s -X POST http://127\.0\.0\.1:8000/explain .*?-d '(.*?)'",
                                README, flags=re.S).group(1))
    shown = re.search(r'```text\n"explanation": (".*?")\n"counterfactuals": (\[.*?\])\n```',
                      README, flags=re.S)
    assert shown is not None
    app = create_app(Settings(database_url=empty_database(tmp_path)))
    with app.state.sessions() as session:
        register_navigation(session, body["agent"], DEMO_AGENTS[body["agent"]])
    with TestClient(app) as client:
        answer = client.post("/explain", json=body).json()
        assert answer["explanation"] == json.loads(shown.group(1))
        assert answer["counterfactuals"] == json.loads(shown.group(2))
        room4 = client.post("/explain", json={**body, "state": "room 4",
                                              "chosen_action": "left"}).json()
        assert room4["counterfactuals"][0] in README.replace("\n", " ")
        q_value = client.post("/explain", json={**body, "style": "q_value"}).json()
        assert f'("{q_value["explanation"]}")' in README.replace("\n", " ")
    app.state.engine.dispose()
