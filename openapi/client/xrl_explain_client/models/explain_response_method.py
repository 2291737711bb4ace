from enum import StrEnum

class ExplainResponseMethod(StrEnum):
    INTROSPECTION = "introspection"
    LEARNING = "learning"
    MEMORY = "memory"

    def __str__(self) -> str:
        return str(self.value)
