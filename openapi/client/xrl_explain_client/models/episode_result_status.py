from enum import StrEnum

class EpisodeResultStatus(StrEnum):
    ALREADY_RECORDED = "already recorded"
    RECORDED = "recorded"

    def __str__(self) -> str:
        return str(self.value)
