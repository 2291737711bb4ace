from enum import StrEnum

class CalibrationBriefSource(StrEnum):
    EPISODES = "episodes"
    STATEMENTS = "statements"

    def __str__(self) -> str:
        return str(self.value)
