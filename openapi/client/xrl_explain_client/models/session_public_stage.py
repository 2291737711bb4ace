from enum import StrEnum

class SessionPublicStage(StrEnum):
    CONSENT = "consent"
    DEBRIEF = "debrief"
    QUESTIONNAIRE = "questionnaire"
    TRIAL = "trial"

    def __str__(self) -> str:
        return str(self.value)
