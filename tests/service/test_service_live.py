"""The real server (`xrl serve --demo` on a free port), driven through the generated SDK."""

import sys
from pathlib import Path

import httpx
import pytest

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


def test_sdk_round_trip(sdk, live_server):
    try:
        _round_trip(sdk)
    finally:  # the session's demo server is shared: its agent list stays the demo's
        httpx.delete(f"{live_server}/v1/agents/sdk-bot", timeout=10)


def _round_trip(sdk):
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
