"""Tabular SARSA with softmax action selection, vectorised over many independent agents.

Each agent also keeps the two explanation tables of the paper beside its Q-table: the
episodic memory of Algorithm 1 (as counts) and the P-table of Algorithm 2.
"""

from __future__ import annotations

import json
from dataclasses import asdict, dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from xrl_core.success.memory import EpisodicMemory


@dataclass(frozen=True)
class SarsaConfig:
    """Hyperparameters of the navigation agents (section 5)."""

    alpha: float = 0.3
    """Learning rate of both the Q-table and the P-table."""
    gamma: float = 0.9
    """Discount factor of the Q-table (the P-table uses gamma = 1)."""
    tau: float = 0.25
    """Softmax temperature."""
    max_steps: int = 100
    """Steps after which an episode is cut off and counted as a failure."""

    def to_json(self) -> str:
        return json.dumps(asdict(self))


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


def softmax_policy(q: NDArray[np.float64], tau: float) -> NDArray[np.float64]:
    """pi(a|s) = exp(Q(s,a)/tau) / sum_b exp(Q(s,b)/tau) over the last axis."""
    z = q / tau
    z = z - z.max(axis=-1, keepdims=True)
    e = np.exp(z)
    return e / e.sum(axis=-1, keepdims=True)


def sample_rows(probs: NDArray[np.float64], rng: np.random.Generator) -> NDArray[np.int64]:
    """One categorical sample per row of `probs`."""
    u = rng.random((probs.shape[0], 1))
    idx = (probs.cumsum(axis=1) < u).sum(axis=1)
    return np.minimum(idx, probs.shape[1] - 1)


@dataclass
class EpisodeResult:
    success: NDArray[np.bool_]
    steps: NDArray[np.int64]
    returns: NDArray[np.float64]


class VectorSarsa:
    """`n_agents` independent SARSA agents trained in lock-step on one tabular model.

    Agent i's tables are `q[i]`, `p[i]` and `memory.t_total[i]`/`memory.t_success[i]`.
    All randomness comes from one seeded generator, so a run is reproducible.
    """

    def __init__(self, model: TabularModel, n_agents: int, config: SarsaConfig | None = None,
                 seed: int | None = None):
        self.model = model
        self.config = config or SarsaConfig()
        self.n_agents = n_agents
        self.rng = np.random.default_rng(seed)
        shape = (n_agents, model.n_states, model.n_actions)
        self.q = np.zeros(shape)
        self.p = np.zeros(shape)
        self.memory = EpisodicMemory(model.n_states, model.n_actions, n_agents)
        self._cum_t = model.transitions.cumsum(axis=2)

    def policy(self, states: NDArray[np.int64]) -> NDArray[np.float64]:
        """Each agent's softmax action probabilities in its own state."""
        return softmax_policy(self.q[np.arange(self.n_agents), states], self.config.tau)

    def act(self, states: NDArray[np.int64]) -> NDArray[np.int64]:
        return sample_rows(self.policy(states), self.rng)

    def run_episode(self) -> EpisodeResult:
        """One learning episode for every agent (Algorithms 1 and 2 together)."""
        cfg, m = self.config, self.model
        agents = np.arange(self.n_agents)
        s = np.full(self.n_agents, m.start)
        a = self.act(s)
        active = np.ones(self.n_agents, dtype=bool)
        steps = np.zeros(self.n_agents, dtype=np.int64)
        returns = np.zeros(self.n_agents)
        success = np.zeros(self.n_agents, dtype=bool)
        for _ in range(cfg.max_steps):
            self.memory.record(s, a, active)
            u = self.rng.random(self.n_agents)
            s2 = np.minimum((self._cum_t[s, a] < u[:, None]).sum(axis=1), m.n_states - 1)
            r = m.rewards[s2]
            done = m.terminal[s2]
            flag = m.goal[s2].astype(np.float64)
            a2 = self.act(s2)
            q_next = np.where(done, 0.0, self.q[agents, s2, a2])
            p_next = np.where(done, 0.0, self.p[agents, s2, a2])
            # Eq. (SARSA) and Eq. (learning), only for agents still in their episode.
            dq = cfg.alpha * (r + cfg.gamma * q_next - self.q[agents, s, a])
            dp = cfg.alpha * (flag + p_next - self.p[agents, s, a])
            self.q[agents, s, a] += np.where(active, dq, 0.0)
            self.p[agents, s, a] += np.where(active, dp, 0.0)
            steps += active
            returns += np.where(active, r, 0.0)
            success |= active & m.goal[s2]
            active &= ~done
            s, a = np.where(active, s2, s), np.where(active, a2, a)
            if not active.any():
                break
        self.memory.end_episode(success)
        return EpisodeResult(success, steps, returns)

    def agent_tables(self, i: int) -> dict[str, Any]:
        """Agent i's tables, as plain arrays (what the service stores)."""
        return {
            "q_table": self.q[i].copy(),
            "p_table": self.p[i].copy(),
            "t_total": self.memory.t_total[i].copy(),
            "t_success": self.memory.t_success[i].copy(),
        }
