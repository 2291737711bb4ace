from __future__ import annotations

from collections.abc import Mapping
from typing import Any, TypeVar, BinaryIO, TextIO, TYPE_CHECKING, Generator

from attrs import define as _attrs_define
from attrs import field as _attrs_field

from ..types import UNSET, Unset







T = TypeVar("T", bound="Option")



@_attrs_define
class Option:
    """ 
        Attributes:
            value (str): What the export's `response` holds.
            label (str):
            score (float): The number the summary averages (e.g. 1 for yes, 0 for no: the mean is the share of yes).
     """

    value: str
    label: str
    score: float





    def to_dict(self) -> dict[str, Any]:
        value = self.value

        label = self.label

        score = self.score


        field_dict: dict[str, Any] = {}

        field_dict.update({
            "value": value,
            "label": label,
            "score": score,
        })

        return field_dict



    @classmethod
    def from_dict(cls: type[T], src_dict: Mapping[str, Any]) -> T:
        d = dict(src_dict)
        value = d.pop("value")

        label = d.pop("label")

        score = d.pop("score")

        option = cls(
            value=value,
            label=label,
            score=score,
        )

        return option

