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
            data (list[list[float]] | list[list[int]]):
     """

    agent: str
    version: int
    kind: str
    shape: list[int]
    data: list[list[float]] | list[list[int]]
    additional_properties: dict[str, Any] = _attrs_field(init=False, factory=dict)





    def to_dict(self) -> dict[str, Any]:
        agent = self.agent

        version = self.version

        kind = self.kind

        shape = self.shape



        data: list[list[float]] | list[list[int]]
        if isinstance(self.data, list):
            data = []
            for data_type_0_item_data in self.data:
                data_type_0_item = data_type_0_item_data


                data.append(data_type_0_item)


        else:
            data = []
            for data_type_1_item_data in self.data:
                data_type_1_item = data_type_1_item_data


                data.append(data_type_1_item)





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


        def _parse_data(data: object) -> list[list[float]] | list[list[int]]:
            try:
                if not isinstance(data, list):
                    raise TypeError()
                data_type_0 = []
                _data_type_0 = data
                for data_type_0_item_data in (_data_type_0):
                    data_type_0_item = cast(list[float], data_type_0_item_data)

                    data_type_0.append(data_type_0_item)

                return data_type_0
            except (TypeError, ValueError, AttributeError, KeyError):
                pass
            if not isinstance(data, list):
                raise TypeError()
            data_type_1 = []
            _data_type_1 = data
            for data_type_1_item_data in (_data_type_1):
                data_type_1_item = cast(list[int], data_type_1_item_data)

                data_type_1.append(data_type_1_item)

            return data_type_1

        data = _parse_data(d.pop("data"))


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
