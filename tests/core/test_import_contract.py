"""The core stands alone: importing all of xrl_core loads no service, web or database code."""

import os
import subprocess
import sys

FORBIDDEN = ("service", "fastapi", "sqlalchemy", "starlette", "uvicorn")

CHECK = f"""
import importlib, pkgutil, sys
import xrl_core
names = ["xrl_core"] + [m.name for m in pkgutil.walk_packages(xrl_core.__path__, "xrl_core.")]
for name in names:
    importlib.import_module(name)
assert "xrl_core.cli" in names
loaded = sorted({{m.split(".")[0] for m in sys.modules}} & set({FORBIDDEN!r}))
print(len(names), " ".join(loaded))
"""


def test_importing_every_core_module_loads_no_service_code():
    out = subprocess.run([sys.executable, "-c", CHECK], capture_output=True, text=True,
                         timeout=300, env={**os.environ, "MUJOCO_GL": "egl"})
    assert out.returncode == 0, out.stderr
    count, *loaded = out.stdout.split()
    assert int(count) > 10
    assert loaded == [], f"xrl_core imports {loaded}"
