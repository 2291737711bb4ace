from enum import StrEnum

class ConditionMethodType0(StrEnum):
    INTROSPECTION = "introspection"
    LEARNING = "learning"
    MEMORY = "memory"

    def __str__(self) -> str:
        return str(self.value)
