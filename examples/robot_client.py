"""What a robot does with the service, with nothing but the SDK installed (openapi/client).

    pip install './openapi/client[robot]'      # the SDK and gymnasium, nothing else
    xrl serve --demo &                         # the service, on this machine or another
    python examples/robot_client.py --episodes 3

At every step the robot asks `/explain` about the room it is in and says the sentence as it
acts. The SDK's `ExplainedEnv` reports each finished episode from a background thread, in
batches, retried with the same `episode_id` (the service records it once however often it
arrives). Short timeouts keep the robot moving when the service is slow or down: it then acts
on its own (a random action) and says a clear fallback sentence instead.

With `--controller onboard` the robot's own controller (random exploration here) picks each
action and the robot asks the service, after acting, why that action was (or was not) a good
one: `/explain` with `chosen_action`.
"""

from __future__ import annotations

import argparse
import random
from typing import Any

import gymnasium as gym
from gymnasium import spaces
from xrl_explain_client.facade import XrlExplain
from xrl_explain_client.robot import ExplainedEnv

ACTIONS = ("left", "right", "stay")
"""The robot's commands, in the order of the demo agents' actions."""
GOAL, OUTSIDE = 5, 6
DOORS = {0: (1, 2), 1: (OUTSIDE, 3), 2: (4, OUTSIDE), 3: (OUTSIDE, GOAL), 4: (GOAL, OUTSIDE)}
"""Where the left and the right door of each room lead: the world the demo agents learnt."""
FALLBACK = ("I cannot explain this action right now: the explanation service is unreachable, "
            "so I am acting on my own.")


class Rooms(gym.Env[Any, Any]):
    """The robot's world: six rooms, the table in room 5, doors that lead out of the level (6).

    A move goes where another action would have led with probability `sigma`; reaching the
    table gives +1, leaving the level -1, and either ends the episode.
    """

    metadata: dict[str, Any] = {"render_modes": []}

    def __init__(self, sigma: float = 0.0):
        self.sigma = sigma
        self.observation_space = spaces.Discrete(7)
        self.action_space = spaces.Discrete(len(ACTIONS))
        self.room = 0

    def reset(self, *, seed: int | None = None,
              options: dict[str, Any] | None = None) -> tuple[int, dict[str, Any]]:
        super().reset(seed=seed)
        self.room = 0
        return self.room, {}

    def step(self, action: int) -> tuple[int, float, bool, bool, dict[str, Any]]:
        if self.np_random.random() < self.sigma:
            action = int(self.np_random.choice([a for a in range(3) if a != action]))
        self.room = self.room if ACTIONS[action] == "stay" else DOORS[self.room][action]
        reward = 1.0 if self.room == GOAL else -1.0 if self.room == OUTSIDE else 0.0
        return self.room, reward, self.room in (GOAL, OUTSIDE), False, {}


def label(room: int) -> str:
    return "outside" if room == OUTSIDE else f"room {room}"


def run(url: str, agent: str, episodes: int, sigma: float, seed: int, controller: str,
        timeout_s: float, retries: int, backoff_s: float, key: str | None) -> int:
    rng = random.Random(seed)
    env = ExplainedEnv(gym.wrappers.TimeLimit(Rooms(sigma), max_episode_steps=20),
                       XrlExplain(url, api_key=key, timeout=timeout_s), agent,
                       timeout_s=timeout_s, retries=retries, backoff_s=backoff_s,
                       action_ids=list(ACTIONS))
    reached = 0
    for e in range(episodes):
        room, _ = env.reset(seed=seed + e)
        steps, done = 0, False
        while not done:
            own = rng.randrange(len(ACTIONS))
            answer = env.explain(ACTIONS[own] if controller == "onboard" else None)
            action = own if answer is None else ACTIONS.index(answer.chosen_action)
            print(f"[{label(room)}] {ACTIONS[action]}: "
                  f"{FALLBACK if answer is None else answer.explanation}")
            room, reward, terminated, truncated, _ = env.step(action)
            steps += 1
            done = terminated or truncated
        reached += room == GOAL
        print(f"episode {e + 1}: {'reached the goal' if room == GOAL else 'failed'} "
              f"in {steps} steps")
    env.close()  # waits (a few seconds at most) for the last reports
    print(f"{reached}/{episodes} episodes reached the goal")
    print(f"reported {len(env.reported)} episode(s): {', '.join(env.reported) or '-'}")
    if env.dropped:
        print(f"could not report {len(env.dropped)} episode(s) after {retries} tries")
    return 0


def main() -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--url", default="http://127.0.0.1:8000")
    p.add_argument("--agent", default="navigation-stochastic")
    p.add_argument("--episodes", type=int, default=3)
    p.add_argument("--sigma", type=float, default=0.1, help="The robot's noise.")
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--controller", choices=["service", "onboard"], default="service")
    p.add_argument("--timeout", type=float, default=0.5, help="Seconds per request.")
    p.add_argument("--retries", type=int, default=3)
    p.add_argument("--backoff", type=float, default=0.2, help="First retry delay (seconds).")
    p.add_argument("--key", default=None, help="API key for reporting episodes.")
    a = p.parse_args()
    return run(a.url, a.agent, a.episodes, a.sigma, a.seed, a.controller, a.timeout,
               a.retries, a.backoff, a.key)


if __name__ == "__main__":
    raise SystemExit(main())
