"""The system binaries some tests need (Chromium, nginx, redis-server): found, or the test
skips saying which Debian package to install; under CI=true it fails instead, naming the
binary, so a green CI run has proved what those tests prove."""

from __future__ import annotations

import os
import shutil

import pytest


def in_ci() -> bool:
    return os.environ.get("CI", "").lower() in ("true", "1", "yes")


def need_binary(path: str, apt: str) -> str:
    """`path` (or, when it is a bare name, the binary of that name on PATH) if it can be run;
    otherwise skip the test, or fail it under CI=true."""
    found = path if os.path.sep in path else (shutil.which(path) or path)
    if os.path.isfile(found) and os.access(found, os.X_OK):
        return found
    message = f"no {os.path.basename(path)} at {found}: apt-get install {apt} (see .ci/run)"
    if in_ci():
        pytest.fail(f"CI=true and the tests need {message}", pytrace=False)
    pytest.skip(message)
