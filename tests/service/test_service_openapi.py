import json
import sys
import tempfile
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT / "openapi"))

import generate  # noqa: E402

from service.app import openapi_document  # noqa: E402
from service.openapi import openapi_text  # noqa: E402


def test_openapi_json_is_current():
    assert (ROOT / "openapi" / "openapi.json").read_text() == openapi_text(), (
        "openapi/openapi.json is stale: run .venv/bin/python openapi/generate.py")


@pytest.mark.slow
def test_generated_sdk_is_current():
    with tempfile.TemporaryDirectory() as tmp:
        spec = Path(tmp) / "openapi.json"
        spec.write_text(openapi_text())
        generate.generate_client(spec, Path(tmp) / "pkg")
        stale = generate.stale_files(Path(tmp) / "pkg")
        written = {p.name for p in (Path(tmp) / "pkg").iterdir()}
    assert stale == [], f"openapi/client is stale ({stale[:5]}): run openapi/generate.py"
    # The generator never writes a hand-written file: each has one definition, in the package.
    assert written & generate.HAND_WRITTEN == set()
    assert all((generate.PACKAGE / name).is_file() for name in generate.HAND_WRITTEN)


def test_a_regeneration_keeps_the_hand_written_files(tmp_path):
    package = tmp_path / "xrl_explain_client"
    (package / "models").mkdir(parents=True)
    (package / "models" / "gone.py").write_text("# an endpoint's model no longer in the spec\n")
    (package / "facade.py").write_text("# by hand\n")
    fresh = tmp_path / "fresh"
    (fresh / "models").mkdir(parents=True)
    (fresh / "models" / "kept.py").write_text("# generated\n")
    assert generate.stale_files(fresh, package) == ["models/gone.py", "models/kept.py"]
    generate.replace_generated(fresh, package)
    assert sorted(str(p.relative_to(package)) for p in package.rglob("*.py")) == [
        "facade.py", "models/kept.py"]
    assert generate.stale_files(fresh, package) == []


def test_operation_ids_are_clean_and_unique():
    doc = openapi_document()
    ids = [op["operationId"] for path in doc["paths"].values() for op in path.values()]
    assert len(ids) == len(set(ids))
    assert all(i.isidentifier() and i.islower() for i in ids)
    assert {"create_agent", "explain", "explain_batch", "report_episodes", "set_alias",
            "resolve_alias", "add_network_version", "healthz", "readyz"} <= set(ids)
    assert "/explain" in doc["paths"] and "/v1/agents/{name}/episodes" in doc["paths"]
    json.dumps(doc)
