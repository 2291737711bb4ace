"""The wheel is a working install on its own: it carries the migrations, and `xrl db upgrade`
run from it migrates a database with no checkout around it."""

from __future__ import annotations

import os
import subprocess
import sys
import zipfile
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]


def test_a_wheel_install_migrates_without_the_repository(tmp_path, wheel):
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
