from enum import StrEnum

class StudyCreateDesign(StrEnum):
    FIXED = "fixed"
    RANDOM = "random"

    def __str__(self) -> str:
        return str(self.value)
