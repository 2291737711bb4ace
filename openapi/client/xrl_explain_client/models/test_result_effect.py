from enum import StrEnum

class TestResultEffect(StrEnum):
    EPSILON_SQUARED = "epsilon-squared"
    KENDALL_W = "kendall-w"
    RANK_BISERIAL = "rank-biserial"

    def __str__(self) -> str:
        return str(self.value)
