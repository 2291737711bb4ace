"""The `xrl` command line: reproduce the paper, train agents, run the service."""

from __future__ import annotations

from pathlib import Path

import typer

app = typer.Typer(help="Explanations of RL agents as probabilities of success.",
                  no_args_is_help=True, add_completion=False)
reproduce_app = typer.Typer(help="Reproduce the paper's experiments.", no_args_is_help=True)
train_app = typer.Typer(help="Train agents.", no_args_is_help=True)
app.add_typer(reproduce_app, name="reproduce")
app.add_typer(train_app, name="train")


@reproduce_app.command("navigation")
def reproduce_navigation(
    agents: int = typer.Option(20, min=1, help="Independent agents averaged over."),
    episodes: int = typer.Option(300, min=1, help="Learning episodes per agent."),
    seed: int = typer.Option(0, help="Seed of the whole run."),
    sigma: list[float] = typer.Option(  # noqa: B008
        [], help="Stochasticity to run instead of the paper's 0 and 0.1 (repeatable)."
    ),
    out: Path = typer.Option(Path("out/navigation"), help="Folder for JSON, Markdown, PNGs."),  # noqa: B008
    plots: bool = typer.Option(True, help="Write the PNG figures."),
) -> None:
    """Run the navigation experiment (deterministic and stochastic) and write its results."""
    from xrl_core.experiments.navigation import reproduce

    results = reproduce(agents=agents, episodes=episodes, seed=seed,
                        sigmas=sigma or None, out=out, plots=plots)
    for name, r in results.items():
        typer.echo(f"{name}: {r['elapsed_s']:.2f} s, final P from room 0: {r['final']}")
    typer.echo(f"wrote {out}")


if __name__ == "__main__":
    app()
