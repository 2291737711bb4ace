from __future__ import annotations

from collections.abc import Mapping
from typing import Any, TypeVar, BinaryIO, TextIO, TYPE_CHECKING, Generator

from attrs import define as _attrs_define
from attrs import field as _attrs_field

from ..types import UNSET, Unset







T = TypeVar("T", bound="StatementCounts")



@_attrs_define
class StatementCounts:
    """ 
        Attributes:
            recorded (int):
            resolved (int):
            pending (int): Waiting for their episode.
            unresolved (int): Expired before their episode was reported.
     """

    recorded: int
    resolved: int
    pending: int
    unresolved: int
    additional_properties: dict[str, Any] = _attrs_field(init=False, factory=dict)





    def to_dict(self) -> dict[str, Any]:
        recorded = self.recorded

        resolved = self.resolved

        pending = self.pending

        unresolved = self.unresolved


        field_dict: dict[str, Any] = {}
        field_dict.update(self.additional_properties)
        field_dict.update({
            "recorded": recorded,
            "resolved": resolved,
            "pending": pending,
            "unresolved": unresolved,
        })

        return field_dict



    @classmethod
    def from_dict(cls: type[T], src_dict: Mapping[str, Any]) -> T:
        d = dict(src_dict)
        recorded = d.pop("recorded")

        resolved = d.pop("resolved")

        pending = d.pop("pending")

        unresolved = d.pop("unresolved")

        statement_counts = cls(
            recorded=recorded,
            resolved=resolved,
            pending=pending,
            unresolved=unresolved,
        )


        statement_counts.additional_properties = d
        return statement_counts

    @property
    def additional_keys(self) -> list[str]:
        return list(self.additional_properties.keys())

    def __getitem__(self, key: str) -> Any:
        return self.additional_properties[key]

    def __setitem__(self, key: str, value: Any) -> None:
        self.additional_properties[key] = value

    def __delitem__(self, key: str) -> None:
        del self.additional_properties[key]

    def __contains__(self, key: str) -> bool:
        return key in self.additional_properties
