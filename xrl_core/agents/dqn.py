"""Deep Q-learning from pixels for the sorting task (Cruz et al., 2021, section 5).

The paper's CNN approximates Q; a second head beside it learns the P-values of the
learning-based approach with function approximation (Eq. learning: the success flag as
reward and gamma = 1), on the Q trunk's features with its gradient stopped, so the agent
learns exactly as a plain DQN would. Agents are saved as `agent.json` (architecture, spec,
hyperparameters, counters) beside `weights.safetensors`: no pickles anywhere.
"""

from __future__ import annotations

import json
import time
from collections.abc import Callable
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np
import torch
from numpy.typing import NDArray
from torch import nn

from xrl_core.agents.config import DQNConfig
from xrl_core.agents.networks import PaperCNN, build_network, load_weights, weights_to_bytes

ARCHITECTURE = "paper-cnn"
AGENT_FILE, WEIGHTS_FILE = "agent.json", "weights.safetensors"


def to_tensor(obs: NDArray[np.uint8]) -> torch.Tensor:
    """(N, 64, 64, 3) uint8 images -> (N, 3, 64, 64) floats in [0, 1], as the paper feeds them."""
    x = torch.from_numpy(np.ascontiguousarray(obs))
    if x.ndim == 3:
        x = x[None]
    return x.permute(0, 3, 1, 2).float().div_(255.0)


@dataclass
class ReplayMemory:
    """A ring buffer of (s, a, r, s', terminated, ended, success flag) with uint8 images.

    `ended` is terminated or truncated: Q bootstraps through a cut-off (the state is not
    terminal), but the success flag's episode is over, and counted as a failure.
    """

    capacity: int
    shape: tuple[int, ...]
    obs: NDArray[np.uint8] = field(init=False)
    next_obs: NDArray[np.uint8] = field(init=False)
    action: NDArray[np.int64] = field(init=False)
    reward: NDArray[np.float32] = field(init=False)
    terminated: NDArray[np.float32] = field(init=False)
    ended: NDArray[np.float32] = field(init=False)
    success: NDArray[np.float32] = field(init=False)
    size: int = 0
    pos: int = 0

    def __post_init__(self) -> None:
        self.obs = np.zeros((self.capacity, *self.shape), dtype=np.uint8)
        self.next_obs = np.zeros_like(self.obs)
        self.action = np.zeros(self.capacity, dtype=np.int64)
        self.reward = np.zeros(self.capacity, dtype=np.float32)
        self.terminated = np.zeros(self.capacity, dtype=np.float32)
        self.ended = np.zeros(self.capacity, dtype=np.float32)
        self.success = np.zeros(self.capacity, dtype=np.float32)

    def add(self, obs: NDArray[np.uint8], action: int, reward: float,
            next_obs: NDArray[np.uint8], terminated: bool, success: bool,
            truncated: bool = False) -> None:
        i = self.pos
        self.obs[i], self.next_obs[i] = obs, next_obs
        self.action[i], self.reward[i] = action, reward
        self.terminated[i], self.success[i] = float(terminated), float(success)
        self.ended[i] = float(terminated or truncated)
        self.pos = (i + 1) % self.capacity
        self.size = min(self.size + 1, self.capacity)

    def sample(self, n: int, rng: np.random.Generator) -> NDArray[np.int64]:
        return rng.integers(0, self.size, size=n)


