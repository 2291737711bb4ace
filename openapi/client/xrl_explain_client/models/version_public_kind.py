from enum import StrEnum

class VersionPublicKind(StrEnum):
    NETWORK = "network"
    TABULAR = "tabular"

    def __str__(self) -> str:
        return str(self.value)
