from __future__ import annotations

from collections.abc import Mapping
from typing import Any, TypeVar, BinaryIO, TextIO, TYPE_CHECKING, Generator

from attrs import define as _attrs_define
from attrs import field as _attrs_field

from ..types import UNSET, Unset

from ..models.episode_result_status import EpisodeResultStatus






T = TypeVar("T", bound="EpisodeResult")



@_attrs_define
class EpisodeResult:
    """ 
        Attributes:
            episode_id (str):
            status (EpisodeResultStatus):
            version (int):
     """

    episode_id: str
    status: EpisodeResultStatus
    version: int
    additional_properties: dict[str, Any] = _attrs_field(init=False, factory=dict)





    def to_dict(self) -> dict[str, Any]:
        episode_id = self.episode_id

        status = self.status.value

        version = self.version


        field_dict: dict[str, Any] = {}
        field_dict.update(self.additional_properties)
        field_dict.update({
            "episode_id": episode_id,
            "status": status,
            "version": version,
        })

        return field_dict



    @classmethod
    def from_dict(cls: type[T], src_dict: Mapping[str, Any]) -> T:
        d = dict(src_dict)
        episode_id = d.pop("episode_id")

        status = EpisodeResultStatus(d.pop("status"))




        version = d.pop("version")

        episode_result = cls(
            episode_id=episode_id,
            status=status,
            version=version,
        )


        episode_result.additional_properties = d
        return episode_result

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
