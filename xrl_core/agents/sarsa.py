"""Tabular SARSA with softmax action selection, vectorised over many independent agents.

Each agent also keeps the two explanation tables of the paper beside its Q-table: the
episodic memory of Algorithm 1 (as counts) and the P-table of Algorithm 2.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from xrl_core.agents.config import SarsaConfig
from xrl_core.agents.policy import softmax_policy
from xrl_core.success.memory import EpisodicMemory


@dataclass(frozen=True)
class TabularModel:
    """An exact tabular MDP as arrays, for fast sampling and exact solutions."""

    transitions: NDArray[np.float64]
    """T[s, a, s']."""
    rewards: NDArray[np.float64]
    """R[s'] received on entering s'."""
    terminal: NDArray[np.bool_]
    goal: NDArray[np.bool_]
    start: int

    @classmethod
    def from_gym(cls, model: dict[int, dict[int, list[tuple[float, int, float, bool]]]],
                 goal: int, start: int = 0) -> TabularModel:
        """Build from Gymnasium's `P[s][a] = [(prob, next_state, reward, terminated)]`."""
        n_s, n_a = len(model), len(model[0])
        t = np.zeros((n_s, n_a, n_s))
        rewards = np.zeros(n_s)
        terminal = np.zeros(n_s, dtype=bool)
        for s in model:
            for a in model[s]:
                for p, nxt, r, done in model[s][a]:
                    t[s, a, nxt] += p
                    if s != nxt or not done:
                        rewards[nxt] = r
                    terminal[nxt] |= done
        goal_mask = np.zeros(n_s, dtype=bool)
        goal_mask[goal] = True
        return cls(t, rewards, terminal, goal_mask, start)

    @property
    def n_states(self) -> int:
        return self.transitions.shape[0]

    @property
    def n_actions(self) -> int:
        return self.transitions.shape[1]


@dataclass
class FinishedEpisodes:
    """The agents that just finished an episode, and how each episode went."""

    agents: NDArray[np.int64]
    episode: NDArray[np.int64]
    success: NDArray[np.bool_]
    steps: NDArray[np.int64]
    returns: NDArray[np.float64]


EpisodeCallback = Callable[["VectorSarsa", FinishedEpisodes], None]

_BLOCK = 256  # steps of random numbers drawn at once


class VectorSarsa:
    """`n_agents` independent SARSA agents trained at once on one tabular model.

    Agent i's tables are `q[i]`, `p[i]` and `memory.t_total[i]`/`memory.t_success[i]`.
    Agents do not wait for each other: one whose episode ends starts its next at once, so a
    step of the batch costs the same whoever is slow. All randomness comes from one seeded
    generator, so a run is reproducible; softmax selection samples by the Gumbel-max trick.
    """

    def __init__(self, model: TabularModel, n_agents: int, config: SarsaConfig | None = None,
                 seed: int | np.random.Generator | None = None):
        self.model = model
        self.config = config or SarsaConfig()
        self.n_agents = n_agents
        self.rng = np.random.default_rng(seed)
        shape = (n_agents, model.n_states, model.n_actions)
        self.q = np.zeros(shape)
        self.p = np.zeros(shape)
        self.memory = EpisodicMemory(model.n_states, model.n_actions, n_agents)
        self.episodes_done = np.zeros(n_agents, dtype=np.int64)
        # Sampling table: outcome k of (s, a) is next_state[sa, k] when u >= cum[sa, k - 1].
        t = model.transitions.reshape(-1, model.n_states)
        order = np.argsort(-t, axis=1, kind="stable")
        self._next = order
        self._cum = np.take_along_axis(t, order, axis=1).cumsum(axis=1)
        self._cum[:, -1] = np.inf
        self._outcomes = int((t > 0).sum(axis=1).max())

    def policy(self, states: NDArray[np.int64]) -> NDArray[np.float64]:
        """Each agent's softmax action probabilities in its own state."""
        return softmax_policy(self.q[np.arange(self.n_agents), states], self.config.tau)

    def _select(self, rows: NDArray[np.int64], gumbel: NDArray[np.float64]) -> NDArray[np.int64]:
        """Softmax action per agent by Gumbel-max: argmax_a Q(s, a) / tau + G_a.

        `rows` are the flat offsets of each agent's Q(s, 0); one 1-D gather per action is much
        cheaper in numpy than a 2-D gather and an argmax along a short axis.
        """
        qf, inv_tau = self.q.reshape(-1), 1.0 / self.config.tau
        best = qf[rows] * inv_tau + gumbel[0]
        choice = np.zeros(len(rows), dtype=np.int64)
        for j in range(1, self.model.n_actions):
            x = qf[rows + j] * inv_tau + gumbel[j]
            better = x > best
            choice[better] = j
            np.maximum(best, x, out=best)
        return choice

    def train(self, episodes: int, on_episode: EpisodeCallback | None = None) -> None:
        """Run every agent through `episodes` more learning episodes (Algorithms 1 and 2).

        `on_episode(self, result)` is called whenever some agents finish an episode, with
        the tables as they stand right after that episode.
        """
        cfg, m = self.config, self.model
        n, n_s, n_a = self.n_agents, m.n_states, m.n_actions
        base = np.arange(n) * n_s * n_a
        start_rows = base + m.start * n_a
        qf, pf = self.q.reshape(-1), self.p.reshape(-1)
        tt, ep_counts = self.memory.t_total.reshape(-1), self.memory._episode.reshape(-1)
        cum = [np.ascontiguousarray(self._cum[:, j]) for j in range(self._outcomes - 1)]
        next_flat = self._next.reshape(-1)
        n_next = self._next.shape[1]
        target = self.episodes_done + episodes
        steps = np.zeros(n, dtype=np.int64)
        returns = np.zeros(n)
        active = self.episodes_done < target
        k = _BLOCK
        s = np.full(n, m.start)
        a = self._select(start_rows, self.rng.gumbel(size=(n_a, n)))
        while active.any():
            if k == _BLOCK:
                uniform = self.rng.random((_BLOCK, n))
                # -log of a standard exponential is a standard Gumbel, at one log per draw.
                gumbel = -np.log(self.rng.standard_exponential((_BLOCK, n_a, n)))
                k = 0
            sa = s * n_a + a
            i = base + sa
            tt[i] += active
            ep_counts[i] += active
            outcome = sa * n_next
            for c in cum:
                outcome += uniform[k] >= c[sa]
            s2 = next_flat[outcome]
            r, term, won = m.rewards[s2], m.terminal[s2], m.goal[s2]
            steps += active
            returns += r * active
            end = active & (term | (steps >= cfg.max_steps))
            # SARSA's next action in s2; an agent whose episode ended also picks its first
            # action of the next episode in the start state.
            rows2 = base + s2 * n_a
            a2 = self._select(rows2, gumbel[k])
            i2 = rows2 + a2
            live = ~term
            # Eq. (SARSA) and Eq. (learning), only for agents still in their episodes.
            qf[i] += active * (cfg.alpha * (r + cfg.gamma * qf[i2] * live - qf[i]))
            pf[i] += active * (cfg.alpha * (won + pf[i2] * live - pf[i]))
            if end.any():
                e = np.flatnonzero(end)
                success = won[e]
                self.memory.t_success[e[success]] += self.memory._episode[e[success]]
                self.memory._episode[e] = 0
                self.episodes_done[e] += 1
                if on_episode is not None:
                    on_episode(self, FinishedEpisodes(e, self.episodes_done[e] - 1, success,
                                                   steps[e].copy(), returns[e].copy()))
                steps[e] = 0
                returns[e] = 0.0
                active = self.episodes_done < target
                s2[e] = m.start
                a2[e] = self._select(start_rows[e], self.rng.gumbel(size=(n_a, len(e))))
            s, a = s2, a2
            k += 1

    def run_episode(self) -> FinishedEpisodes:
        """One more learning episode for every agent."""
        results: list[FinishedEpisodes] = []
        self.train(1, lambda _, r: results.append(r))
        order = np.argsort(np.concatenate([r.agents for r in results]))
        return FinishedEpisodes(*(np.concatenate([getattr(r, f) for r in results])[order]
                               for f in ("agents", "episode", "success", "steps", "returns")))

    def agent_tables(self, i: int) -> dict[str, Any]:
        """Agent i's tables, as plain arrays (what the service stores)."""
        return {
            "q_table": self.q[i].copy(),
            "p_table": self.p[i].copy(),
            "t_total": self.memory.t_total[i].copy(),
            "t_success": self.memory.t_success[i].copy(),
        }
