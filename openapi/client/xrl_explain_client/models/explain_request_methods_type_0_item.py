from enum import StrEnum

class ExplainRequestMethodsType0Item(StrEnum):
    INTROSPECTION = "introspection"
    LEARNING = "learning"
    MEMORY = "memory"

    def __str__(self) -> str:
        return str(self.value)
