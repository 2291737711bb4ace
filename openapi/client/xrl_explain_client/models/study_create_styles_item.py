from enum import StrEnum

class StudyCreateStylesItem(StrEnum):
    PROBABILITY = "probability"
    Q_VALUE = "q_value"

    def __str__(self) -> str:
        return str(self.value)
