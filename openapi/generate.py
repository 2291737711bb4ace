"""Export openapi/openapi.json from the app and regenerate the client SDK's generated modules.

    .venv/bin/python openapi/generate.py            # rewrite both
    .venv/bin/python openapi/generate.py --check    # exit 1 if either is stale

The client package `openapi/client/xrl_explain_client` holds two kinds of files: the modules
openapi-python-client generates from the spec (`api/`, `models/`, `client.py`, `types.py`,
`errors.py`, `__init__.py`), and the ones written by hand in the package itself (HAND_WRITTEN:
the facade, the robot wrapper, the `py.typed` marker; the project's `pyproject.toml` and
`README.md` beside the package). The generator runs without its project metadata
(`--meta none`), so it writes only the first kind, and this script replaces only those.
tests/service/test_service_openapi.py runs the same comparison.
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
CONFIG = HERE / "config.yml"
PACKAGE = HERE / "client" / "xrl_explain_client"
HAND_WRITTEN = frozenset({"facade.py", "robot.py", "py.typed"})
"""The package's own files (top level), kept as they are by a regeneration."""


def generate_client(spec: Path, out: Path) -> None:
    """Run openapi-python-client on `spec`, writing the generated package's modules to `out`."""
    exe = Path(sys.executable).parent / "openapi-python-client"
    cmd = [str(exe) if exe.exists() else "openapi-python-client", "generate",
           "--path", str(spec), "--output-path", str(out), "--config", str(CONFIG),
           "--meta", "none", "--overwrite"]
    subprocess.run(cmd, check=True, capture_output=True, text=True)


def _files(folder: Path) -> set[Path]:
    return {p.relative_to(folder) for p in folder.rglob("*")
            if p.is_file() and "__pycache__" not in p.parts}


def stale_files(generated: Path, package: Path = PACKAGE) -> list[str]:
    """The package's generated files that differ from a fresh generation in `generated`
    (missing on either side included); the hand-written ones are not compared."""
    ours = {p for p in _files(package) if p.parts[0] not in HAND_WRITTEN}
    fresh = _files(generated)
    out = sorted(str(p) for p in ours ^ fresh)
    out += sorted(str(p) for p in ours & fresh
                  if not filecmp.cmp(generated / p, package / p, shallow=False))
    return out


def replace_generated(generated: Path, package: Path = PACKAGE) -> None:
    """Remove the package's generated files and put the fresh ones in their place."""
    for path in package.iterdir():
        if path.name in HAND_WRITTEN:
            continue
        if path.is_dir():
            shutil.rmtree(path)
        else:
            path.unlink()
    shutil.copytree(generated, package, dirs_exist_ok=True)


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
        generated = Path(tmp) / "xrl_explain_client"
        generate_client(spec, generated)
        if args.check:
            stale = []
            if not SPEC.exists() or SPEC.read_text() != text:
                stale.append(str(SPEC.relative_to(ROOT)))
            if stale_files(generated):
                stale.append(str(PACKAGE.relative_to(ROOT)))
            if stale:
                sys.stderr.write(f"stale: {', '.join(stale)}; run python openapi/generate.py\n")
                return 1
            return 0
        SPEC.write_text(text)
        replace_generated(generated)
    sys.stdout.write(f"wrote {SPEC.relative_to(ROOT)} and the generated modules of "
                     f"{PACKAGE.relative_to(ROOT)}/\n")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
