"""Export openapi/openapi.json from the app and regenerate the client SDK in openapi/client.

    .venv/bin/python openapi/generate.py            # rewrite both
    .venv/bin/python openapi/generate.py --check    # exit 1 if either is stale

tests/service/test_openapi.py runs the same comparison.
"""

from __future__ import annotations

import argparse
import filecmp
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent
SPEC = HERE / "openapi.json"
CLIENT = HERE / "client"
CONFIG = HERE / "config.yml"
FACADE = HERE / "facade"
"""Hand-written files copied into the generated package: the facade, the robot wrapper, and
the README that replaces the generator's."""


def generate_client(spec: Path, out: Path) -> None:
    """Run openapi-python-client on `spec`, writing the client project to `out`."""
    exe = Path(sys.executable).parent / "openapi-python-client"
    cmd = [str(exe) if exe.exists() else "openapi-python-client", "generate",
           "--path", str(spec), "--output-path", str(out), "--config", str(CONFIG),
           "--overwrite"]
    subprocess.run(cmd, check=True, capture_output=True, text=True)
    for path in sorted(FACADE.glob("*.py")):
        shutil.copyfile(path, out / "xrl_explain_client" / path.name)
    shutil.copyfile(FACADE / "README.md", out / "README.md")


def diff_trees(a: Path, b: Path) -> list[str]:
    """Relative paths that differ between two folders (missing on either side included)."""
    files_a = {p.relative_to(a) for p in a.rglob("*") if p.is_file()}
    files_b = {p.relative_to(b) for p in b.rglob("*") if p.is_file()}
    out = sorted(str(p) for p in files_a ^ files_b)
    out += sorted(str(p) for p in files_a & files_b
                  if not filecmp.cmp(a / p, b / p, shallow=False))
    return out


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--check", action="store_true", help="Only check; change nothing.")
    args = parser.parse_args()
    sys.path.insert(0, str(ROOT))
    from service.openapi import openapi_text

    text = openapi_text()
    with tempfile.TemporaryDirectory() as tmp:
        spec = Path(tmp) / "openapi.json"
        spec.write_text(text)
        client = Path(tmp) / "client"
        generate_client(spec, client)
        if args.check:
            stale = []
            if not SPEC.exists() or SPEC.read_text() != text:
                stale.append(str(SPEC.relative_to(ROOT)))
            if not CLIENT.exists() or diff_trees(client, CLIENT):
                stale.append(str(CLIENT.relative_to(ROOT)))
            if stale:
                sys.stderr.write(f"stale: {', '.join(stale)}; run python openapi/generate.py\n")
                return 1
            return 0
        SPEC.write_text(text)
        if CLIENT.exists():
            shutil.rmtree(CLIENT)
        shutil.copytree(client, CLIENT)
    sys.stdout.write(f"wrote {SPEC.relative_to(ROOT)} and {CLIENT.relative_to(ROOT)}/\n")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
