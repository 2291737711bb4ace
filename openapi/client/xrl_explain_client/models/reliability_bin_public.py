from __future__ import annotations

from collections.abc import Mapping
from typing import Any, TypeVar, BinaryIO, TextIO, TYPE_CHECKING, Generator

from attrs import define as _attrs_define
from attrs import field as _attrs_field

from ..types import UNSET, Unset







T = TypeVar("T", bound="ReliabilityBinPublic")



@_attrs_define
class ReliabilityBinPublic:
    """ 
        Attributes:
            low (float):
            high (float):
            count (int):
            mean_p (float): Mean stated probability in the bin.
            observed (float): Observed frequency of success.
            low_ci (float): Wilson 95% interval of the observed frequency.
            high_ci (float):
     """

    low: float
    high: float
    count: int
    mean_p: float
    observed: float
    low_ci: float
    high_ci: float
    additional_properties: dict[str, Any] = _attrs_field(init=False, factory=dict)





    def to_dict(self) -> dict[str, Any]:
        low = self.low

        high = self.high

        count = self.count

        mean_p = self.mean_p

        observed = self.observed

        low_ci = self.low_ci

        high_ci = self.high_ci


        field_dict: dict[str, Any] = {}
        field_dict.update(self.additional_properties)
        field_dict.update({
            "low": low,
            "high": high,
            "count": count,
            "mean_p": mean_p,
            "observed": observed,
            "low_ci": low_ci,
            "high_ci": high_ci,
        })

        return field_dict



    @classmethod
    def from_dict(cls: type[T], src_dict: Mapping[str, Any]) -> T:
        d = dict(src_dict)
        low = d.pop("low")

        high = d.pop("high")

        count = d.pop("count")

        mean_p = d.pop("mean_p")

        observed = d.pop("observed")

        low_ci = d.pop("low_ci")

        high_ci = d.pop("high_ci")

        reliability_bin_public = cls(
            low=low,
            high=high,
            count=count,
            mean_p=mean_p,
            observed=observed,
            low_ci=low_ci,
            high_ci=high_ci,
        )


        reliability_bin_public.additional_properties = d
        return reliability_bin_public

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
