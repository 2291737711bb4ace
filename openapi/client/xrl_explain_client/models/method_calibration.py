from __future__ import annotations

from collections.abc import Mapping
from typing import Any, TypeVar, BinaryIO, TextIO, TYPE_CHECKING, Generator

from attrs import define as _attrs_define
from attrs import field as _attrs_field

from ..types import UNSET, Unset

from ..models.method_calibration_method import MethodCalibrationMethod
from ..models.method_calibration_source import MethodCalibrationSource
from typing import cast

if TYPE_CHECKING:
  from ..models.reliability_bin_public import ReliabilityBinPublic





T = TypeVar("T", bound="MethodCalibration")



@_attrs_define
class MethodCalibration:
    """ 
        Attributes:
            method (MethodCalibrationMethod):
            source (MethodCalibrationSource):
            n (int):
            brier (float | None):
            ece (float | None):
            bias (float | None): Mean stated minus observed: above 0, too optimistic.
            bins (list[ReliabilityBinPublic]):
     """

    method: MethodCalibrationMethod
    source: MethodCalibrationSource
    n: int
    brier: float | None
    ece: float | None
    bias: float | None
    bins: list[ReliabilityBinPublic]
    additional_properties: dict[str, Any] = _attrs_field(init=False, factory=dict)





    def to_dict(self) -> dict[str, Any]:
        from ..models.reliability_bin_public import ReliabilityBinPublic # noqa: PLC0415
        method = self.method.value

        source = self.source.value

        n = self.n

        brier: float | None
        brier = self.brier

        ece: float | None
        ece = self.ece

        bias: float | None
        bias = self.bias

        bins = []
        for bins_item_data in self.bins:
            bins_item = bins_item_data.to_dict()
            bins.append(bins_item)




        field_dict: dict[str, Any] = {}
        field_dict.update(self.additional_properties)
        field_dict.update({
            "method": method,
            "source": source,
            "n": n,
            "brier": brier,
            "ece": ece,
            "bias": bias,
            "bins": bins,
        })

        return field_dict



    @classmethod
    def from_dict(cls: type[T], src_dict: Mapping[str, Any]) -> T:
        from ..models.reliability_bin_public import ReliabilityBinPublic # noqa: PLC0415
        d = dict(src_dict)
        method = MethodCalibrationMethod(d.pop("method"))




        source = MethodCalibrationSource(d.pop("source"))




        n = d.pop("n")

        def _parse_brier(data: object) -> float | None:
            if data is None:
                return data
            return cast(float | None, data)

        brier = _parse_brier(d.pop("brier"))


        def _parse_ece(data: object) -> float | None:
            if data is None:
                return data
            return cast(float | None, data)

        ece = _parse_ece(d.pop("ece"))


        def _parse_bias(data: object) -> float | None:
            if data is None:
                return data
            return cast(float | None, data)

        bias = _parse_bias(d.pop("bias"))


        bins = []
        _bins = d.pop("bins")
        for bins_item_data in (_bins):
            bins_item = ReliabilityBinPublic.from_dict(bins_item_data)



            bins.append(bins_item)


        method_calibration = cls(
            method=method,
            source=source,
            n=n,
            brier=brier,
            ece=ece,
            bias=bias,
            bins=bins,
        )


        method_calibration.additional_properties = d
        return method_calibration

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
