"""The agents' hyperparameters: typed dataclasses, one docstring per field, saved with agents.

Each field is also a flag of the `xrl` commands that train the agent: its docstring is the
flag's help and its `metadata` the flag's bounds (xrl_core.cli_options). This module imports
nothing heavy, so the command line is built without torch.
"""

from __future__ import annotations

from dataclasses import dataclass, field


@dataclass(frozen=True)
class SarsaConfig:
    """Hyperparameters of the navigation agents (section 5)."""

    alpha: float = field(default=0.3, metadata={"min": 0.0, "max": 1.0})
    """Learning rate of both the Q-table and the P-table."""
    gamma: float = field(default=0.9, metadata={"min": 0.0, "max": 1.0})
    """Discount factor of the Q-table (the P-table uses gamma = 1)."""
    tau: float = field(default=0.25, metadata={"min": 1e-6})
    """Softmax temperature."""
    max_steps: int = field(default=100, metadata={"min": 1})
    """Steps after which an episode is cut off and counted as a failure."""


@dataclass(frozen=True)
class DQNConfig:
    """Hyperparameters of the sorting agents (section 5), saved with every trained agent.

    Each field is also a flag of `xrl train sorting` and `xrl reproduce sorting`: its docstring
    is the flag's help, `metadata` its bounds (xrl_core.cli_options).
    """

    head: str = "softmax"
    """Q output layer: "softmax" as in the paper (Q in (0, 1)) or "linear"."""
    success_head: bool = True
    """Learn P-values beside Q (the learning-based approach with function approximation)."""
    memory_size: int = field(default=128, metadata={"min": 1})
    """Experience-replay capacity M, in transitions (the paper's 128)."""
    warmup_steps: int = field(default=1000, metadata={"min": 0})
    """Random actions taken first, to fill the replay memory, before any learning."""
    # The paper does not say; 8 with a step every environment step replays 8 transitions per
    # step, as standard DQN's 32 every 4 steps does, at a quarter of the cost of 32 per step.
    batch_size: int = field(default=8, metadata={"min": 1})
    """Transitions per gradient step, drawn uniformly from the memory."""
    # The paper does not say; 1 is the Keras recipe it follows, and with epsilon decaying every
    # step fewer updates leave epsilon near 0 before the network has learned anything.
    train_every: int = field(default=1, metadata={"min": 1})
    """Environment steps per gradient step."""
    epsilon_start: float = field(default=1.0, metadata={"min": 0.0, "max": 1.0})
    """Initial exploration rate of epsilon-greedy action selection."""
    epsilon_decay: float = field(default=0.9995, metadata={"min": 0.0, "max": 1.0})
    """Factor applied to epsilon after every learning step (or episode, see decay_per)."""
    decay_per: str = "step"
    """When epsilon decays: after every "step" or every "episode" (the paper does not say)."""
    epsilon_min: float = field(default=0.0, metadata={"min": 0.0, "max": 1.0})
    """Lower bound on epsilon (the paper gives none)."""
    lr: float = field(default=0.001, metadata={"min": 0.0})
    """Adam learning rate, shared by the Q and the P heads."""
    gamma: float = field(default=0.9, metadata={"min": 0.0, "max": 1.0})
    """Discount factor of Q (the P head uses gamma = 1)."""
    # The paper mentions no target network.
    target_sync: int = field(default=0, metadata={"min": 0})
    """Gradient steps between target-network copies; 0: bootstrap from the online network."""
    # The remedies below are the standard DQN improvements (docs/sorting.md, "Remedies"); each
    # default is the paper's behaviour, so an agent saved before they existed loads unchanged.
    double: bool = False
    """Double DQN targets: the online network picks a', the target network values it."""
    n_step: int = field(default=1, metadata={"min": 1})
    """Steps summed in each TD target (n-step returns); 1: one-step Q-learning, as the paper."""
    dueling: bool = False
    """Dueling head: Q = V + A - mean(A), a state value and zero-mean advantages."""
    prioritized: bool = False
    """Prioritised replay: sampling in proportion to |TD error|^per_alpha, importance weights."""
    per_alpha: float = field(default=0.6, metadata={"min": 0.0})
    """Prioritised replay: how strongly priorities skew sampling (0: uniform)."""
    per_beta: float = field(default=0.4, metadata={"min": 0.0, "max": 1.0})
    """Prioritised replay: importance-weight exponent at the start, annealed to 1."""
    per_beta_episodes: int = field(default=300, metadata={"min": 1})
    """Prioritised replay: learning episodes over which per_beta rises linearly to 1."""
    exploration_episodes: int = field(default=0, metadata={"min": 0})
    """Episodes over which epsilon falls linearly to epsilon_min; 0: decay by epsilon_decay."""
    count_bonus: float = field(default=0.0, metadata={"min": 0.0})
    """Count bonus beta / sqrt(N(s')) on Q's reward, N counting identical images; 0: none."""
    r_t: float = 3.0
    """R^T of the introspection-based estimate: the return of a perfect episode."""
    max_steps: int = field(default=100, metadata={"min": 18})
    """Episode step cap of the environment (truncation, counted as a failure)."""
    # More threads pay only on cores that no other process is using.
    threads: int = field(default=1, metadata={"min": 1})
    """torch intra-op threads."""
