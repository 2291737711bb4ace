"""docker-compose.yml, the Dockerfile and the commands the README and docs/deployment.md give,
kept true without a Docker engine.

There is no Docker engine on these machines, so the compose file is checked against what
docs/deployment.md says of it, every command it runs is checked against the CLI and the
settings, and the exact commands of its services are run here, against the test database
(PostgreSQL in CI's second pass, SQLite otherwise). The README's two set-up commands are
checked against the Makefile.
"""

from __future__ import annotations

import ipaddress
import os
import re
import subprocess
import sys
import time
from pathlib import Path

import httpx
import pytest
import yaml
from dbkit import empty_database
from serverkit import free_port
from typer.main import get_command
from typer.testing import CliRunner

from service import db, settings
from service.cli import app as cli
from service.settings import Settings

ROOT = Path(__file__).resolve().parents[2]
COMPOSE = yaml.safe_load((ROOT / "docker-compose.yml").read_text())
SERVICES = COMPOSE["services"]
DEPLOYMENT = (ROOT / "docs" / "deployment.md").read_text()


@pytest.fixture
def database_url(tmp_path: Path) -> str:
    return empty_database(tmp_path, migrate=False)  # the compose file's `migrate` does it



def test_services_start_in_order_with_health_checks():
    assert set(SERVICES) == {"db", "migrate", "api", "proxy"}
    assert SERVICES["db"]["image"].startswith("postgres:")
    assert SERVICES["migrate"]["command"] == ["alembic", "upgrade", "head"]
    assert SERVICES["migrate"]["depends_on"]["db"]["condition"] == "service_healthy"
    api = SERVICES["api"]
    assert api["depends_on"]["migrate"]["condition"] == "service_completed_successfully"
    assert api["depends_on"]["db"]["condition"] == "service_healthy"
    assert "pg_isready" in " ".join(SERVICES["db"]["healthcheck"]["test"])
    assert "/readyz" in " ".join(api["healthcheck"]["test"])
    assert SERVICES["proxy"]["depends_on"]["api"]["condition"] == "service_healthy"
    workers = api["command"][api["command"].index("--workers") + 1]
    assert int(workers) > 1
    # The database lives in a named volume, not in the container.
    assert "pgdata" in COMPOSE["volumes"]
    assert SERVICES["db"]["volumes"] == ["pgdata:/var/lib/postgresql/data"]


def test_only_the_proxy_is_published_and_the_api_believes_only_it():
    # tests/deploy/test_proxy.py runs the proxy's command and configuration for real.
    api, proxy = SERVICES["api"], SERVICES["proxy"]
    assert proxy["ports"] == ["8000:8000"] and "ports" not in api
    assert api["expose"] == ["8000"]
    assert proxy["image"].startswith("nginx:")
    assert proxy["volumes"] == ["./deploy/nginx.conf:/etc/nginx/xrl.conf:ro"]
    command = proxy["command"]
    assert command[0] == "nginx" and command[-2:] == ["-g", "daemon off;"]
    assert command[command.index("-c") + 1] == "/etc/nginx/xrl.conf"
    conf = (ROOT / "deploy" / "nginx.conf").read_text()
    proxy_ip = proxy["networks"]["default"]["ipv4_address"]
    api_ip = api["networks"]["default"]["ipv4_address"]
    assert api["environment"]["XRL_FORWARDED_ALLOW_IPS"] == proxy_ip
    assert f"server {api_ip}:8000;" in conf and "listen 8000;" in conf
    assert api["environment"]["XRL_MAX_CONNECTIONS_PER_ADDRESS"] == "0"  # the proxy caps them
    subnet = ipaddress.ip_network(COMPOSE["networks"]["default"]["ipam"]["config"][0]["subnet"])
    assert ipaddress.ip_address(proxy_ip) in subnet and ipaddress.ip_address(api_ip) in subnet


def test_secrets_come_from_the_environment():
    for name, service in SERVICES.items():
        for key, value in service.get("environment", {}).items():
            if any(word in key for word in ("PASSWORD", "KEYS", "DATABASE_URL")):
                assert "${" in str(value), f"{name}.{key} bakes in a secret: {value}"
    assert (ROOT / ".env.example").exists()
    assert ".env" in (ROOT / ".gitignore").read_text().split()
    dockerfile = (ROOT / "Dockerfile").read_text()
    assert "XRL_API_KEYS=" not in dockerfile and "PASSWORD" not in dockerfile


