"""Deep Q-learning from pixels for the sorting task (Cruz et al., 2021, section 5).

The paper's CNN approximates Q; a second head beside it learns the P-values of the
learning-based approach with function approximation (Eq. learning: the success flag as
reward and gamma = 1), on the Q trunk's features with its gradient stopped, so the agent
learns exactly as a plain DQN would. Agents are saved as `agent.json` (architecture, spec,
hyperparameters, counters) beside `weights.safetensors`: no pickles anywhere.
"""

from __future__ import annotations

import hashlib
import json
import math
import time
from collections import deque
from collections.abc import Callable, Sequence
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


# -- the remedies, one concept per function (docs/sorting.md, "Remedies") --------------------
def linear_schedule(start: float, end: float, duration: int, t: int) -> float:
    """From `start` at t = 0 to `end` at t = duration, then `end` (CleanRL's schedule)."""
    return start + min(t / duration, 1.0) * (end - start)


def max_q_bootstrap(q_online_next: torch.Tensor, q_target_next: torch.Tensor) -> torch.Tensor:
    """max_a' Q_target(s', a'), DQN's bootstrap (Mnih et al., 2015)."""
    return q_target_next.max(dim=1).values


def double_q_bootstrap(q_online_next: torch.Tensor, q_target_next: torch.Tensor) -> torch.Tensor:
    """Q_target(s', argmax_a' Q_online(s', a')), Double DQN (van Hasselt et al., 2016, Eq. 4):
    the online network picks a', the target network values it, so noise in one is not both
    chosen and believed."""
    greedy = q_online_next.argmax(dim=1, keepdim=True)
    return q_target_next.gather(1, greedy).squeeze(1)


def n_step_return(rewards: Sequence[float], gamma: float) -> float:
    """sum_k gamma^k r_(t+k) over the rewards of an n-step window (Sutton and Barto, 7.1)."""
    return float(sum(gamma**k * r for k, r in enumerate(rewards)))


def td_loss(predicted: torch.Tensor, target: torch.Tensor, weights: torch.Tensor) -> torch.Tensor:
    """Squared TD errors, each times its importance weight (all 1 without prioritised replay)."""
    return (weights * (predicted - target).pow(2)).mean()


def image_key(obs: NDArray[np.uint8]) -> bytes:
    """A short digest of an image: identical images, and only they, share it."""
    return hashlib.blake2b(np.ascontiguousarray(obs).tobytes(), digest_size=16).digest()


class CountBonus:
    """Exploration bonus beta / sqrt(N(s')), N counting identical images (Strehl and Littman,
    2008; images hashed as in Tang et al., 2017): a loop that leaves the image as it was
    earns less and less, a new image the full beta."""

    def __init__(self, beta: float):
        self.beta = beta
        self.counts: dict[bytes, int] = {}

    def __call__(self, next_obs: NDArray[np.uint8]) -> float:
        key = image_key(next_obs)
        n = self.counts.get(key, 0) + 1
        self.counts[key] = n
        return self.beta / math.sqrt(n)


@dataclass(frozen=True)
class Transition:
    """One environment step, or an n-step window folded into one (`steps` of them)."""

    obs: NDArray[np.uint8]
    action: int
    reward: float
    next_obs: NDArray[np.uint8]
    terminated: bool
    success: bool
    truncated: bool = False
    steps: int = 1


