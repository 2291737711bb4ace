"""Algorithm 1's episodic memory, kept as counts so it does not grow with episodes."""

from __future__ import annotations

from collections.abc import Iterable

import numpy as np
from numpy.typing import NDArray

from xrl_core.success.estimators import MemoryEstimator


class EpisodicMemory:
    """T_t and T_s of Algorithm 1 for one agent or a batch of agents.

    The paper keeps a list T_List of every state-action pair of the episode and, on success,
    increments T_s once per entry, repeats included. Counting the current episode's pairs in
    an (S, A) array gives exactly the same T_s with memory O(S x A) instead of O(S x A x l x n).
    """

    def __init__(self, n_states: int, n_actions: int, n_agents: int | None = None):
        shape = (n_states, n_actions) if n_agents is None else (n_agents, n_states, n_actions)
        self.n_agents = n_agents
        self.t_total = np.zeros(shape, dtype=np.int64)
        self.t_success = np.zeros(shape, dtype=np.int64)
        self._episode = np.zeros(shape, dtype=np.int64)

    def record(
        self,
        states: int | NDArray[np.int64],
        actions: int | NDArray[np.int64],
        active: NDArray[np.bool_] | None = None,
    ) -> None:
        """Save the pair taken at this step (Algorithm 1, lines 7-8); per agent when batched."""
        if self.n_agents is None:
            self.t_total[states, actions] += 1
            self._episode[states, actions] += 1
            return
        agents = np.arange(self.n_agents) if active is None else np.flatnonzero(active)
        s = np.asarray(states)[agents]
        a = np.asarray(actions)[agents]
        self.t_total[agents, s, a] += 1
        self._episode[agents, s, a] += 1

    def end_episode(self, success: bool | NDArray[np.bool_]) -> None:
        """On success every pair of the episode increments T_s (Algorithm 1, lines 14-16)."""
        if self.n_agents is None:
            if success:
                self.t_success += self._episode
        else:
            won = np.asarray(success, dtype=bool)
            self.t_success[won] += self._episode[won]
        self._episode[...] = 0

    def add_episode(self, pairs: Iterable[tuple[int, int]], success: bool) -> None:
        """Record a whole finished episode at once (a single agent's transition log)."""
        if self.n_agents is not None:
            raise ValueError("add_episode is for a single agent's memory")
        for s, a in pairs:
            self.record(s, a)
        self.end_episode(success)

    def add_steps(self, pairs: NDArray[np.int64], success: NDArray[np.bool_]) -> None:
        """Record the steps of many finished episodes at once: each step's pair (flat index
        state * n_actions + action) and whether its episode succeeded. The same counts as
        `add_episode` per episode (Algorithm 1: every step adds to T_t, the steps of a
        successful episode to T_s too)."""
        if self.n_agents is not None:
            raise ValueError("add_steps is for a single agent's memory")
        size = self.t_total.size
        pairs = np.asarray(pairs, dtype=np.int64)
        won = np.asarray(success, dtype=bool)
        self.t_total += np.bincount(pairs, minlength=size).reshape(self.t_total.shape)
        self.t_success += np.bincount(pairs[won], minlength=size).reshape(self.t_total.shape)

    def probability(self) -> NDArray[np.float64]:
        """P_s = T_s / T_t (Algorithm 1, line 18); 0 where the pair was never taken."""
        return np.divide(
            self.t_success, self.t_total, out=np.zeros(self.t_total.shape), where=self.t_total > 0
        )

    def estimator(self, z: float = 1.96) -> MemoryEstimator:
        if self.n_agents is not None:
            raise ValueError("an estimator is built from a single agent's memory")
        return MemoryEstimator(self.t_total, self.t_success, z)