def test_dockerfile_is_slim_non_root_and_installs_no_extras():
    dockerfile = (ROOT / "Dockerfile").read_text()
    assert dockerfile.startswith("#") and "FROM python:3.11-slim" in dockerfile
    # The package alone: serving needs no extra (tests/packaging/test_slim_install.py).
    installs = [line for line in dockerfile.splitlines() if "pip install" in line]
    assert installs == ["RUN pip install -e . && chown -R xrl /app"]
    users = [line.split()[1] for line in dockerfile.splitlines() if line.startswith("USER ")]
    assert users and users[-1] not in ("root", "0")
    copied = {word for line in dockerfile.splitlines() if line.startswith("COPY ")
              for word in line.split()[1:-1]}
    assert {"pyproject.toml", "setup.py", "xrl_core", "service", "migrations"} <= copied
    cmd = next(line for line in dockerfile.splitlines() if line.startswith("CMD "))
    assert yaml.safe_load(cmd[4:]) == SERVICES["api"]["command"]


def test_the_readmes_two_commands_are_the_makefiles_targets():
    readme = (ROOT / "README.md").read_text()
    first_block = re.search(r"```bash\n(.*?)```", readme, flags=re.S)
    assert first_block and readme.index(first_block.group(0)) < readme.index("\n## ")
    lines = [line for line in first_block.group(1).splitlines() if line.strip()]
    commands = [line.split("#")[0].strip() for line in lines]
    assert commands == ["make serve", "make test"]
    dry = {}
    for command in commands:
        # As a newcomer types it: not as a sub-make of `make test`, whose MAKEFLAGS and
        # MAKELEVEL would add make's "Entering directory" lines to the dry run.
        env = {k: v for k, v in os.environ.items()
               if k not in ("MAKEFLAGS", "MAKELEVEL", "MFLAGS")}
        run = subprocess.run([*command.split(), "-n"], cwd=ROOT, capture_output=True, text=True,
                             timeout=60, env=env)
        assert run.returncode == 0, f"{command}: {run.stderr}"
        dry[command] = run.stdout.splitlines()
    # "starts the service on SQLite with demo agents (127.0.0.1:8000)"
    assert "serve" in lines[0] and "SQLite" in lines[0] and "127.0.0.1:8000" in lines[0]
    program, *args = dry["make serve"][-1].split()
    assert Path(program).name == "xrl" and args == ["serve", "--demo"]
    serve = {p.name: p.default for p in get_command(cli).commands["serve"].params}
    assert (serve["host"], serve["port"], serve["database_url"]) == ("127.0.0.1", 8000, "")
    assert settings.default_database_url().startswith("sqlite:///")
    # "runs the linters and the whole test suite"
    recipe = " ".join(dry["make test"])
    assert "ruff check" in recipe and "mypy" in recipe and "pytest" in recipe


def test_the_deployment_page_names_what_the_compose_file_has():
    bullets = dict(re.findall(r"^- `(\w+)`: (.*)$", DEPLOYMENT, flags=re.M))
    assert set(bullets) == set(SERVICES)
    assert bullets["db"].startswith(f"`{SERVICES['db']['image']}`")
    assert bullets["migrate"].startswith(f"runs `{' '.join(SERVICES['migrate']['command'])}`")
    assert bullets["api"].startswith(f"`{' '.join(SERVICES['api']['command'])}`")
    assert bullets["proxy"].startswith("nginx (`deploy/nginx.conf`), published on port "
                                       f"{SERVICES['proxy']['ports'][0].split(':')[0]}")
    block = re.search(r"```bash\n(.*?)```", DEPLOYMENT, flags=re.S)
    assert block is not None
    commands = [line.split("#")[0].strip() for line in block.group(1).splitlines()]
    assert commands == ["cp .env.example .env", "docker compose up --build"]


