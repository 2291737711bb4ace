from __future__ import annotations

from collections.abc import Mapping
from typing import Any, TypeVar, BinaryIO, TextIO, TYPE_CHECKING, Generator

from attrs import define as _attrs_define
from attrs import field as _attrs_field

from ..types import UNSET, Unset

from ..models.calibration_brief_source import CalibrationBriefSource






T = TypeVar("T", bound="CalibrationBrief")



@_attrs_define
class CalibrationBrief:
    """ 
        Attributes:
            ece (float): Expected calibration error against reported outcomes.
            brier (float):
            n (int): Resolved statements (or scored steps) behind it.
            source (CalibrationBriefSource):
     """

    ece: float
    brier: float
    n: int
    source: CalibrationBriefSource
    additional_properties: dict[str, Any] = _attrs_field(init=False, factory=dict)





    def to_dict(self) -> dict[str, Any]:
        ece = self.ece

        brier = self.brier

        n = self.n

        source = self.source.value


        field_dict: dict[str, Any] = {}
        field_dict.update(self.additional_properties)
        field_dict.update({
            "ece": ece,
            "brier": brier,
            "n": n,
            "source": source,
        })

        return field_dict



    @classmethod
    def from_dict(cls: type[T], src_dict: Mapping[str, Any]) -> T:
        d = dict(src_dict)
        ece = d.pop("ece")

        brier = d.pop("brier")

        n = d.pop("n")

        source = CalibrationBriefSource(d.pop("source"))




        calibration_brief = cls(
            ece=ece,
            brier=brier,
            n=n,
            source=source,
        )


        calibration_brief.additional_properties = d
        return calibration_brief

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
