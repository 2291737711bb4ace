from enum import StrEnum

class GetCalibrationPngSource(StrEnum):
    EPISODES = "episodes"
    STATEMENTS = "statements"

    def __str__(self) -> str:
        return str(self.value)