def test_env_example_sets_exactly_what_the_compose_file_reads():
    compose = (ROOT / "docker-compose.yml").read_text()
    read = set(re.findall(r"\$\{(\w+)", compose))
    required = set(re.findall(r"\$\{(\w+):\?", compose))
    example = {line.split("=", 1)[0] for line in (ROOT / ".env.example").read_text().splitlines()
               if line.strip() and not line.startswith("#")}
    assert required == {"POSTGRES_PASSWORD", "XRL_API_KEYS"}
    assert example == read


def test_every_xrl_command_and_setting_of_the_compose_file_is_real():
    """The `xrl` command lines (the api's, and the Dockerfile's CMD, which is the same) name a
    command and options the CLI has (`--help` after them parses every option name; the run
    below gives the values), and every `XRL_` variable a service sets is a setting, with a
    value the setting takes."""
    commands = [service["command"] for service in SERVICES.values()
                if service.get("command", [""])[0] == "xrl"]
    assert commands == [SERVICES["api"]["command"]]
    for command in commands:
        parsed = CliRunner().invoke(cli, [*command[1:], "--help"])
        assert parsed.exit_code == 0, parsed.output
    # The check itself: an option or a command the CLI lacks fails it.
    assert CliRunner().invoke(cli, ["serve", "--bogus", "4", "--help"]).exit_code == 2
    assert CliRunner().invoke(cli, ["serv", "--help"]).exit_code == 2
    for name, service in SERVICES.items():
        values = {key[len("XRL_"):].lower(): re.sub(r"\$\{[^}]*\}", "x", str(value))
                  for key, value in service.get("environment", {}).items()
                  if key.startswith("XRL_")}
        unknown = set(values) - set(Settings.model_fields)
        assert not unknown, f"{name} sets XRL_ variables that are no setting: {unknown}"
        Settings(**values)  # each value of the type its setting takes
    assert SERVICES["api"]["environment"]["XRL_LOG_FORMAT"] in ("json", "text")


def test_the_commands_compose_runs_work_here(database_url, tmp_path):
    env = dict(os.environ, XRL_DATABASE_URL=database_url, XRL_API_KEYS="compose-test-key",
               PATH=f"{Path(sys.executable).parent}{os.pathsep}{os.environ['PATH']}")
    migrate = subprocess.run(SERVICES["migrate"]["command"], cwd=ROOT, env=env,
                             capture_output=True, text=True, timeout=120)
    assert migrate.returncode == 0, migrate.stderr
    engine = db.make_engine(database_url)
    assert db.current_revision(engine) == db.head_revision(database_url)
    engine.dispose()

    port = str(free_port())
    api_cmd = [port if part == "8000" else part for part in SERVICES["api"]["command"]]
    health_cmd = [part.replace("8000", port) for part in SERVICES["api"]["healthcheck"]["test"]]
    assert health_cmd[0] == "CMD"
    log = open(tmp_path / "api.log", "w")  # noqa: SIM115
    api = subprocess.Popen(api_cmd, cwd=tmp_path, env=env, stdout=log, stderr=subprocess.STDOUT)
    try:
        deadline = time.monotonic() + 90
        while True:
            check = subprocess.run(health_cmd[1:], env=env, capture_output=True, timeout=10)
            if check.returncode == 0:
                break
            assert api.poll() is None, (tmp_path / "api.log").read_text()
            assert time.monotonic() < deadline, (tmp_path / "api.log").read_text()
            time.sleep(0.5)
        workers = subprocess.run(["pgrep", "-P", str(api.pid)], capture_output=True, text=True)
        expected = int(api_cmd[api_cmd.index("--workers") + 1])
        assert len(workers.stdout.split()) >= expected
        # Writes need the key from the environment.
        url = f"http://127.0.0.1:{port}"
        body = {"name": "compose-check", "actions": [{"id": "a", "phrase": "do a"}],
                "goal": "finishing", "observation": {"type": "discrete", "n": 2},
                "r_t": 1.0, "gamma": 0.9}
        assert httpx.post(f"{url}/v1/agents", json=body, timeout=10).status_code == 401
        key = {"Authorization": "Bearer compose-test-key"}
        assert httpx.post(f"{url}/v1/agents", json=body, headers=key,
                          timeout=10).status_code == 201
    finally:
        api.terminate()
        api.wait(timeout=30)
        log.close()
