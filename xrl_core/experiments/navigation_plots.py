"""Figures of the navigation experiment, like the paper's panels, with exact truth drawn in."""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING, Any

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from xrl_core.envs.navigation import ACTIONS  # noqa: E402

if TYPE_CHECKING:
    from xrl_core.experiments.navigation import NavigationRun

COLOURS = {"left": "tab:red", "right": "tab:blue", "stay": "tab:green"}


def _panel(ax: Any, curves: np.ndarray, title: str, ylabel: str,
           truth: np.ndarray | None = None, ylim: tuple[float, float] | None = (0, 1.05)) -> None:
    episodes = np.arange(1, len(curves) + 1)
    for i, a in enumerate(ACTIONS):
        ax.plot(episodes, curves[:, i], color=COLOURS[a], label=f"a_{a[0].upper()}", lw=1.2)
        if truth is not None:
            ax.plot(episodes, truth[:, i], color=COLOURS[a], ls="--", lw=0.9, alpha=0.8)
    ax.set_title(title, fontsize=10)
    ax.set_xlabel("episode")
    ax.set_ylabel(ylabel)
    if ylim:
        ax.set_ylim(*ylim)
    ax.grid(alpha=0.3)


def plot_scenario(run: NavigationRun, result: dict[str, Any], path: Path) -> None:
    """Q-values, distance n, noisy control, and the three estimators (+ normalised), room 0."""
    assert run.exact is not None
    exact = run.exact.mean(axis=1)
    memory = run.memory.mean(axis=1)
    rng = np.random.default_rng(0)
    noisy = memory * rng.normal(1.0, 0.2, size=memory.shape)
    from xrl_core.experiments.navigation import R_T
    from xrl_core.success import estimated_distance

    # n of the agent-averaged Q; Q <= 0 (nothing learnt yet) has no distance and is not drawn.
    distance = estimated_distance(run.q.mean(axis=1), R_T, run.config.gamma)
    distance[~np.isfinite(distance)] = np.nan
    fig, axes = plt.subplots(2, 4, figsize=(17, 7.5))
    _panel(axes[0, 0], run.q.mean(axis=1), "(a) Q-values", "Q(s0, a)", ylim=None)
    _panel(axes[0, 1], distance, "(b) estimated distance n", "actions",
           ylim=None)
    _panel(axes[0, 2], noisy, "(c) noisy control (memory x N(1, 0.2))", "P_s", exact,
           ylim=(0, 1.4))
    _panel(axes[0, 3], run.normalised.mean(axis=1),
           "(g) introspection, normalised Q", "P_s", exact)
    _panel(axes[1, 0], memory, "(d) memory-based", "P_s", exact)
    _panel(axes[1, 1], run.learning.mean(axis=1), "(e) learning-based", "P_s", exact)
    _panel(axes[1, 2], run.introspection.mean(axis=1), "(f) introspection-based", "P_s", exact)
    success = run.success.mean(axis=1)
    axes[1, 3].plot(np.arange(1, len(success) + 1), success, color="k", lw=1)
    axes[1, 3].set_title("success rate of the episodes", fontsize=10)
    axes[1, 3].set_xlabel("episode")
    axes[1, 3].set_ylim(0, 1.05)
    axes[1, 3].grid(alpha=0.3)
    axes[0, 0].legend(loc="lower right", fontsize=8)
    fig.suptitle(f"Navigation, sigma = {run.sigma:g}: from room 0, averaged over "
                 f"{run.q.shape[1]} agents (dashed: exact probability of success)")
    fig.tight_layout()
    fig.savefig(path, dpi=90)
    plt.close(fig)


def plot_correlation(result: dict[str, Any], name: str, path: Path) -> None:
    """The Pearson correlation matrix of the 12 curves (method x action)."""
    labels = result["pearson"]["labels"]
    matrix = np.array(result["pearson"]["matrix"])
    fig, ax = plt.subplots(figsize=(7, 6))
    im = ax.imshow(matrix, vmin=-1, vmax=1, cmap="RdBu_r")
    ax.set_xticks(range(len(labels)), labels, rotation=90)
    ax.set_yticks(range(len(labels)), labels)
    for i in range(len(labels)):
        for j in range(len(labels)):
            ax.text(j, i, f"{matrix[i, j]:.2f}", ha="center", va="center", fontsize=6)
    fig.colorbar(im, ax=ax)
    ax.set_title(f"Pearson correlation, {name}")
    fig.tight_layout()
    fig.savefig(path, dpi=90)
    plt.close(fig)
