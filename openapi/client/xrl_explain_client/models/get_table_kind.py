from enum import StrEnum

class GetTableKind(StrEnum):
    P_TABLE = "p_table"
    Q_TABLE = "q_table"
    T_SUCCESS = "t_success"
    T_TOTAL = "t_total"

    def __str__(self) -> str:
        return str(self.value)