class DQNAgent:
    """A DQN with the paper's CNN, epsilon-greedy, experience replay, and a P head."""

    def __init__(self, config: DQNConfig | None = None, seed: int = 0, n_actions: int = 4,
                 obs_shape: tuple[int, int, int] = (64, 64, 3)):
        self.config = config or DQNConfig()
        torch.set_num_threads(self.config.threads)
        torch.manual_seed(seed)
        self.seed = seed
        self.n_actions = n_actions
        self.obs_shape = obs_shape
        self.net: PaperCNN = build_network(ARCHITECTURE, self.spec())  # type: ignore[assignment]
        self.target: nn.Module | None = None
        if self.config.target_sync > 0:
            self.target = build_network(ARCHITECTURE, self.spec())
            self.target.load_state_dict(self.net.state_dict())
        if self.config.decay_per not in ("step", "episode"):
            raise ValueError("decay_per must be 'step' or 'episode', "
                             f"got {self.config.decay_per!r}")
        self.optimizer = torch.optim.Adam(self.net.parameters(), lr=self.config.lr)
        self.memory = ReplayMemory(self.config.memory_size, obs_shape)
        self.rng = np.random.default_rng(seed)
        self.epsilon = self.config.epsilon_start
        self.steps = 0
        """Environment steps taken, warm-up included."""
        self.updates = 0
        self.episodes = 0
        """Learning episodes finished (warm-up excluded)."""

    def spec(self) -> dict[str, Any]:
        """Keyword arguments of `build_network("paper-cnn", spec)` for this agent."""
        return {"n_actions": self.n_actions, "head": self.config.head,
                "success_head": self.config.success_head}

    # -- values --------------------------------------------------------------------------
    @torch.no_grad()
    def values(self, obs: NDArray[np.uint8]) -> tuple[NDArray[np.float64],
                                                      NDArray[np.float64] | None]:
        """(Q-values, P-values or None) for a batch of images, as (N, A) arrays."""
        q, p = self.net.forward_both(to_tensor(obs))
        return q.double().numpy(), None if p is None else p.double().numpy()

    def q_values(self, obs: NDArray[np.uint8]) -> NDArray[np.float64]:
        """A q_fn for `IntrospectionEstimator`."""
        return self.values(obs)[0]

    def p_values(self, obs: NDArray[np.uint8]) -> NDArray[np.float64]:
        """A p_fn for `LearningEstimator` (needs the success head)."""
        p = self.values(obs)[1]
        if p is None:
            raise ValueError("this agent was trained without a success head")
        return p

    def act(self, obs: NDArray[np.uint8], epsilon: float | None = None,
            rng: np.random.Generator | None = None) -> int:
        """Epsilon-greedy on Q (the agent's current epsilon unless one is given)."""
        rng = self.rng if rng is None else rng
        eps = self.epsilon if epsilon is None else epsilon
        if rng.random() < eps:
            return int(rng.integers(self.n_actions))
        return int(np.argmax(self.q_values(obs)[0]))

    # -- learning ------------------------------------------------------------------------
    def td_targets(self, next_obs: torch.Tensor, reward: torch.Tensor, terminated: torch.Tensor,
                   success: torch.Tensor, ended: torch.Tensor | None = None
                   ) -> tuple[torch.Tensor, torch.Tensor | None]:
        """y = r + gamma max_a' Q(s', a') and, Eq. (learning), phi + P(s', argmax_a' Q(s', a')).

        P stops at the end of an episode, a cut-off included (`ended`): with gamma = 1 a loop
        that does nothing would otherwise be its own target and never learn that it fails.
        """
        ended = terminated if ended is None else ended
        with torch.no_grad():
            q_next, p_next = self.net.forward_both(next_obs)
            q_boot = q_next if self.target is None else self.target(next_obs)
            y_q = reward + self.config.gamma * (1.0 - terminated) * q_boot.max(dim=1).values
            y_p = None
            if p_next is not None:
                greedy = q_next.argmax(dim=1, keepdim=True)
                y_p = success + (1.0 - ended) * p_next.gather(1, greedy).squeeze(1)
        return y_q, y_p

    def update(self) -> float:
        """One gradient step on a minibatch from the memory; returns the loss."""
        idx = self.memory.sample(self.config.batch_size, self.rng)
        m = self.memory
        obs, next_obs = to_tensor(m.obs[idx]), to_tensor(m.next_obs[idx])
        action = torch.from_numpy(m.action[idx])[:, None]
        y_q, y_p = self.td_targets(next_obs, torch.from_numpy(m.reward[idx]),
                                   torch.from_numpy(m.terminated[idx]),
                                   torch.from_numpy(m.success[idx]),
                                   torch.from_numpy(m.ended[idx]))
        q, p = self.net.forward_both(obs, detach_success=True)
        loss = nn.functional.mse_loss(q.gather(1, action).squeeze(1), y_q)
        if p is not None and y_p is not None:
            loss = loss + nn.functional.mse_loss(p.gather(1, action).squeeze(1), y_p)
        self.optimizer.zero_grad(set_to_none=True)
        loss.backward()
        self.optimizer.step()
        self.updates += 1
        if self.target is not None and self.updates % self.config.target_sync == 0:
            self.target.load_state_dict(self.net.state_dict())
        return float(loss.detach())

    def observe(self, obs: NDArray[np.uint8], action: int, reward: float,
                next_obs: NDArray[np.uint8], terminated: bool, success: bool,
                learn: bool = True, truncated: bool = False) -> float | None:
        """Store a transition; when learning, decay epsilon and, every `train_every` steps,
        take a gradient step (returning its loss)."""
        self.memory.add(obs, action, reward, next_obs, terminated, success, truncated)
        self.steps += 1
        if not learn:
            return None
        if self.config.decay_per == "step":
            self.decay_epsilon()
        if self.steps % self.config.train_every:
            return None
        return self.update()

    def decay_epsilon(self) -> None:
        self.epsilon = max(self.config.epsilon_min, self.epsilon * self.config.epsilon_decay)

    # -- saving --------------------------------------------------------------------------
    def save(self, folder: Path | str, extra: dict[str, Any] | None = None) -> Path:
        """Write `agent.json` and `weights.safetensors` into `folder`."""
        folder = Path(folder)
        folder.mkdir(parents=True, exist_ok=True)
        (folder / WEIGHTS_FILE).write_bytes(weights_to_bytes(self.net))
        meta = {"architecture": ARCHITECTURE, "spec": self.spec(), "config": asdict(self.config),
                "seed": self.seed, "steps": self.steps, "updates": self.updates,
                "episodes": self.episodes, "epsilon": self.epsilon, **(extra or {})}
        (folder / AGENT_FILE).write_text(json.dumps(meta, indent=2))
        return folder

    @classmethod
    def load(cls, folder: Path | str) -> DQNAgent:
        """An agent from `save`; the replay memory and optimiser state are not kept."""
        folder = Path(folder)
        meta = json.loads((folder / AGENT_FILE).read_text())
        if meta.get("architecture") != ARCHITECTURE:
            raise ValueError(f"not a {ARCHITECTURE} agent: {meta.get('architecture')!r}")
        agent = cls(DQNConfig(**meta["config"]), seed=int(meta.get("seed", 0)),
                    n_actions=int(meta["spec"]["n_actions"]))
        load_weights(agent.net, (folder / WEIGHTS_FILE).read_bytes())
        if agent.target is not None:
            agent.target.load_state_dict(agent.net.state_dict())
        agent.steps, agent.updates = int(meta["steps"]), int(meta["updates"])
        agent.episodes, agent.epsilon = int(meta["episodes"]), float(meta["epsilon"])
        return agent


