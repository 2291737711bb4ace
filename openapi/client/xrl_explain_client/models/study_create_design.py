from enum import StrEnum

class StudyCreateDesign(StrEnum):
    BETWEEN = "between"
    FIXED = "fixed"
    RANDOM = "random"
    WITHIN = "within"

    def __str__(self) -> str:
        return str(self.value)
