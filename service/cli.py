"""The `xrl` command: the core's commands (reproduce, train) and the service's (serve, db,
register, export-openapi).

Service imports stay inside the commands, so `xrl --help` and the core's commands start
without the web and database stack.
"""

from __future__ import annotations

import contextlib
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import typer

from service.studies.cli import app as study_app
from xrl_core.cli import app as core_app
from xrl_core.cli import needs

app = typer.Typer(help="Explanations of RL agents as probabilities of success.",
                  no_args_is_help=True, add_completion=False)
app.registered_groups += core_app.registered_groups
app.registered_commands += core_app.registered_commands

db_app = typer.Typer(help="The service's database: migrations, statement expiry.",
                      no_args_is_help=True)
register_app = typer.Typer(help="Register trained agents in the service's registry.",
                           no_args_is_help=True)
convert_app = typer.Typer(help="Trained Q-networks into ONNX, with probes (client side).",
                          no_args_is_help=True)
app.add_typer(db_app, name="db")
app.add_typer(register_app, name="register")
app.add_typer(convert_app, name="convert")
app.add_typer(study_app, name="study")


@contextlib.contextmanager
def database(migrated: bool = True, failing: str = "") -> Iterator[tuple[str, Any]]:
    """The settings' database as (url, engine), checked to be at the newest schema when
    `migrated`; one that cannot be reached or is behind ends the command with one line (after
    `failing`, e.g. "not starting: ")."""
    from sqlalchemy.exc import OperationalError, SQLAlchemyError

    from service import db

    url = service_settings().database_url
    try:
        engine = db.make_engine(url)
    except (SQLAlchemyError, OSError) as e:  # not a URL of a database SQLAlchemy knows
        typer.echo(f"{failing}{db.unreachable(url, e)}", err=True)
        raise typer.Exit(1) from None
    try:
        if migrated:
            db.check_migrated(engine, db.head_revision(url))
        yield url, engine
    except db.DatabaseBehind as e:
        typer.echo(f"{failing}{e}", err=True)
        raise typer.Exit(1) from None
    except (OperationalError, OSError) as e:
        typer.echo(f"{failing}{db.unreachable(url, e)}", err=True)
        raise typer.Exit(1) from None
    finally:
        engine.dispose()


def service_settings() -> Any:
    """The service's settings from the environment; a wrong value ends the command with a
    line per error that names its variable (passwords masked), not a traceback."""
    from pydantic import ValidationError

    from service.db import mask_passwords
    from service.settings import get_settings

    try:
        return get_settings()
    except ValidationError as e:
        for error in e.errors():
            name = "XRL_" + "_".join(str(part) for part in error["loc"]).upper()
            typer.echo(mask_passwords(f"{name}: {error['msg']} (got {error.get('input')!r})"),
                       err=True)
        raise typer.Exit(2) from None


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
    settings = service_settings()
    from service.keys import KeyFileError, KeyRing

    try:  # every worker reads the keys again; a mistake is one line here, before any starts
        KeyRing.of(settings.api_keys, settings.api_keys_file)
    except KeyFileError as e:
        typer.echo(f"not starting: {e}", err=True)
        raise typer.Exit(2) from None
    if settings.local_mode and host not in LOOPBACK:
        typer.echo(f"refusing to serve on {host} without API keys: set XRL_API_KEYS "
                   "(comma-separated) or XRL_API_KEYS_FILE, or serve on 127.0.0.1 (local mode)",
                   err=True)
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
        with database(failing="not starting: "):  # reachable and migrated, or one line
            pass
    if settings.local_mode:
        typer.echo(f"local mode: no API keys configured, serving on {host} only")
    from service.db import masked_url

    typer.echo(f"xrl-explain on http://{host}:{port} (docs at http://{host}:{port}/docs), "
               f"database {masked_url(settings.database_url)}")
    from service.runtime import serving

    status = serving.serve("service.app:create_app", host, port, workers, settings.log_format,
                           access_log=settings.access_log, shared_dir=settings.rate_limit_dir)
    if status:
        raise typer.Exit(status)


@db_app.command("upgrade")
def db_upgrade(revision: str = typer.Argument("head", help="Target revision.")) -> None:
    """Migrate the database (XRL_DATABASE_URL) to the newest schema."""
    from service import db

    with database(migrated=False) as (url, engine):
        db.upgrade(url, revision)
        typer.echo(f"{db.masked_url(url)} is at revision {db.current_revision(engine)}")


@db_app.command("current")
def db_current() -> None:
    """Print the database's schema revision and the newest one."""
    from service import db

    with database(migrated=False) as (url, engine):
        typer.echo(f"current: {db.current_revision(engine)}, head: {db.head_revision(url)}")


@db_app.command("expire-statements")
def db_expire_statements() -> None:
    """Count the statements past XRL_STATEMENT_TTL_S as unresolved and delete their rows (the
    service does it every XRL_STATEMENT_EXPIRY_INTERVAL_S too)."""
    from service.calibration.expiry import expire

    with database() as (_url, engine):
        n = expire(engine)
    typer.echo(f"expired {n} statement{'' if n == 1 else 's'} whose episodes never came")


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

    loaded = None
    if tables is not None:
        raw = json.loads(tables.read_text())
        loaded = {k: np.asarray(raw[k]) for k in ("q_table", "p_table", "t_total", "t_success")}
        sigma = float(raw.get("sigma", sigma))
    with database() as (url, engine), db.session_factory(engine)() as session:
        number = register_navigation(session, name, sigma, episodes, seed, loaded)
    typer.echo(f"registered {name} version {number} (alias production) in "
               f"{db.masked_url(url)}")


