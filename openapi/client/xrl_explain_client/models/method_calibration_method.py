from enum import StrEnum

class MethodCalibrationMethod(StrEnum):
    INTROSPECTION = "introspection"
    LEARNING = "learning"
    MEMORY = "memory"

    def __str__(self) -> str:
        return str(self.value)