@dataclass
class EpisodeStats:
    """What one learning episode gave, with the values from its initial state."""

    episode: int
    ret: float
    length: int
    success: bool
    epsilon: float
    q0: list[float]
    p0: list[float] | None
    steps_per_s: float
    ineffective: int = 0
    """Steps whose action changed nothing (`info["effective"]` false): do-nothing loops."""


def warm_up(agent: DQNAgent, env: gym.Env, seed: int) -> None:
    """Fill the replay memory with `warmup_steps` random actions (no learning yet)."""
    obs, _ = env.reset(seed=seed)
    for _ in range(agent.config.warmup_steps):
        a = int(agent.rng.integers(agent.n_actions))
        nxt, r, terminated, truncated, info = env.step(a)
        agent.observe(obs, a, float(r), nxt, terminated, bool(info.get("success")), learn=False,
                      truncated=truncated)
        obs = nxt
        if terminated or truncated:
            obs, _ = env.reset()


def train(agent: DQNAgent, env: gym.Env, episodes: int, seed: int = 0,
          on_episode: Callable[[EpisodeStats], None] | None = None) -> list[EpisodeStats]:
    """Warm up (unless already done), then `episodes` learning episodes of epsilon-greedy DQN.

    Q and P from each episode's initial state are recorded before its first action, as the
    paper plots them. Calls `on_episode` after every episode (progress bars, checkpoints).
    """
    if agent.steps < agent.config.warmup_steps:
        warm_up(agent, env, seed)
    history: list[EpisodeStats] = []
    for _ in range(episodes):
        obs, _ = env.reset(seed=seed + 1 + agent.episodes)
        q0, p0 = agent.values(obs)
        ret, length, success, t0 = 0.0, 0, False, time.perf_counter()
        ineffective = 0
        while True:
            a = agent.act(obs)
            nxt, r, terminated, truncated, info = env.step(a)
            success = bool(info.get("success"))
            ineffective += not info.get("effective", True)
            agent.observe(obs, a, float(r), nxt, terminated, success, truncated=truncated)
            ret += float(r)
            length += 1
            obs = nxt
            if terminated or truncated:
                break
        agent.episodes += 1
        if agent.config.decay_per == "episode":
            agent.decay_epsilon()
        stats = EpisodeStats(agent.episodes, ret, length, success, agent.epsilon,
                             q0[0].tolist(), None if p0 is None else p0[0].tolist(),
                             length / max(time.perf_counter() - t0, 1e-9), ineffective)
        history.append(stats)
        if on_episode is not None:
            on_episode(stats)
    return history
