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
    repeats: int = typer.Option(1, min=1, help="Also run this many seeds for the MSE spread."),
) -> None:
    """Run the navigation experiment (deterministic and stochastic) and write its results."""
    from xrl_core.experiments.navigation import reproduce

    results = reproduce(agents=agents, episodes=episodes, seed=seed,
                        sigmas=sigma or None, out=out, plots=plots, repeats=repeats)
    for name, r in results.items():
        typer.echo(f"{name}: {r['elapsed_s']:.2f} s, final P from room 0: {r['final']}")
    typer.echo(f"wrote {out}")


# --- The service (issue #3): serve, db, export-openapi, train/register navigation. ---------
# Imports stay inside the functions: `xrl_core` imports without the web and database stack.

db_app = typer.Typer(help="The service's database: migrations.", no_args_is_help=True)
register_app = typer.Typer(help="Register trained agents in the service's registry.",
                           no_args_is_help=True)
app.add_typer(db_app, name="db")
app.add_typer(register_app, name="register")


@app.command("serve")
def serve(
    host: str = typer.Option("127.0.0.1", help="Address to bind; another than 127.0.0.1 "
                             "needs API keys (XRL_API_KEYS)."),
    port: int = typer.Option(8000, help="Port to bind."),
    demo: bool = typer.Option(False, help="Migrate the database and register the demo "
                              "navigation agents (trained on first start) if absent."),
    workers: int = typer.Option(1, min=1, help="Worker processes."),
    database_url: str = typer.Option("", help="Overrides XRL_DATABASE_URL."),
) -> None:
    """Start the HTTP service (FastAPI on uvicorn; several workers share the port)."""
    import os

    from service.settings import LOOPBACK, get_settings

    if database_url:
        os.environ["XRL_DATABASE_URL"] = database_url
        get_settings.cache_clear()
    settings = get_settings()
    if settings.local_mode and host not in LOOPBACK:
        typer.echo(f"refusing to serve on {host} without API keys: set XRL_API_KEYS "
                   "(comma-separated) or serve on 127.0.0.1 (local mode)", err=True)
        raise typer.Exit(2)
    from service.observability import configure_logging

    configure_logging(settings.log_format)
    if workers > 1 and not os.environ.get("PROMETHEUS_MULTIPROC_DIR"):
        import tempfile

        # Each worker writes its metrics here; /metrics sums them (service.observability).
        os.environ["PROMETHEUS_MULTIPROC_DIR"] = tempfile.mkdtemp(prefix="xrl-metrics-")
    if demo:
        from service import db
        from service.demo import ensure_demo_agents

        db.upgrade(settings.database_url)
        engine = db.make_engine(settings.database_url)
        with db.session_factory(engine)() as session:
            added = ensure_demo_agents(session)
        engine.dispose()
        typer.echo(f"demo agents registered: {', '.join(added)}" if added
                   else "demo agents already registered")
    elif not settings.auto_migrate:
        from service import db

        engine = db.make_engine(settings.database_url)
        try:
            db.check_migrated(engine, db.head_revision(settings.database_url))
        except db.DatabaseBehind as e:
            typer.echo(f"not starting: {e}", err=True)
            raise typer.Exit(1) from e
        finally:
            engine.dispose()
    if settings.local_mode:
        typer.echo(f"local mode: no API keys configured, serving on {host} only")
    typer.echo(f"xrl-explain on http://{host}:{port} (docs at http://{host}:{port}/docs), "
               f"database {settings.database_url}")
    from service import serving

    status = serving.serve("service.main:create_app", host, port, workers, settings.log_format)
    if status:
        raise typer.Exit(status)


@db_app.command("upgrade")
def db_upgrade(revision: str = typer.Argument("head", help="Target revision.")) -> None:
    """Migrate the database (XRL_DATABASE_URL) to the newest schema."""
    from service import db
    from service.settings import get_settings

    url = get_settings().database_url
    db.upgrade(url, revision)
    typer.echo(f"{url} is at revision {db.current_revision(db.make_engine(url))}")


@db_app.command("current")
def db_current() -> None:
    """Print the database's schema revision and the newest one."""
    from service import db
    from service.settings import get_settings

    url = get_settings().database_url
    typer.echo(f"current: {db.current_revision(db.make_engine(url))}, "
               f"head: {db.head_revision(url)}")


@app.command("export-openapi")
def export_openapi(
    out: Path = typer.Option(Path("openapi/openapi.json"), help="Where to write the spec."),  # noqa: B008
) -> None:
    """Write the service's OpenAPI document (the SDK is generated from it)."""
    from service.openapi import write_openapi

    write_openapi(out)
    typer.echo(f"wrote {out}")


@train_app.command("navigation")
def train_navigation_agent(
    sigma: float = typer.Option(0.0, min=0.0, max=1.0, help="Transition stochasticity."),
    episodes: int = typer.Option(300, min=1, help="Learning episodes."),
    seed: int = typer.Option(0, help="Seed."),
    out: Path = typer.Option(Path("out/navigation-agent.json"), help="Tables as JSON."),  # noqa: B008
) -> None:
    """Train one navigation agent; write its Q-table, P-table and memory counts as JSON."""
    import json

    from service.demo import train_navigation

    tables = train_navigation(sigma, episodes, seed)
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text(json.dumps({"sigma": sigma, "episodes": episodes, "seed": seed,
                               **{k: v.tolist() for k, v in tables.items()}}))
    typer.echo(f"wrote {out}")


