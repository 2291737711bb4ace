from enum import StrEnum

class ItemSummaryScope(StrEnum):
    QUESTIONNAIRE = "questionnaire"
    TRIAL = "trial"

    def __str__(self) -> str:
        return str(self.value)