def _print_registration(out: Path, probes: Path, shape: tuple[int, ...], dtype: str,
                        n_actions: int, gamma: float = 0.99, r_t: float = 1.0,
                        extra: str = "") -> None:
    """The agent registration and the upload that fit the converted model."""
    import json

    agent = {"name": "my-agent", "goal": "reaching the goal",
             "actions": [{"id": f"a{i}", "phrase": f"take action {i}"} for i in range(n_actions)],
             "observation": {"type": "box", "shape": list(shape), "dtype": dtype},
             "r_t": r_t, "gamma": gamma}
    typer.echo(f"wrote {out} and {probes}{extra}")
    typer.echo(f"observation: Box shape {list(shape)} {dtype}; actions: Discrete({n_actions})")
    typer.echo("register it (edit the name, goal, action phrases and r_t first):")
    typer.echo(f"  curl -X POST $XRL/v1/agents -H 'content-type: application/json' "
               f"-d '{json.dumps(agent)}'")
    typer.echo(f"  curl -X POST $XRL/v1/agents/my-agent/versions/network -F architecture=onnx "
               f"-F model=@{out} -F probes=<{probes} -F aliases=production")


@convert_app.command("sb3")
def convert_sb3(
    model: Path = typer.Argument(..., help="An SB3 DQN or QR-DQN saved by model.save."),  # noqa: B008
    out: Path = typer.Argument(..., help="Where to write the .onnx (probes beside it)."),  # noqa: B008
    channels_first: bool = typer.Option(False, help="The robot's images come (C, H, W) as "
                                        "SB3 stored them (default: (H, W, C))."),
) -> None:
    """A Stable-Baselines3 DQN or sb3-contrib QR-DQN (MlpPolicy, CnnPolicy) into ONNX; nothing
    is unpickled."""
    needs("xrl convert sb3", "torch")
    from xrl_core.convert.sb3 import NotConvertible, convert

    try:
        m, onnx_path, probe_path = convert(model, out, channels_first or None)
    except NotConvertible as e:
        typer.echo(f"cannot convert {model}: {e}", err=True)
        raise typer.Exit(2) from e
    _print_registration(onnx_path, probe_path, m.obs_shape, m.obs_dtype, m.n_actions,
                        extra=f" ({m.summary})")


@convert_app.command("dqn")
def convert_dqn(
    agent_dir: Path = typer.Argument(..., help="A folder written by `xrl train sorting`."),  # noqa: B008
    out: Path = typer.Argument(..., help="Where to write the .onnx (probes beside it)."),  # noqa: B008
) -> None:
    """An agent of `xrl train sorting` (agent.json + weights.safetensors) into ONNX."""
    needs("xrl convert dqn", "torch", "safetensors")
    import json

    from xrl_core.convert.torch_export import export_known, write

    meta = json.loads((agent_dir / "agent.json").read_text())
    spec = meta["spec"]
    size, channels = spec.get("size", 64), spec.get("in_channels", 3)
    observation = {"shape": [size, size, channels], "dtype": "uint8"}
    model, probes = export_known(meta["architecture"], spec,
                                 (agent_dir / "weights.safetensors").read_bytes(), observation,
                                 n_probes=4)
    onnx_path, probe_path = write(out, model, probes)
    _print_registration(onnx_path, probe_path, (size, size, channels), "uint8",
                        spec["n_actions"], meta.get("config", {}).get("gamma", 0.99),
                        meta.get("r_t", 1.0))


@convert_app.command("torch")
def convert_torch(
    factory: str = typer.Argument(..., help="module:function that returns the nn.Module "
                                  "(its weights loaded, or see --weights)."),
    out: Path = typer.Argument(..., help="Where to write the .onnx (probes beside it)."),  # noqa: B008
    shape: str = typer.Option(..., help="The observation's shape, e.g. 4 or 64,64,3."),
    dtype: str = typer.Option("float32", help="The observation's dtype (uint8 or float32)."),
    weights: Path | None = typer.Option(None, help="A state dict to load: .safetensors or a "  # noqa: B008
                                        ".pt read with torch.load(weights_only=True)."),
    divide_by: float = typer.Option(1.0, help="The network takes observation / this."),
    channels_first: bool = typer.Option(False, help="The network takes (C, H, W) images."),
) -> None:
    """Any torch Q-network (module -> Q-values, or (Q-values, success)) into ONNX."""
    needs("xrl convert torch", "torch", *(["safetensors"] if weights is not None
                                          and weights.suffix == ".safetensors" else []))
    import importlib
    import sys

    import torch

    from xrl_core.convert.torch_export import export, write

    sys.path.insert(0, ".")
    module_name, _, fn = factory.partition(":")
    net = getattr(importlib.import_module(module_name), fn or "build")()
    if weights is not None:
        if weights.suffix == ".safetensors":
            from safetensors.torch import load_file

            state = load_file(str(weights))
        else:
            state = torch.load(weights, weights_only=True, map_location="cpu")
        net.load_state_dict(state)
    dims = tuple(int(x) for x in shape.split(","))
    model, probes = export(net, dims, dtype, divide_by=divide_by,
                           channels_first=channels_first)
    onnx_path, probe_path = write(out, model, probes)
    with torch.inference_mode():
        n_actions = int(net.eval()(torch.zeros(1, *(
            (dims[2], dims[0], dims[1]) if channels_first else dims))).shape[-1])
    _print_registration(onnx_path, probe_path, dims, dtype, n_actions)


if __name__ == "__main__":
    app()
