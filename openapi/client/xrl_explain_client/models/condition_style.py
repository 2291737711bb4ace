from enum import StrEnum

class ConditionStyle(StrEnum):
    NONE = "none"
    PROBABILITY = "probability"
    Q_VALUE = "q_value"

    def __str__(self) -> str:
        return str(self.value)
