from enum import StrEnum

class RatingCreateSource(StrEnum):
    LIVE = "live"
    PANEL = "panel"

    def __str__(self) -> str:
        return str(self.value)
