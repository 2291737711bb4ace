"""Only what pyproject.toml cannot say: the wheel carries migrations/ as service/migrations.

migrations/ stays at the top of the repository, where `alembic` run from the root (alembic.ini)
and docker-compose's `migrate` find it; an installed wheel has no repository around it, so
service.db looks for the copy inside the package (see service.db.migrations_folder).
"""

import shutil
from pathlib import Path

from setuptools import setup
from setuptools.command.build_py import build_py


class BuildPyWithMigrations(build_py):
    def run(self) -> None:
        super().run()
        target = Path(self.build_lib) / "service" / "migrations"
        shutil.rmtree(target, ignore_errors=True)
        shutil.copytree(Path(__file__).parent / "migrations", target,
                        ignore=shutil.ignore_patterns("__pycache__", "*.pyc"))


setup(cmdclass={"build_py": BuildPyWithMigrations})
