"""The `xrl` command: the core's commands (reproduce, train) and the service's (serve, db,
register, export-openapi).

Service imports stay inside the commands, so `xrl --help` and the core's commands start
without the web and database stack.
"""

from __future__ import annotations

from pathlib import Path

import typer

from xrl_core.cli import app as core_app

app = typer.Typer(help="Explanations of RL agents as probabilities of success.",
                  no_args_is_help=True, add_completion=False)
app.registered_groups += core_app.registered_groups
app.registered_commands += core_app.registered_commands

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
    if workers > 1 and not os.environ.get("PROMETHEUS_MULTIPROC_DIR"):
        import tempfile

        # Each worker writes its metrics here; /metrics sums them (service.runtime.observability).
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

        if problem := db.serve_problem(settings.database_url):  # one line, no traceback
            typer.echo(f"not starting: {problem}", err=True)
            raise typer.Exit(1)
    if settings.local_mode:
        typer.echo(f"local mode: no API keys configured, serving on {host} only")
    from service.db import masked_url

    typer.echo(f"xrl-explain on http://{host}:{port} (docs at http://{host}:{port}/docs), "
               f"database {masked_url(settings.database_url)}")
    from service.runtime import serving

    status = serving.serve("service.app:create_app", host, port, workers, settings.log_format,
                           access_log=settings.access_log)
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


if __name__ == "__main__":
    app()
