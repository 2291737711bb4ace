from enum import StrEnum

class TestResultName(StrEnum):
    FRIEDMAN = "friedman"
    KRUSKAL_WALLIS = "kruskal-wallis"
    MANN_WHITNEY_U = "mann-whitney-u"
    WILCOXON = "wilcoxon"

    def __str__(self) -> str:
        return str(self.value)
