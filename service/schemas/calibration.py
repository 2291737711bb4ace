"""Calibration of the stated probabilities against the outcomes robots report."""

from __future__ import annotations

from typing import Literal

from pydantic import (
    BaseModel,
    Field,
)

from service.schemas.common import (
    Method,
)

# --- Calibration ---

CalibrationSource = Literal["statements", "episodes"]


class ReliabilityBinPublic(BaseModel):
    low: float
    high: float
    count: int
    mean_p: float = Field(description="Mean stated probability in the bin.")
    observed: float = Field(description="Observed frequency of success.")
    low_ci: float = Field(description="Wilson 95% interval of the observed frequency.")
    high_ci: float


class MethodCalibration(BaseModel):
    method: Method
    source: CalibrationSource
    n: int
    brier: float | None
    ece: float | None
    bias: float | None = Field(description="Mean stated minus observed: above 0, too "
                                           "optimistic.")
    bins: list[ReliabilityBinPublic]


class StatementCounts(BaseModel):
    recorded: int
    resolved: int
    pending: int = Field(description="Waiting for their episode.")
    unresolved: int = Field(description="Expired before their episode was reported.")


class CalibrationPublic(BaseModel):
    agent: str
    version: int
    data: list[MethodCalibration]
    statements: StatementCounts
