from __future__ import annotations

from collections.abc import Mapping
from typing import Any, TypeVar, BinaryIO, TextIO, TYPE_CHECKING, Generator

from attrs import define as _attrs_define
from attrs import field as _attrs_field

from ..types import UNSET, Unset

from typing import cast






T = TypeVar("T", bound="ArtifactTable")



@_attrs_define
class ArtifactTable:
    """ A stored table read back: a version's Q-table, P-table or memory counts.

        Attributes:
            agent (str):
            version (int):
            kind (str):
            shape (list[int]):
            data (list[list[float | int]]):
     """

    agent: str
    version: int
    kind: str
    shape: list[int]
    data: list[list[float | int]]
    additional_properties: dict[str, Any] = _attrs_field(init=False, factory=dict)





    def to_dict(self) -> dict[str, Any]:
        agent = self.agent

        version = self.version

        kind = self.kind

        shape = self.shape



        data = []
        for data_item_data in self.data:
            data_item = []
            for data_item_item_data in data_item_data:
                data_item_item: float | int
                data_item_item = data_item_item_data
                data_item.append(data_item_item)


            data.append(data_item)




        field_dict: dict[str, Any] = {}
        field_dict.update(self.additional_properties)
        field_dict.update({
            "agent": agent,
            "version": version,
            "kind": kind,
            "shape": shape,
            "data": data,
        })

        return field_dict



    @classmethod
    def from_dict(cls: type[T], src_dict: Mapping[str, Any]) -> T:
        d = dict(src_dict)
        agent = d.pop("agent")

        version = d.pop("version")

        kind = d.pop("kind")

        shape = cast(list[int], d.pop("shape"))


        data = []
        _data = d.pop("data")
        for data_item_data in (_data):
            data_item = []
            _data_item = data_item_data
            for data_item_item_data in (_data_item):
                def _parse_data_item_item(data: object) -> float | int:
                    return cast(float | int, data)

                data_item_item = _parse_data_item_item(data_item_item_data)

                data_item.append(data_item_item)

            data.append(data_item)


        artifact_table = cls(
            agent=agent,
            version=version,
            kind=kind,
            shape=shape,
            data=data,
        )


        artifact_table.additional_properties = d
        return artifact_table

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
