"""Agents: tabular SARSA (vectorised over agents) and DQN (torch)."""
