"""The paper's six-room robot navigation task (Cruz et al., 2021, section 4.1)."""

from __future__ import annotations

from typing import Any

import gymnasium as gym
import numpy as np
from gymnasium import spaces

LEFT, RIGHT, STAY = 0, 1, 2
ACTIONS = ("left", "right", "stay")
N_ROOMS = 6
START, GOAL, OUTSIDE = 0, 5, 6
N_STATES = 7  # the six rooms plus "outside the level"
STATE_LABELS = tuple(f"room {i}" for i in range(N_ROOMS)) + ("outside",)

# The paper's figure is not in its text; this reading fits every statement it makes.
# DOORS[room] = (next room through the left door, through the right door); stay keeps the room.
DOORS = {0: (1, 2), 1: (OUTSIDE, 3), 2: (4, OUTSIDE), 3: (OUTSIDE, GOAL), 4: (GOAL, OUTSIDE)}

Transition = tuple[float, int, float, bool]


def intended_next(room: int, action: int) -> int:
    """Where `action` leads from `room` when the transition goes as intended."""
    return room if action == STAY else DOORS[room][action]


def reward_for(next_state: int) -> float:
    """Eq. (reward): +1 on reaching the goal, -1 on leaving the level, 0 otherwise."""
    return 1.0 if next_state == GOAL else -1.0 if next_state == OUTSIDE else 0.0


def build_model(sigma: float) -> dict[int, dict[int, list[Transition]]]:
    """The exact model P[s][a] = [(prob, next_state, reward, terminated)], as in CliffWalking.

    With probability 1 - sigma the intended next state, else one of the other two actions'
    next states, uniformly (section 5.2). Terminal states map every action onto themselves.
    """
    model: dict[int, dict[int, list[Transition]]] = {}
    for s in range(N_STATES):
        model[s] = {}
        for a in range(len(ACTIONS)):
            if s in (GOAL, OUTSIDE):
                model[s][a] = [(1.0, s, 0.0, True)]
                continue
            probs: dict[int, float] = {}
            for b in range(len(ACTIONS)):
                p = 1.0 - sigma if b == a else sigma / 2
                if p > 0:
                    nxt = intended_next(s, b)
                    probs[nxt] = probs.get(nxt, 0.0) + p
            model[s][a] = [(p, nxt, reward_for(nxt), nxt in (GOAL, OUTSIDE))
                           for nxt, p in sorted(probs.items())]
    return model


def transition_matrix(model: dict[int, dict[int, list[Transition]]]) -> np.ndarray:
    """T[s, a, s'] from the model P[s][a]."""
    n_s, n_a = len(model), len(model[0])
    t = np.zeros((n_s, n_a, n_s))
    for s in model:
        for a in model[s]:
            for p, nxt, _, _ in model[s][a]:
                t[s, a, nxt] += p
    return t


class RoomNavigationEnv(gym.Env[int, int]):
    """A robot moves through six rooms to reach the table in room 5.

    ## Description
    Room 0 (start) has a left door to room 1 and a right door to room 2. Room 1 -right-> 3,
    room 2 -left-> 4, room 3 -right-> 5 and room 4 -left-> 5 (the goal). The other door of
    rooms 1-4 leaves the level: an aversive terminal state the robot cannot come back from.

    ## Action Space
    `Discrete(3)`: 0 `left` (through the left door), 1 `right`, 2 `stay` (keep the room).

    ## Observation Space
    `Discrete(7)`: rooms 0-5, and 6 for outside the level.

    ## Transitions
    With probability 1 - sigma the intended room, else one of the other two actions' rooms,
    uniformly. The exact model is `env.P[s][a] = [(prob, next_state, reward, terminated)]`.

    ## Reward
    +1 on reaching room 5, -1 on leaving the level, 0 otherwise. `info` holds the transition's
    probability `prob` and the flags `reached_goal` and `left_level`.

    ## Episode End
    Terminated in room 5 (success) or outside the level (failure). `gym.make` truncates the
    episode after 100 steps (`TimeLimit`), which counts as a failure; a `max_steps` given to
    the constructor truncates it there without the wrapper.

    ## Version History
    v0: first version.
    """

    metadata = {"render_modes": ["ansi"]}

    def __init__(self, sigma: float = 0.0, max_steps: int | None = None,
                 render_mode: str | None = None):
        if not 0.0 <= sigma <= 1.0:
            raise ValueError(f"sigma must lie in [0, 1], got {sigma}")
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise ValueError(f"render_mode must be one of {self.metadata['render_modes']}")
        self.sigma = sigma
        self.max_steps = max_steps
        self.render_mode = render_mode
        self.observation_space = spaces.Discrete(N_STATES)  # type: ignore[assignment]
        self.action_space = spaces.Discrete(len(ACTIONS))  # type: ignore[assignment]
        self.P = build_model(sigma)
        self.state = START
        self.steps = 0

    def reset(
        self, *, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[int, dict[str, Any]]:
        super().reset(seed=seed)
        self.state = START
        self.steps = 0
        return self.state, {"prob": 1.0}

    def step(self, action: int) -> tuple[int, float, bool, bool, dict[str, Any]]:
        if not self.action_space.contains(action):
            raise ValueError(f"action must be one of 0, 1, 2 ({', '.join(ACTIONS)}), got {action}")
        outcomes = self.P[self.state][int(action)]
        i = self.np_random.choice(len(outcomes), p=[o[0] for o in outcomes])
        prob, nxt, reward, terminated = outcomes[i]
        self.state = nxt
        self.steps += 1
        truncated = (not terminated and self.max_steps is not None
                     and self.steps >= self.max_steps)
        info = {"prob": prob, "reached_goal": nxt == GOAL, "left_level": nxt == OUTSIDE}
        return nxt, reward, terminated, truncated, info

    def render(self) -> str | None:
        if self.render_mode == "ansi":
            return f"{STATE_LABELS[self.state]} after {self.steps} steps\n"
        return None
