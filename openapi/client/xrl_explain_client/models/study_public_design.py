from enum import StrEnum

class StudyPublicDesign(StrEnum):
    FIXED = "fixed"
    RANDOM = "random"

    def __str__(self) -> str:
        return str(self.value)
