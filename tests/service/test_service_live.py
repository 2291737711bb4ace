"""The real server (`xrl serve --demo` on a free port), driven through the generated SDK."""

import subprocess
import sys
from pathlib import Path

import httpx
import pytest
from service_helpers import free_port

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT / "openapi" / "client"))

from xrl_explain_client import Client  # noqa: E402
from xrl_explain_client.api.agents import create_agent, get_agent, list_agents  # noqa: E402
from xrl_explain_client.api.aliases import resolve_alias, set_alias  # noqa: E402
from xrl_explain_client.api.episodes import list_episodes, report_episodes  # noqa: E402
from xrl_explain_client.api.explain import explain, explain_batch  # noqa: E402
from xrl_explain_client.api.health import readyz  # noqa: E402
from xrl_explain_client.api.versions import add_version  # noqa: E402
from xrl_explain_client.models import (  # noqa: E402
    ActionSpec,
    AgentCreate,
    AliasSet,
    DiscreteObservation,
    EpisodeIn,
    ExplainBatchRequest,
    ExplainRequest,
    HTTPValidationError,
    StepIn,
    VersionCreate,
)

ROBOT = ROOT / "examples" / "robot_client.py"


@pytest.fixture(scope="module")
def sdk(live_server):
    with Client(base_url=live_server, timeout=httpx.Timeout(10.0)) as c:
        yield c


def test_the_demo_answers_at_once(sdk):
    assert readyz.sync(client=sdk).status == "ready"
    names = [a.name for a in list_agents.sync(client=sdk).data]
    assert names == ["navigation-deterministic", "navigation-stochastic", "sorting"]
    out = explain.sync(client=sdk, body=ExplainRequest(agent="navigation-deterministic",
                                                       state="room 0", chosen_action="right"))
    assert out.explanation.startswith("I chose to move to the right because it has a ")
    assert out.explanation.endswith("% probability of reaching the table.")
    assert out.method == "introspection" and len(out.counterfactuals) == 2
    assert out.actions[1].probabilities.memory.evidence > 0


def test_sdk_round_trip(sdk):
    agent = create_agent.sync(client=sdk, body=AgentCreate(
        name="sdk-bot", goal="sorting all the objects",
        actions=[ActionSpec(id="grab", phrase="grab the object"),
                 ActionSpec(id="left", phrase="move to the left")],
        observation=DiscreteObservation(n=2, labels=["table", "shelf"]), r_t=1.0, gamma=0.9))
    assert agent.name == "sdk-bot"
    v = add_version.sync(client=sdk, name="sdk-bot",
                         body=VersionCreate(q_table=[[0.9, 0.5], [0.2, 0.3]]))
    assert v.number == 1
    assert set_alias.sync(client=sdk, name="sdk-bot", alias="production",
                          body=AliasSet(version=1)).version == 1
    assert resolve_alias.sync(client=sdk, name="sdk-bot", alias="production").version == 1
    out = explain.sync(client=sdk, body=ExplainRequest(agent="sdk-bot", state="table"))
    assert out.explanation == ("I chose to grab the object because it has a 97.7% probability "
                               "of sorting all the objects.")
    assert out.counterfactuals == [
        "I did not choose to move to the left because it has only an 84.9% probability of "
        "sorting all the objects, compared to 97.7% for grabbing the object."]
    batch = explain_batch.sync(client=sdk, body=ExplainBatchRequest(agent="sdk-bot",
                                                                    states=[0, 1, "shelf"]))
    assert batch.count == 3 and [r.chosen_action for r in batch.results] == ["grab", "left",
                                                                             "left"]
    bad = explain.sync_detailed(client=sdk, body=ExplainRequest(agent="sdk-bot", state=5))
    assert bad.status_code == 422 and isinstance(bad.parsed, HTTPValidationError)
    assert "state 5 is out of range" in bad.parsed.detail[0].msg
    ep = EpisodeIn(episode_id="sdk-1", success=True, steps=[StepIn(state=0, action="grab")])
    for expected in ("recorded", "already recorded"):
        res = report_episodes.sync(client=sdk, name="sdk-bot", body=ep)
        assert res.data[0].status == expected
    assert list_episodes.sync(client=sdk, name="sdk-bot").count == 1
    assert get_agent.sync_detailed(client=sdk, name="ghost").status_code == 404


def test_robot_client_against_the_live_server(live_server, sdk):
    before = list_episodes.sync(client=sdk, name="navigation-stochastic").count
    r = subprocess.run([sys.executable, str(ROBOT), "--url", live_server, "--episodes", "3"],
                       capture_output=True, text=True, timeout=60, cwd=ROOT)
    assert r.returncode == 0, r.stderr
    assert "[room 0] " in r.stdout and ": I chose to " in r.stdout
    assert "probability of reaching the table" in r.stdout
    assert r.stdout.count(": recorded") == 3 and "could not report" not in r.stdout
    assert list_episodes.sync(client=sdk, name="navigation-stochastic").count == before + 3
    r = subprocess.run([sys.executable, str(ROBOT), "--url", live_server, "--episodes", "1",
                        "--controller", "onboard", "--seed", "3"],
                       capture_output=True, text=True, timeout=60, cwd=ROOT)
    assert r.returncode == 0 and "I chose to " in r.stdout and ": recorded" in r.stdout


def test_robot_client_when_the_service_is_down():
    url = f"http://127.0.0.1:{free_port()}"  # nothing listens there
    r = subprocess.run([sys.executable, str(ROBOT), "--url", url, "--episodes", "2",
                        "--timeout", "0.2", "--retries", "2", "--backoff", "0.01"],
                       capture_output=True, text=True, timeout=60, cwd=ROOT)
    assert r.returncode == 0, r.stderr
    assert "the explanation service is unreachable" in r.stdout
    assert "could not report 2 episode(s) after 2 tries" in r.stdout


def test_robot_retries_reuse_the_episode_id():
    sys.path.insert(0, str(ROOT / "examples"))
    import robot_client

    seen: list[str] = []

    def handler(request: httpx.Request) -> httpx.Response:
        import json

        body = json.loads(request.content)
        seen.extend(e["episode_id"] for e in body["episodes"])
        if len(seen) < 3:
            raise httpx.ConnectError("down", request=request)
        return httpx.Response(200, json={
            "data": [{"episode_id": e["episode_id"], "status": "recorded", "version": 1}
                     for e in body["episodes"]],
            "recorded": len(body["episodes"]), "already_recorded": 0})

    client = Client(base_url="http://robot.test")
    client.set_httpx_client(httpx.Client(base_url="http://robot.test",
                                         transport=httpx.MockTransport(handler)))
    robot = robot_client.Robot(client, "nav", retries=5, backoff_s=0.0)
    ep = robot_client.EpisodeIn(episode_id="ep-42", success=True,
                                steps=[robot_client.StepIn(state=0, action="left")])
    assert robot.report(ep) == ["ep-42: recorded"]
    assert seen == ["ep-42", "ep-42", "ep-42"] and robot.pending == []
