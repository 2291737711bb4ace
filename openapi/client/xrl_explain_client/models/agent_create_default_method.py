from enum import StrEnum

class AgentCreateDefaultMethod(StrEnum):
    BEST_CALIBRATED = "best_calibrated"
    INTROSPECTION = "introspection"
    LEARNING = "learning"
    MEMORY = "memory"

    def __str__(self) -> str:
        return str(self.value)
