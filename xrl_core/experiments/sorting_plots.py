"""Figures of the sorting experiment, like the paper's, with the rollouts' ground truth."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

from xrl_core.envs.sorting import PERFECT_RETURN
from xrl_core.experiments.sorting import smooth

COLOURS = ("tab:green", "tab:purple", "tab:blue", "tab:red")


def _save(fig: Any, path: Path) -> str:
    """Lay out, write and close a figure; the file's name."""
    import matplotlib.pyplot as plt

    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)
    return path.name


def plot_results(summary: dict[str, Any], out: Path) -> list[str]:
    """Figures like the paper's sorting results, plus calibration against the rollouts."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    actions = summary["actions"]
    curves = summary["curves"]
    files = []
    panels: list[tuple[str, str, str, tuple[int, int] | None]] = [
        ("q_values", "Q-values from the initial state", "Q-value", None)]
    panels.append(("introspection", f"introspection-based P (R_T = {summary['r_t']:g})",
                   "probability of success", (0, 1)))
    if curves.get("learning"):
        panels.append(("learning", "learning-based P (success head)", "probability of success",
                       (0, 1)))
    fig, axes = plt.subplots(1, len(panels), figsize=(5 * len(panels), 3.8))
    cks = summary["checkpoints"]
    for ax, (key, title, ylabel, ylim) in zip(np.atleast_1d(axes), panels, strict=True):
        sm = np.array(curves[key]["smoothed"])
        raw = np.array(curves[key]["raw"])
        ep = np.arange(1, len(sm) + 1)
        for i, a in enumerate(actions):
            ax.plot(ep, raw[:, i], color=COLOURS[i], lw=0.5, alpha=0.25)
            ax.plot(ep, sm[:, i], color=COLOURS[i], lw=1.6, label=a)
            if key != "q_values" and cks:
                ax.plot([c["episode"] for c in cks], [c["observed_mean"][i] for c in cks],
                        "o--", color=COLOURS[i], ms=4, lw=0.8, alpha=0.8)
        ax.set_title(title, fontsize=10)
        ax.set_xlabel("episode")
        ax.set_ylabel(ylabel)
        if ylim:
            ax.set_ylim(*ylim)
        ax.grid(alpha=0.3)
    np.atleast_1d(axes)[0].legend(fontsize=8)
    fig.suptitle(f"Sorting task, {summary['agents']} agents, smoothed (Savitzky-Golay 15/3); "
                 "dots: Monte-Carlo success rate", fontsize=10)
    files.append(_save(fig, out / "sorting_results.png"))

    if cks:
        fig, (ax1, ax2) = plt.subplots(1, 2, figsize=(10, 3.8))
        for method, colour in (("introspection", "tab:orange"), ("learning", "tab:cyan")):
            table = summary["calibration"]["all_checkpoints"][method]["reliability"]
            if table:
                ax1.plot([b["mean_predicted"] for b in table], [b["observed"] for b in table],
                         "o-", color=colour, label=method)
            ms = [c[method]["mse"] for c in cks]
            if any(m is not None for m in ms):
                ax2.plot([c["episode"] for c in cks], ms, "o-", color=colour, label=method)
        ax1.plot([0, 1], [0, 1], "k:", lw=0.8)
        ax1.set_xlim(0, 1)
        ax1.set_ylim(0, 1)
        ax1.set_xlabel("predicted probability of success")
        ax1.set_ylabel("Monte-Carlo success rate")
        ax1.set_title("reliability (all checkpoints)", fontsize=10)
        ax2.set_xlabel("episode")
        ax2.set_ylabel("MSE against rollouts")
        ax2.set_title("calibration during training", fontsize=10)
        for ax in (ax1, ax2):
            ax.grid(alpha=0.3)
            ax.legend(fontsize=8)
        files.append(_save(fig, out / "sorting_calibration.png"))

    fig, ax = plt.subplots(figsize=(5, 3.5))
    ep = np.arange(1, len(summary["return"]["raw"]) + 1)
    ax.plot(ep, summary["return"]["raw"], color="0.7", lw=0.6)
    ax.plot(ep, summary["return"]["smoothed"], color="k", lw=1.5, label="return")
    rate = np.clip(smooth(np.array(summary["success_rate"])), 0, 1)
    ax.plot(ep, rate, color="tab:green", label="success rate")
    ax.axhline(PERFECT_RETURN, color="k", ls=":", lw=0.8)
    ax.set_xlabel("episode")
    ax.set_title("learning curve (mean over agents)", fontsize=10)
    ax.legend(fontsize=8)
    ax.grid(alpha=0.3)
    files.append(_save(fig, out / "sorting_learning.png"))
    return files
