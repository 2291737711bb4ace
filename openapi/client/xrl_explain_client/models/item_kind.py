from enum import StrEnum

class ItemKind(StrEnum):
    CHOICE = "choice"
    LIKERT = "likert"

    def __str__(self) -> str:
        return str(self.value)
