"""xrl-explain core: environments, agents and probability-of-success estimators."""

__version__ = "0.1.0"
