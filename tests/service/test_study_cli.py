"""`xrl study create FILE` (issue 28): the shipped example study, made from its YAML in the
database, is the study PUT /v1/studies/{name} makes from the same document."""

from __future__ import annotations

from pathlib import Path

import yaml
from typer.testing import CliRunner

from service.cli import app as cli
from service.settings import get_settings

ROOT = Path(__file__).resolve().parents[2]
EXAMPLE = ROOT / "examples" / "studies" / "navigation-explanations.yaml"


def run(monkeypatch, url, *args):
    monkeypatch.setenv("XRL_DATABASE_URL", url)
    get_settings.cache_clear()
    try:
        return CliRunner().invoke(cli, list(args))
    finally:
        get_settings.cache_clear()


def test_the_example_study_is_made_from_its_file(monkeypatch, database_url, client, demo,
                                                 tmp_path):
    r = run(monkeypatch, database_url, "study", "create", str(EXAMPLE))
    assert r.exit_code == 0, r.output
    assert "navigation-explanations' created: version 1" in r.output
    made = client.get("/v1/studies/navigation-explanations").json()
    doc = yaml.safe_load(EXAMPLE.read_text())
    doc.pop("name")
    assert client.put("/v1/studies/via-api", json=doc).status_code == 201
    via_api = client.get("/v1/studies/via-api").json()
    assert {k: v for k, v in made.items() if k not in ("name", "created_at")} == {
        k: v for k, v in via_api.items() if k not in ("name", "created_at")}
    assert made["design"] == "within" and len(made["conditions"]) == 3
    # A change before anyone started is a new version; the same file again changes nothing.
    assert run(monkeypatch, database_url, "study", "create", str(EXAMPLE)).exit_code == 1
    changed = tmp_path / "changed.yaml"
    changed.write_text(EXAMPLE.read_text().replace("seed: 2021", "seed: 2022"))
    r = run(monkeypatch, database_url, "study", "create", str(changed),
            "--name", "navigation-explanations")
    assert r.exit_code == 0 and "changed: version 2" in r.output, r.output
    # A mistake in the file is one line naming the field.
    bad = tmp_path / "bad.yaml"
    bad.write_text(EXAMPLE.read_text().replace("design: within", "design: sideways"))
    r = run(monkeypatch, database_url, "study", "create", str(bad))
    assert r.exit_code == 1 and "design" in r.output and "Traceback" not in r.output
