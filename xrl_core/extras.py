"""The optional parts of xrl-explain: `pip install xrl-explain` serves agents; training, the
experiments and the converters need packages of an extra, named here once.

A command that needs one checks first (`require`), so a missing extra is one line naming what
to install, not a traceback from deep inside an import.
"""

from __future__ import annotations

import importlib.util

EXTRAS = {
    "torch": ("PyTorch", "train"),
    "safetensors": ("safetensors", "train"),
    "mujoco": ("MuJoCo", "train"),
    "scipy": ("SciPy", "train"),
    "stable_baselines3": ("Stable-Baselines3", "sb3"),
}
"""Module -> (what it is called, the extra that installs it)."""


class MissingExtra(ImportError):
    """`what` needs `module`, which this install lacks."""

    def __init__(self, what: str, module: str) -> None:
        name, extra = EXTRAS[module]
        super().__init__(f"{what} needs {name}: pip install 'xrl-explain[{extra}]'",
                         name=module)
        self.extra = extra


def installed(module: str) -> bool:
    return importlib.util.find_spec(module) is not None


def require(what: str, *modules: str) -> None:
    """Raise MissingExtra for the first of `modules` (keys of EXTRAS) that is not installed."""
    for module in modules:
        if not installed(module):
            raise MissingExtra(what, module)
