"""What a robot does with the service, through the generated SDK (openapi/client).

At every step the robot asks `/explain` about the room it is in and says the sentence as it
acts; at the end of each episode it reports the episode, retrying with the same `episode_id`
(the service records it once however often it arrives). The navigation environment stands in
for the robot. Short timeouts keep the robot moving when the service is slow or down: it then
acts on its own (a random action) and says a clear fallback sentence instead.

    .venv/bin/xrl serve --demo &
    .venv/bin/python examples/robot_client.py --episodes 3

With `--controller onboard` the robot's own controller (random exploration here) picks each
action and the robot asks the service, after acting, why that action was (or was not) a good
one: `/explain` with `chosen_action`.
"""

from __future__ import annotations

import argparse
import random
import sys
import time
import uuid
from dataclasses import dataclass, field
from pathlib import Path

import httpx

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "openapi" / "client"))

from xrl_explain_client import AuthenticatedClient, Client  # noqa: E402
from xrl_explain_client.api.episodes import report_episodes  # noqa: E402
from xrl_explain_client.api.explain import explain  # noqa: E402
from xrl_explain_client.models import EpisodeIn, EpisodesIn, ExplainRequest, StepIn  # noqa: E402

from xrl_core.envs.navigation import ACTIONS, GOAL, STATE_LABELS, RoomNavigationEnv  # noqa: E402

FALLBACK = ("I cannot explain this action right now: the explanation service is unreachable, "
            "so I am acting on my own.")


@dataclass
class Robot:
    client: Client | AuthenticatedClient
    agent: str
    controller: str = "service"
    retries: int = 3
    backoff_s: float = 0.2
    rng: random.Random = field(default_factory=lambda: random.Random(0))
    pending: list[EpisodeIn] = field(default_factory=list)
    """Episodes not reported yet: re-sent, with the same ids, after the next episode."""

    def step(self, state: int) -> tuple[int, str]:
        """The action to take in `state` and the sentence that explains it."""
        own = self.rng.randrange(len(ACTIONS))
        chosen = ACTIONS[own] if self.controller == "onboard" else None
        body = ExplainRequest(agent=self.agent, state=state)
        if chosen is not None:
            body.chosen_action = chosen
        try:
            r = explain.sync_detailed(client=self.client, body=body)
        except httpx.HTTPError:
            return own, FALLBACK
        if r.status_code != 200 or r.parsed is None or not hasattr(r.parsed, "explanation"):
            return own, f"I cannot explain this action right now (the service answered " \
                        f"{int(r.status_code)}), so I am acting on my own."
        return ACTIONS.index(r.parsed.chosen_action), r.parsed.explanation

    def report(self, episode: EpisodeIn) -> list[str]:
        """Send this episode and any earlier unsent ones; the statuses, or [] if unreachable."""
        self.pending.append(episode)
        for attempt in range(self.retries):
            try:
                r = report_episodes.sync_detailed(self.agent, client=self.client,
                                                  body=EpisodesIn(episodes=list(self.pending)))
            except httpx.HTTPError:
                r = None
            if r is not None and r.status_code == 200 and r.parsed is not None:
                self.pending = []
                return [f"{d.episode_id}: {d.status}" for d in r.parsed.data]
            if r is not None and 400 <= r.status_code < 500:
                self.pending.remove(episode)  # the service will never take it: don't retry
                return [f"{episode.episode_id}: refused ({int(r.status_code)})"]
            time.sleep(self.backoff_s * 2**attempt)
        return []


def run(url: str, agent: str, episodes: int, sigma: float, seed: int, controller: str,
        timeout_s: float, retries: int, backoff_s: float, key: str | None) -> int:
    timeout = httpx.Timeout(timeout_s, connect=min(timeout_s, 0.5))
    client: Client | AuthenticatedClient = (
        AuthenticatedClient(base_url=url, token=key, timeout=timeout) if key
        else Client(base_url=url, timeout=timeout))
    robot = Robot(client, agent, controller, retries, backoff_s, random.Random(seed))
    env = RoomNavigationEnv(sigma=sigma, max_steps=20)
    reached = 0
    for e in range(episodes):
        state, _ = env.reset(seed=seed + e)
        episode_id = f"robot-{uuid.uuid4()}"
        steps: list[StepIn] = []
        done = False
        while not done:
            action, sentence = robot.step(state)
            print(f"[{STATE_LABELS[state]}] {ACTIONS[action]}: {sentence}")
            steps.append(StepIn(state=int(state), action=ACTIONS[action]))
            state, _, terminated, truncated, _ = env.step(action)
            done = terminated or truncated
        success = state == GOAL
        reached += success
        print(f"episode {episode_id}: {'reached the goal' if success else 'failed'} "
              f"in {len(steps)} steps")
        statuses = robot.report(EpisodeIn(episode_id=episode_id, steps=steps, success=success))
        if statuses:
            print("reported " + "; ".join(statuses))
        else:
            print(f"could not report {len(robot.pending)} episode(s) after {retries} tries; "
                  "they will be re-sent with the same ids")
    print(f"{reached}/{episodes} episodes reached the goal")
    return 0


def main() -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--url", default="http://127.0.0.1:8000")
    p.add_argument("--agent", default="navigation-stochastic")
    p.add_argument("--episodes", type=int, default=3)
    p.add_argument("--sigma", type=float, default=0.1, help="The stand-in robot's noise.")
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
