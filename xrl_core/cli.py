"""The core's commands: reproduce the paper's experiments, train agents.

Hyperparameter flags come from the config dataclasses (xrl_core.cli_options). The `xrl`
command adds the service's commands to these (service/cli.py); this module never imports
the service. Heavy imports stay inside the commands, so `xrl --help` is quick.
"""

from __future__ import annotations

from pathlib import Path

import typer

from xrl_core.agents.config import DQNConfig, SarsaConfig
from xrl_core.cli_options import config_options
from xrl_core.experiments.config import SortingSettings

app = typer.Typer(help="Explanations of RL agents as probabilities of success.",
                  no_args_is_help=True, add_completion=False)
reproduce_app = typer.Typer(help="Reproduce the paper's experiments.", no_args_is_help=True)
train_app = typer.Typer(help="Train agents.", no_args_is_help=True)
app.add_typer(reproduce_app, name="reproduce")
app.add_typer(train_app, name="train")

DQN_ALIASES = {"warmup_steps": "--warmup", "memory_size": "--memory"}
"""The sorting commands' short names for two DQNConfig fields."""

SORTING_NEEDS = ("torch", "safetensors", "mujoco", "scipy")
"""What the sorting task's DQN, its simulator and its curves import (the `train` extra)."""


def needs(command: str, *modules: str) -> None:
    """End `command` with one line naming the extra to install when one of `modules` (keys of
    xrl_core.extras.EXTRAS) is missing."""
    from xrl_core.extras import MissingExtra, require

    try:
        require(command, *modules)
    except MissingExtra as e:
        typer.echo(str(e), err=True)
        raise typer.Exit(1) from None


@reproduce_app.command("navigation")
@config_options("config", SarsaConfig)
def reproduce_navigation(
    config: SarsaConfig,
    agents: int = typer.Option(20, min=1, help="Independent agents averaged over."),
    episodes: int = typer.Option(300, min=1, help="Learning episodes per agent."),
    seed: int = typer.Option(0, help="Seed of the whole run."),
    sigma: list[float] = typer.Option(  # noqa: B008
        [], help="Stochasticity to run instead of the paper's 0 and 0.1 (repeatable)."
    ),
    out: Path = typer.Option(Path("out/navigation"), help="Folder for JSON, Markdown, PNGs."),  # noqa: B008
    plots: bool = typer.Option(True, help="Write the PNG figures."),
    repeats: int = typer.Option(1, min=1, help="Also run this many seeds for the MSE spread."),
) -> None:
    """Run the navigation experiment (deterministic and stochastic) and write its results."""
    from xrl_core.experiments.navigation import reproduce

    results = reproduce(agents=agents, episodes=episodes, seed=seed, sigmas=sigma or None,
                        out=out, plots=plots, repeats=repeats, config=config)
    for name, r in results.items():
        typer.echo(f"{name}: {r['elapsed_s']:.2f} s, final P from room 0: {r['final']}")
    typer.echo(f"wrote {out}")


@train_app.command("navigation")
@config_options("config", SarsaConfig)
def train_navigation_agent(
    config: SarsaConfig,
    sigma: float = typer.Option(0.0, min=0.0, max=1.0, help="Transition stochasticity."),
    episodes: int = typer.Option(300, min=1, help="Learning episodes."),
    seed: int = typer.Option(0, help="Seed."),
    out: Path = typer.Option(Path("out/navigation-agent.json"), help="Tables as JSON."),  # noqa: B008
) -> None:
    """Train one navigation agent; write its Q-table, P-table and memory counts as JSON."""
    import json

    from xrl_core.experiments.navigation import train_navigation

    tables = train_navigation(sigma, episodes, seed, config)
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text(json.dumps({"sigma": sigma, "episodes": episodes, "seed": seed,
                               **{k: v.tolist() for k, v in tables.items()}}))
    typer.echo(f"wrote {out}")


@train_app.command("sorting")
@config_options("config", DQNConfig, aliases=DQN_ALIASES)
def train_sorting_agents(
    config: DQNConfig,
    agents: int = typer.Option(1, min=1, help="Independent agents to train."),
    episodes: int = typer.Option(300, min=1, help="Learning episodes per agent."),
    seed: int = typer.Option(0, help="Seed of the whole run."),
    out: Path = typer.Option(Path("out/sorting-agents"), help="Folder, one subfolder per agent."),  # noqa: B008
) -> None:
    """Train DQN agents on xrl/ObjectSorting-v0; save agent.json + weights.safetensors each."""
    needs("xrl train sorting", *SORTING_NEEDS)
    from xrl_core.experiments.progress import RichReporter
    from xrl_core.experiments.sorting import agent_folder, train_agents

    with RichReporter(agents) as reporter:
        results = train_agents(agents, episodes, seed, out, config, reporter)
    for r in results:
        last = r["history"][-max(1, episodes // 10):]
        rate = sum(h["success"] for h in last) / len(last)
        typer.echo(f"agent {r['index']}: {r['elapsed_s']:.0f} s, {r['env_steps']} env steps, "
                   f"success rate over the last {len(last)} episodes {rate:.2f} "
                   f"-> {agent_folder(out, r['index'], nested=False)}")


@reproduce_app.command("sorting")
# --r-t sets both R^T: the estimate's in the results and the one saved with each agent.
@config_options("settings", SortingSettings, exclude={"dqn.r_t"},
                aliases={f"dqn.{k}": v for k, v in DQN_ALIASES.items()})
def reproduce_sorting(
    settings: SortingSettings,
    agents: int = typer.Option(10, min=1, help="Independent agents averaged over."),
    seed: int = typer.Option(0, help="Seed of the whole run."),
    out: Path = typer.Option(Path("out/sorting"), help="Folder for JSON, PNGs and agents."),  # noqa: B008
    plots: bool = typer.Option(True, help="Write the PNG figures."),
    workers: int = typer.Option(1, min=1, help="Agents trained at a time (processes)."),
) -> None:
    """Run (or resume) the sorting experiment; quick: --agents 2 --episodes 20."""
    needs("xrl reproduce sorting", *SORTING_NEEDS)
    from dataclasses import replace

    from xrl_core.experiments.progress import RichReporter
    from xrl_core.experiments.sorting import reproduce

    settings = replace(settings, dqn=replace(settings.dqn, r_t=settings.r_t))
    episodes = settings.episodes
    with RichReporter(agents) as reporter:
        summary = reproduce(agents=agents, episodes=episodes, seed=seed, out=out,
                            settings=settings, reporter=reporter, plots=plots,
                            workers=workers)
    s = summary["summary"]
    typer.echo(f"{agents} agents x {episodes} episodes: {s['elapsed_s']:.0f} s "
               f"({s['rollout_s']:.0f} s of rollouts), {s['env_steps']} env steps")
    typer.echo("final P (introspection) from the initial state: " + ", ".join(
        f"{a} {p:.2f}" for a, p in s["p_introspection_final"].items()))
    cal = summary["calibration"]["final"]
    typer.echo("final MSE against rollouts: " + ", ".join(
        f"{m} {c['mse']:.3f}" for m, c in cal.items() if c["mse"] is not None))
    typer.echo(f"wrote {out / 'sorting_results.json'}")


if __name__ == "__main__":
    app()
