"""xrl-explain core: environments, agents and probability-of-success estimators.

Importing it registers the environments, so `gym.make("xrl/ObjectSorting-v0")` works next.
"""

import xrl_core.envs  # noqa: F401  (registers the Gymnasium ids)

__version__ = "0.1.0"
