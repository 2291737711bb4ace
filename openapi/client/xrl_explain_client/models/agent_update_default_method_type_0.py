from enum import StrEnum

class AgentUpdateDefaultMethodType0(StrEnum):
    INTROSPECTION = "introspection"
    LEARNING = "learning"
    MEMORY = "memory"

    def __str__(self) -> str:
        return str(self.value)
