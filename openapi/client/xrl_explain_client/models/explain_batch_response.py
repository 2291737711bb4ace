from __future__ import annotations

from collections.abc import Mapping
from typing import Any, TypeVar, BinaryIO, TextIO, TYPE_CHECKING, Generator

from attrs import define as _attrs_define
from attrs import field as _attrs_field

from ..types import UNSET, Unset

from ..models.explain_batch_response_method import ExplainBatchResponseMethod
from ..models.explain_batch_response_style import ExplainBatchResponseStyle
from ..types import UNSET, Unset
from typing import cast

if TYPE_CHECKING:
  from ..models.explain_batch_response_calibration_type_0 import ExplainBatchResponseCalibrationType0
  from ..models.explain_result import ExplainResult





T = TypeVar("T", bound="ExplainBatchResponse")



@_attrs_define
class ExplainBatchResponse:
    """ 
        Attributes:
            agent (str):
            version (int):
            method (ExplainBatchResponseMethod):
            style (ExplainBatchResponseStyle):
            count (int):
            results (list[ExplainResult]):
            calibration (ExplainBatchResponseCalibrationType0 | None | Unset): As in /explain's answers (the same for every
                result); the results' explanations carry the same hedge.
     """

    agent: str
    version: int
    method: ExplainBatchResponseMethod
    style: ExplainBatchResponseStyle
    count: int
    results: list[ExplainResult]
    calibration: ExplainBatchResponseCalibrationType0 | None | Unset = UNSET
    additional_properties: dict[str, Any] = _attrs_field(init=False, factory=dict)





    def to_dict(self) -> dict[str, Any]:
        from ..models.explain_batch_response_calibration_type_0 import ExplainBatchResponseCalibrationType0 # noqa: PLC0415
        from ..models.explain_result import ExplainResult # noqa: PLC0415
        agent = self.agent

        version = self.version

        method = self.method.value

        style = self.style.value

        count = self.count

        results = []
        for results_item_data in self.results:
            results_item = results_item_data.to_dict()
            results.append(results_item)



        calibration: dict[str, Any] | None | Unset
        if isinstance(self.calibration, Unset):
            calibration = UNSET
        elif isinstance(self.calibration, ExplainBatchResponseCalibrationType0):
            calibration = self.calibration.to_dict()
        else:
            calibration = self.calibration


        field_dict: dict[str, Any] = {}
        field_dict.update(self.additional_properties)
        field_dict.update({
            "agent": agent,
            "version": version,
            "method": method,
            "style": style,
            "count": count,
            "results": results,
        })
        if calibration is not UNSET:
            field_dict["calibration"] = calibration

        return field_dict



    @classmethod
    def from_dict(cls: type[T], src_dict: Mapping[str, Any]) -> T:
        from ..models.explain_batch_response_calibration_type_0 import ExplainBatchResponseCalibrationType0 # noqa: PLC0415
        from ..models.explain_result import ExplainResult # noqa: PLC0415
        d = dict(src_dict)
        agent = d.pop("agent")

        version = d.pop("version")

        method = ExplainBatchResponseMethod(d.pop("method"))




        style = ExplainBatchResponseStyle(d.pop("style"))




        count = d.pop("count")

        results = []
        _results = d.pop("results")
        for results_item_data in (_results):
            results_item = ExplainResult.from_dict(results_item_data)



            results.append(results_item)


        def _parse_calibration(data: object) -> ExplainBatchResponseCalibrationType0 | None | Unset:
            if data is None:
                return data
            if isinstance(data, Unset):
                return data
            try:
                if not isinstance(data, dict):
                    raise TypeError()
                calibration_type_0 = ExplainBatchResponseCalibrationType0.from_dict(data)



                return calibration_type_0
            except (TypeError, ValueError, AttributeError, KeyError):
                pass
            return cast(ExplainBatchResponseCalibrationType0 | None | Unset, data)

        calibration = _parse_calibration(d.pop("calibration", UNSET))


        explain_batch_response = cls(
            agent=agent,
            version=version,
            method=method,
            style=style,
            count=count,
            results=results,
            calibration=calibration,
        )


        explain_batch_response.additional_properties = d
        return explain_batch_response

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
