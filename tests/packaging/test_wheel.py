"""The wheel is a working install on its own: it carries the migrations, and `xrl db upgrade`
run from it migrates a database with no checkout around it."""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
import zipfile
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]


def source_tree(to: Path) -> Path:
    """The repository's files (tracked, or new and not ignored): no build/ left from earlier."""
    files = subprocess.run(["git", "ls-files", "--cached", "--others", "--exclude-standard"],
                           cwd=ROOT, check=True, capture_output=True, text=True).stdout.split()
    for name in files:
        if (ROOT / name).is_file():
            (to / name).parent.mkdir(parents=True, exist_ok=True)
            shutil.copy2(ROOT / name, to / name)
    return to


def test_a_wheel_install_migrates_without_the_repository(tmp_path):
    src = source_tree(tmp_path / "src")
    subprocess.run([sys.executable, "-m", "pip", "wheel", "--no-deps", "--no-build-isolation",
                    "-q", "-w", str(tmp_path / "dist"), str(src)],
                   check=True, capture_output=True, timeout=300)
    (wheel,) = (tmp_path / "dist").glob("xrl_explain-*.whl")
    names = zipfile.ZipFile(wheel).namelist()
    migrations = sorted(n for n in names if n.startswith("service/migrations/"))
    expected = sorted(f"service/migrations/{p.relative_to(ROOT / 'migrations')}"
                      for p in (ROOT / "migrations").rglob("*")
                      if p.is_file() and "__pycache__" not in p.parts)
    assert migrations == expected
    site = tmp_path / "site"
    zipfile.ZipFile(wheel).extractall(site)
    # The unpacked wheel first on the path (the dependencies come from this interpreter), run
    # from a folder with no migrations/ in it.
    env = {**os.environ, "PYTHONPATH": str(site),
           "XRL_DATABASE_URL": f"sqlite:///{tmp_path / 'fresh.db'}"}
    run = [sys.executable, "-c", "import sys, service, service.cli; "
           "assert service.__file__.startswith(sys.argv[1]), service.__file__; "
           "sys.argv[1:] = ['db', 'upgrade']; service.cli.app()", str(site)]
    out = subprocess.run(run, cwd=tmp_path, env=env, capture_output=True, text=True, timeout=120)
    assert out.returncode == 0, out.stderr
    current = subprocess.run([sys.executable, "-c", "import sys; import service.cli; "
                              "sys.argv[1:] = ['db', 'current']; service.cli.app()"],
                             cwd=tmp_path, env=env, capture_output=True, text=True, timeout=120)
    revision = current.stdout.split("head: ")[-1].strip()
    assert current.returncode == 0 and revision != "None"
    assert current.stdout.startswith(f"current: {revision},"), current.stdout
