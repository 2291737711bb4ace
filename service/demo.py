"""The demo agents: the reproduction's navigation agents, trained and registered on demand."""

from __future__ import annotations

import base64
import json
from pathlib import Path
from typing import Any

from sqlalchemy import select
from sqlalchemy.orm import Session

import xrl_core
from service.models import Agent, Sample
from service.registry import crud, samples
from service.schemas import (
    ActionSpec,
    AgentCreate,
    BoxObservation,
    DiscreteObservation,
    SampleCreate,
    VersionCreate,
)
from service.settings import SampleLimits

NAVIGATION_PHRASES = {"left": "move to the left", "right": "move to the right",
                      "stay": "stay in the same room"}
DEMO_AGENTS = {"navigation-deterministic": 0.0, "navigation-stochastic": 0.1}


def navigation_agent(name: str, sigma: float) -> AgentCreate:
    from xrl_core.agents.sarsa import SarsaConfig
    from xrl_core.envs.navigation import ACTIONS, GOAL, OUTSIDE, STATE_LABELS

    cfg = SarsaConfig()
    kind = "deterministic" if sigma == 0 else f"stochastic (sigma = {sigma})"
    return AgentCreate(
        name=name,
        description=f"SARSA robot in the paper's six-room navigation task, {kind} transitions.",
        goal="reaching the table",
        actions=[ActionSpec(id=a, phrase=NAVIGATION_PHRASES[a]) for a in ACTIONS],
        observation=DiscreteObservation(n=len(STATE_LABELS), labels=list(STATE_LABELS),
                                        goal_states=[STATE_LABELS[GOAL]],
                                        failure_states=[STATE_LABELS[OUTSIDE]]),
        r_t=1.0, sigma=sigma, gamma=cfg.gamma, temperature=cfg.tau,
    )


def register_navigation(session: Session, name: str, sigma: float, episodes: int = 300,
                        seed: int = 0, tables: dict[str, Any] | None = None) -> int:
    """Create the agent if absent, add a trained version, point `production` at it."""
    from xrl_core.experiments.navigation import train_navigation

    if session.scalar(select(Agent.id).where(Agent.name == name)) is None:
        crud.create_agent(session, navigation_agent(name, sigma))
    t = tables if tables is not None else train_navigation(sigma, episodes, seed)
    version = crud.add_tabular_version(session, name, VersionCreate(
        description=f"SARSA, {episodes} episodes, seed {seed}",
        q_table=t["q_table"].tolist(), p_table=t["p_table"].tolist(),
        t_total=t["t_total"].tolist(), t_success=t["t_success"].tolist(),
        aliases=["production"],
    ))
    return version.number


SORTING_DEMO = "sorting"
SORTING_FILES = Path(xrl_core.__file__).parent / "demo" / "sorting" / "agent_00"
"""A small DQN agent of the sorting task made by our own `xrl train sorting` (docs/sorting.md),
with `model.onnx` beside its weights: the network as `xrl convert dqn` exports it, which the
demo registers, so serving it needs no torch (tests/service/test_onnx_serving.py checks that
the two give the same Q-values)."""


def sorting_samples(folder: Path = SORTING_FILES / "samples") -> list[SampleCreate]:
    """Start states of the task as the camera sees them (made by scripts/sorting_samples.py)."""
    if not (folder / "samples.json").exists():
        return []
    return [SampleCreate(name=s["name"], image=base64.b64encode(
                (folder / s["file"]).read_bytes()).decode())
            for s in json.loads((folder / "samples.json").read_text())]


def sorting_agent(name: str = SORTING_DEMO) -> AgentCreate:
    """The sorting task's words: the paper's four actions and its goal (section 5.3), and a
    few of its start states as sample observations."""
    from xrl_core.envs.sorting_actions import ACTIONS

    ids = {"grab": "grab", "drop": "drop", "move right": "right", "move left": "left"}
    phrases = {"grab": ("grab an object", "grabbing an object"),
               "drop": ("drop the object", "dropping the object"),
               "move right": ("move right", "moving right"),
               "move left": ("move left", "moving left")}
    return AgentCreate(
        name=name,
        description="DQN from 64x64 camera images in the MuJoCo object-sorting task.",
        goal="sorting all the objects successfully",
        actions=[ActionSpec(id=ids[a], phrase=phrases[a][0], gerund=phrases[a][1])
                 for a in ACTIONS],
        observation=BoxObservation(shape=[64, 64, 3], dtype="uint8"),
        r_t=3.0, gamma=0.9, samples=sorting_samples(),
    )


def register_sorting(session: Session, name: str = SORTING_DEMO,
                     folder: Path = SORTING_FILES) -> int:
    """Create the sorting agent if absent and add the shipped ONNX network as `production`."""
    from service.registry.networks import ONNX

    meta = json.loads((folder / "agent.json").read_text())
    if session.scalar(select(Agent.id).where(Agent.name == name)) is None:
        crud.create_agent(session, sorting_agent(name))
    version = crud.add_network_version(
        session, name, ONNX, {}, (folder / "model.onnx").read_bytes(),
        f"DQN, {meta['episodes']} episodes, seed {meta['seed']} (xrl train sorting)",
        ["production"])
    return version.number


def ensure_demo_agents(session: Session) -> list[str]:
    """Train and register the demo agents that are missing; the names it registered."""
    added = []
    for name, sigma in DEMO_AGENTS.items():
        if session.scalar(select(Agent.id).where(Agent.name == name)) is None:
            register_navigation(session, name, sigma)
            added.append(name)
    if not (SORTING_FILES / "model.onnx").exists():
        return added
    sorting = session.scalar(select(Agent).where(Agent.name == SORTING_DEMO))
    if sorting is None:
        register_sorting(session)
        added.append(SORTING_DEMO)
    elif session.scalar(select(Sample.id).where(Sample.agent_id == sorting.id)) is None:
        # Registered before agents carried samples: its page offers them from now on.
        samples.add(session, sorting, samples.checked(
            sorting.observation, sorting_samples(), SampleLimits()))
        session.commit()
    return added