class NStepBuffer:
    """The last n steps of the current episode, folded into n-step transitions: the window
    from s_t holds r_t ... r_(t+n-1) and ends in s_(t+n), or earlier where the episode ends."""

    def __init__(self, n: int, gamma: float):
        self.n, self.gamma = n, gamma
        self.pending: deque[Transition] = deque()

    def push(self, t: Transition) -> list[Transition]:
        """Add a step; returns the windows that are complete (all of them at an episode end)."""
        self.pending.append(t)
        if t.terminated or t.truncated:
            return self.flush()
        if len(self.pending) < self.n:
            return []
        window = self.fold()
        self.pending.popleft()
        return [window]

    def flush(self) -> list[Transition]:
        """Every pending window, each as long as the steps left allow; the buffer is emptied."""
        out = []
        while self.pending:
            out.append(self.fold())
            self.pending.popleft()
        return out

    def fold(self) -> Transition:
        first, last = self.pending[0], self.pending[-1]
        return Transition(first.obs, first.action,
                          n_step_return([t.reward for t in self.pending], self.gamma),
                          last.next_obs, last.terminated, last.success, last.truncated,
                          steps=len(self.pending))


@dataclass
class ReplayMemory:
    """A ring buffer of (s, a, r, s', terminated, ended, success flag, steps) with uint8 images.

    `ended` is terminated or truncated: Q bootstraps through a cut-off (the state is not
    terminal), but the success flag's episode is over, and counted as a failure. `steps` is
    how many rewards `r` sums (n-step returns): the bootstrap is discounted by gamma^steps.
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
    steps: NDArray[np.int64] = field(init=False)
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
        self.steps = np.ones(self.capacity, dtype=np.int64)

    def add(self, obs: NDArray[np.uint8], action: int, reward: float,
            next_obs: NDArray[np.uint8], terminated: bool, success: bool,
            truncated: bool = False, steps: int = 1) -> int:
        """Store a transition; returns its slot."""
        i = self.pos
        self.obs[i], self.next_obs[i] = obs, next_obs
        self.action[i], self.reward[i] = action, reward
        self.terminated[i], self.success[i] = float(terminated), float(success)
        self.ended[i] = float(terminated or truncated)
        self.steps[i] = steps
        self.pos = (i + 1) % self.capacity
        self.size = min(self.size + 1, self.capacity)
        return i

    def sample(self, n: int, rng: np.random.Generator, beta: float = 1.0
               ) -> tuple[NDArray[np.int64], NDArray[np.float32]]:
        """n slots drawn uniformly, with importance weights (all 1: nothing to correct)."""
        return rng.integers(0, self.size, size=n), np.ones(n, dtype=np.float32)

    def update_priorities(self, idx: NDArray[np.int64], td_errors: NDArray[np.float32]) -> None:
        """Uniform replay keeps no priorities."""


class SumTree:
    """Leaves hold priorities, each inner node the sum of its two children, so drawing a slot
    in proportion to its priority and changing a priority both take O(log n) (Schaul et al.,
    2016, appendix B.2.1). Node 1 is the root; node i has children 2i and 2i + 1; the leaves
    are a power of two, so that slots lie left to right in order of the cumulative sums."""

    def __init__(self, capacity: int):
        self.capacity = 1 << max(capacity - 1, 0).bit_length()
        self.nodes = np.zeros(2 * self.capacity, dtype=np.float64)

    def total(self) -> float:
        return float(self.nodes[1])

    def set(self, slot: int, priority: float) -> None:
        i = slot + self.capacity
        self.nodes[i] = priority
        i //= 2
        while i >= 1:
            self.nodes[i] = self.nodes[2 * i] + self.nodes[2 * i + 1]
            i //= 2

    def get(self, slot: int) -> float:
        return float(self.nodes[slot + self.capacity])

    def find(self, mass: float) -> int:
        """The slot whose share of the cumulative priorities contains `mass` (in [0, total))."""
        i = 1
        while i < self.capacity:
            left = 2 * i
            if mass < self.nodes[left]:
                i = left
            else:
                mass -= self.nodes[left]
                i = left + 1
        return i - self.capacity


@dataclass
class PrioritizedReplayMemory(ReplayMemory):
    """Proportional prioritised replay (Schaul et al., 2016): slot i is drawn with probability
    P(i) = p_i / sum_k p_k, p_i = (|TD error_i| + eps)^alpha, and its loss weighted by
    w_i = (N P(i))^-beta, divided by the batch's largest weight so that weights only shrink."""

    alpha: float = 0.6
    eps: float = 1e-3
    tree: SumTree = field(init=False)
    max_priority: float = 1.0

    def __post_init__(self) -> None:
        super().__post_init__()
        self.tree = SumTree(self.capacity)

    def add(self, obs: NDArray[np.uint8], action: int, reward: float,
            next_obs: NDArray[np.uint8], terminated: bool, success: bool,
            truncated: bool = False, steps: int = 1) -> int:
        """Store a transition with the largest priority yet, so it is replayed at least once."""
        i = super().add(obs, action, reward, next_obs, terminated, success, truncated, steps)
        self.tree.set(i, self.max_priority)
        return i

    def sample(self, n: int, rng: np.random.Generator, beta: float = 1.0
               ) -> tuple[NDArray[np.int64], NDArray[np.float32]]:
        """n slots, one from each of n equal strata of the priority mass, and their weights."""
        total = self.tree.total()
        mass = (np.arange(n) + rng.random(n)) * (total / n)
        idx = np.array([min(self.tree.find(float(m)), self.size - 1) for m in mass],
                       dtype=np.int64)
        prob = np.array([self.tree.get(int(i)) for i in idx]) / total
        weights = (self.size * prob) ** -beta
        return idx, (weights / weights.max()).astype(np.float32)

    def update_priorities(self, idx: NDArray[np.int64], td_errors: NDArray[np.float32]) -> None:
        priorities = (np.abs(td_errors) + self.eps) ** self.alpha
        for i, p in zip(idx, priorities, strict=True):
            self.tree.set(int(i), float(p))
        self.max_priority = max(self.max_priority, float(priorities.max()))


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
        self.memory: ReplayMemory = (
            PrioritizedReplayMemory(self.config.memory_size, obs_shape,
                                    alpha=self.config.per_alpha)
            if self.config.prioritized else ReplayMemory(self.config.memory_size, obs_shape))
        self.n_step = NStepBuffer(self.config.n_step, self.config.gamma)
        self.bonus = CountBonus(self.config.count_bonus) if self.config.count_bonus > 0 else None
        self.bootstrap = double_q_bootstrap if self.config.double else max_q_bootstrap
        self.rng = np.random.default_rng(seed)
        self.epsilon = self.config.epsilon_start
        self.steps = 0
        """Environment steps taken, warm-up included."""
        self.updates = 0
        self.episodes = 0
        """Learning episodes finished (warm-up excluded)."""

    def spec(self) -> dict[str, Any]:
        """Keyword arguments of `build_network("paper-cnn", spec)` for this agent."""
        spec: dict[str, Any] = {"n_actions": self.n_actions, "head": self.config.head,
                                "success_head": self.config.success_head}
        if self.config.dueling:  # only then: agents saved before the dueling head keep their spec
            spec["dueling"] = True
        return spec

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
                   success: torch.Tensor, ended: torch.Tensor | None = None,
                   steps: torch.Tensor | None = None
                   ) -> tuple[torch.Tensor, torch.Tensor | None]:
        """y = r + gamma^steps max_a' Q(s', a'), and (Eq. learning) phi + P(s', argmax_a' Q).

        `r` sums `steps` discounted rewards (n-step returns; 1 step unless given); with
        `double`, the bootstrap is Double DQN's. P stops at the end of an episode, a cut-off
        included (`ended`): with gamma = 1 a loop that does nothing would otherwise be its own
        target and never learn that it fails.
        """
        ended = terminated if ended is None else ended
        discount = (self.config.gamma if steps is None
                    else torch.pow(self.config.gamma, steps.to(torch.float32)))
        with torch.no_grad():
            q_next, p_next = self.net.forward_both(next_obs)
            q_boot = q_next if self.target is None else self.target(next_obs)
            y_q = reward + discount * (1.0 - terminated) * self.bootstrap(q_next, q_boot)
            y_p = None
            if p_next is not None:
                greedy = q_next.argmax(dim=1, keepdim=True)
                y_p = success + (1.0 - ended) * p_next.gather(1, greedy).squeeze(1)
        return y_q, y_p

    def update(self) -> float:
        """One gradient step on a minibatch from the memory; returns the loss."""
        m = self.memory
        idx, w = m.sample(self.config.batch_size, self.rng, beta=self.per_beta())
        weights = torch.from_numpy(w)
        obs, next_obs = to_tensor(m.obs[idx]), to_tensor(m.next_obs[idx])
        action = torch.from_numpy(m.action[idx])[:, None]
        y_q, y_p = self.td_targets(next_obs, torch.from_numpy(m.reward[idx]),
                                   torch.from_numpy(m.terminated[idx]),
                                   torch.from_numpy(m.success[idx]),
                                   torch.from_numpy(m.ended[idx]),
                                   torch.from_numpy(m.steps[idx]))
        q, p = self.net.forward_both(obs, detach_success=True)
        q_taken = q.gather(1, action).squeeze(1)
        loss = td_loss(q_taken, y_q, weights)
        if p is not None and y_p is not None:
            loss = loss + td_loss(p.gather(1, action).squeeze(1), y_p, weights)
        self.optimizer.zero_grad(set_to_none=True)
        loss.backward()
        self.optimizer.step()
        m.update_priorities(idx, (y_q - q_taken).detach().numpy())
        self.updates += 1
        if self.target is not None and self.updates % self.config.target_sync == 0:
            self.target.load_state_dict(self.net.state_dict())
        return float(loss.detach())

    def per_beta(self) -> float:
        """Prioritised replay's importance-weight exponent, annealed to 1 over episodes."""
        c = self.config
        return linear_schedule(c.per_beta, 1.0, c.per_beta_episodes, self.episodes)

    def observe(self, obs: NDArray[np.uint8], action: int, reward: float,
                next_obs: NDArray[np.uint8], terminated: bool, success: bool,
                learn: bool = True, truncated: bool = False) -> float | None:
        """Store a transition (with the count bonus, through the n-step window); when
        learning, decay epsilon and, every `train_every` steps, take a gradient step
        (returning its loss)."""
        if self.bonus is not None:
            reward += self.bonus(next_obs)
        step = Transition(obs, action, reward, next_obs, terminated, success, truncated)
        self.store(self.n_step.push(step))
        self.steps += 1
        if not learn:
            return None
        if self.config.exploration_episodes == 0 and self.config.decay_per == "step":
            self.decay_epsilon()
        if self.steps % self.config.train_every:
            return None
        return self.update()

    def store(self, transitions: list[Transition]) -> None:
        for t in transitions:
            self.memory.add(t.obs, t.action, t.reward, t.next_obs, t.terminated, t.success,
                            t.truncated, t.steps)

    def decay_epsilon(self) -> None:
        self.epsilon = max(self.config.epsilon_min, self.epsilon * self.config.epsilon_decay)

    def end_episode(self) -> None:
        """Count a finished learning episode and move epsilon on by episode, if it does so."""
        self.episodes += 1
        c = self.config
        if c.exploration_episodes > 0:
            self.epsilon = linear_schedule(c.epsilon_start, c.epsilon_min,
                                           c.exploration_episodes, self.episodes)
        elif c.decay_per == "episode":
            self.decay_epsilon()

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
    # The last warm-up episode is left unfinished: its windows end where it stopped.
    agent.store(agent.n_step.flush())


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
        agent.end_episode()
        stats = EpisodeStats(agent.episodes, ret, length, success, agent.epsilon,
                             q0[0].tolist(), None if p0 is None else p0[0].tolist(),
                             length / max(time.perf_counter() - t0, 1e-9), ineffective)
        history.append(stats)
        if on_episode is not None:
            on_episode(stats)
    return history
