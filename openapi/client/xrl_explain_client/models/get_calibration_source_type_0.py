from enum import StrEnum

class GetCalibrationSourceType0(StrEnum):
    EPISODES = "episodes"
    STATEMENTS = "statements"

    def __str__(self) -> str:
        return str(self.value)
