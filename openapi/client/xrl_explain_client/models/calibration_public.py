from __future__ import annotations

from collections.abc import Mapping
from typing import Any, TypeVar, BinaryIO, TextIO, TYPE_CHECKING, Generator

from attrs import define as _attrs_define
from attrs import field as _attrs_field

from ..types import UNSET, Unset

from typing import cast

if TYPE_CHECKING:
  from ..models.method_calibration import MethodCalibration
  from ..models.statement_counts import StatementCounts





T = TypeVar("T", bound="CalibrationPublic")



@_attrs_define
class CalibrationPublic:
    """ 
        Attributes:
            agent (str):
            version (int):
            data (list[MethodCalibration]):
            statements (StatementCounts):
     """

    agent: str
    version: int
    data: list[MethodCalibration]
    statements: StatementCounts
    additional_properties: dict[str, Any] = _attrs_field(init=False, factory=dict)





    def to_dict(self) -> dict[str, Any]:
        from ..models.method_calibration import MethodCalibration # noqa: PLC0415
        from ..models.statement_counts import StatementCounts # noqa: PLC0415
        agent = self.agent

        version = self.version

        data = []
        for data_item_data in self.data:
            data_item = data_item_data.to_dict()
            data.append(data_item)



        statements = self.statements.to_dict()


        field_dict: dict[str, Any] = {}
        field_dict.update(self.additional_properties)
        field_dict.update({
            "agent": agent,
            "version": version,
            "data": data,
            "statements": statements,
        })

        return field_dict



    @classmethod
    def from_dict(cls: type[T], src_dict: Mapping[str, Any]) -> T:
        from ..models.method_calibration import MethodCalibration # noqa: PLC0415
        from ..models.statement_counts import StatementCounts # noqa: PLC0415
        d = dict(src_dict)
        agent = d.pop("agent")

        version = d.pop("version")

        data = []
        _data = d.pop("data")
        for data_item_data in (_data):
            data_item = MethodCalibration.from_dict(data_item_data)



            data.append(data_item)


        statements = StatementCounts.from_dict(d.pop("statements"))




        calibration_public = cls(
            agent=agent,
            version=version,
            data=data,
            statements=statements,
        )


        calibration_public.additional_properties = d
        return calibration_public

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