@register_app.command("navigation")
def register_navigation_agent(
    name: str = typer.Option("navigation-deterministic", help="Agent name."),
    sigma: float = typer.Option(0.0, min=0.0, max=1.0, help="Transition stochasticity."),
    episodes: int = typer.Option(300, min=1, help="Learning episodes, when training here."),
    seed: int = typer.Option(0, help="Seed, when training here."),
    tables: Path | None = typer.Option(None, help="Tables from `xrl train navigation` "  # noqa: B008
                                       "(default: train now)."),
) -> None:
    """Register a navigation agent (a new version, aliased `production`) in the database."""
    import json

    import numpy as np

    from service import db
    from service.demo import register_navigation
    from service.settings import get_settings

    url = get_settings().database_url
    engine = db.make_engine(url)
    db.check_migrated(engine, db.head_revision(url))
    loaded = None
    if tables is not None:
        raw = json.loads(tables.read_text())
        loaded = {k: np.asarray(raw[k]) for k in ("q_table", "p_table", "t_total", "t_success")}
        sigma = float(raw.get("sigma", sigma))
    with db.session_factory(engine)() as session:
        number = register_navigation(session, name, sigma, episodes, seed, loaded)
    typer.echo(f"registered {name} version {number} (alias production) in {url}")



# --- The sorting task (issue #4): train and reproduce. Imports stay inside the functions. ---


@train_app.command("sorting")
def train_sorting_agents(
    agents: int = typer.Option(1, min=1, help="Independent agents to train."),
    episodes: int = typer.Option(300, min=1, help="Learning episodes per agent."),
    seed: int = typer.Option(0, help="Seed of the whole run."),
    head: str = typer.Option("softmax", help="Q head: softmax (the paper's) or linear."),
    warmup: int = typer.Option(1000, min=0, help="Random actions filling the replay memory."),
    max_steps: int = typer.Option(100, min=18, help="Episode step cap."),
    memory: int = typer.Option(128, min=1, help="Replay memory size (the paper's 128)."),
    epsilon_min: float = typer.Option(0.0, min=0.0, max=1.0, help="Floor of epsilon."),
    target_sync: int = typer.Option(0, min=0, help="Target-network sync period; 0: none."),
    train_every: int = typer.Option(1, min=1, help="Environment steps per gradient step."),
    out: Path = typer.Option(Path("out/sorting-agents"), help="Folder, one subfolder per agent."),  # noqa: B008
) -> None:
    """Train DQN agents on xrl/ObjectSorting-v0; save agent.json + weights.safetensors each."""
    from xrl_core.agents.dqn import DQNConfig
    from xrl_core.experiments.sorting import RichReporter, agent_folder, train_agents

    config = DQNConfig(head=head, warmup_steps=warmup, max_steps=max_steps, memory_size=memory,
                       epsilon_min=epsilon_min, target_sync=target_sync,
                       train_every=train_every)
    with RichReporter(agents) as reporter:
        results = train_agents(agents, episodes, seed, out, config, reporter)
    for r in results:
        last = r["history"][-max(1, episodes // 10):]
        rate = sum(h["success"] for h in last) / len(last)
        typer.echo(f"agent {r['index']}: {r['elapsed_s']:.0f} s, {r['env_steps']} env steps, "
                   f"success rate over the last {len(last)} episodes {rate:.2f} "
                   f"-> {agent_folder(out, r['index'], nested=False)}")


@reproduce_app.command("sorting")
def reproduce_sorting(
    agents: int = typer.Option(10, min=1, help="Independent agents averaged over."),
    episodes: int = typer.Option(300, min=1, help="Learning episodes per agent."),
    seed: int = typer.Option(0, help="Seed of the whole run."),
    checkpoint_every: int = typer.Option(50, min=0, help="Episodes between rollout checks."),
    eval_states: int = typer.Option(3, min=0, help="Start states checked by rollouts."),
    rollouts: int = typer.Option(10, min=1, help="Monte-Carlo rollouts per state and action."),
    rollout_epsilon: float = typer.Option(0.05, min=0.0, max=1.0,
                                          help="Exploration of the rolled-out policy."),
    r_t: float = typer.Option(3.0, help="R_T of the introspection estimate."),
    head: str = typer.Option("softmax", help="Q head: softmax (the paper's) or linear."),
    warmup: int = typer.Option(1000, min=0, help="Random actions filling the replay memory."),
    memory: int = typer.Option(128, min=1, help="Replay memory size (the paper's 128)."),
    epsilon_min: float = typer.Option(0.0, min=0.0, max=1.0, help="Floor of epsilon."),
    target_sync: int = typer.Option(0, min=0, help="Target-network sync period; 0: none."),
    train_every: int = typer.Option(1, min=1, help="Environment steps per gradient step."),
    out: Path = typer.Option(Path("out/sorting"), help="Folder for JSON, PNGs and agents."),  # noqa: B008
    plots: bool = typer.Option(True, help="Write the PNG figures."),
    workers: int = typer.Option(1, min=1, help="Agents trained at a time (processes)."),
) -> None:
    """Run (or resume) the sorting experiment; quick: --agents 2 --episodes 20."""
    from xrl_core.agents.dqn import DQNConfig
    from xrl_core.experiments.sorting import RichReporter, SortingSettings, reproduce

    settings = SortingSettings(episodes=episodes, checkpoint_every=checkpoint_every,
                               eval_states=eval_states, rollouts=rollouts,
                               rollout_epsilon=rollout_epsilon, r_t=r_t,
                               dqn=DQNConfig(head=head, warmup_steps=warmup, r_t=r_t,
                                             memory_size=memory, epsilon_min=epsilon_min,
                                             target_sync=target_sync,
                                             train_every=train_every))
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
