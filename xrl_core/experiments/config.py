"""The experiments' settings besides the agents' hyperparameters (xrl_core.agents.config).

Each field is also a flag of the command that runs the experiment (xrl_core.cli_options), so
this module imports nothing heavy.
"""

from __future__ import annotations

from dataclasses import dataclass, field

from xrl_core.agents.config import DQNConfig


@dataclass(frozen=True)
class SortingSettings:
    """What a sorting run does besides training: checkpoints and their rollouts."""

    episodes: int = field(default=300, metadata={"min": 1})
    """Learning episodes per agent (after the warm-up)."""
    checkpoint_every: int = field(default=50, metadata={"min": 0})
    """Episodes between rollout checkpoints (also after warm-up and at the end); 0: none."""
    eval_states: int = field(default=3, metadata={"min": 0})
    """Start states (fixed seeds) the rollouts are run from at each checkpoint."""
    rollouts: int = field(default=10, metadata={"min": 1})
    """Monte-Carlo rollouts per (state, action)."""
    rollout_epsilon: float = field(default=0.05, metadata={"min": 0.0, "max": 1.0})
    """Exploration of the rolled-out policy (0 makes every rollout identical)."""
    r_t: float = DQNConfig.r_t
    """R^T of the introspection estimate, in the results and saved with each agent."""
    dqn: DQNConfig = field(default_factory=DQNConfig)
    """The agents' hyperparameters (their flags are DQNConfig's)."""
