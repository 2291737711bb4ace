"""Probability-of-success estimators (Cruz et al., 2021, section 3)."""

from xrl_core.success.estimators import (
    METHODS,
    Estimate,
    IntrospectionEstimator,
    LearningEstimator,
    MemoryEstimator,
    Method,
    SuccessEstimator,
    TableFunction,
)
from xrl_core.success.formulas import (
    estimated_distance,
    introspection_probability,
    normalised_introspection_probability,
    rescale_q,
    wilson_interval,
)
from xrl_core.success.memory import EpisodicMemory

__all__ = [
    "METHODS",
    "EpisodicMemory",
    "Estimate",
    "IntrospectionEstimator",
    "LearningEstimator",
    "MemoryEstimator",
    "Method",
    "SuccessEstimator",
    "TableFunction",
    "estimated_distance",
    "introspection_probability",
    "normalised_introspection_probability",
    "rescale_q",
    "wilson_interval",
]
