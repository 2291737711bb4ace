from __future__ import annotations

from collections.abc import Mapping
from typing import Any, TypeVar, BinaryIO, TextIO, TYPE_CHECKING, Generator

from attrs import define as _attrs_define
from attrs import field as _attrs_field

from ..types import UNSET, Unset

from typing import cast
import datetime

if TYPE_CHECKING:
  from ..models.step_public import StepPublic





T = TypeVar("T", bound="EpisodeDetail")



@_attrs_define
class EpisodeDetail:
    """ 
        Attributes:
            episode_id (str):
            version (int):
            success (bool):
            n_steps (int):
            created_at (datetime.datetime):
            steps (list[StepPublic]):
     """

    episode_id: str
    version: int
    success: bool
    n_steps: int
    created_at: datetime.datetime
    steps: list[StepPublic]
    additional_properties: dict[str, Any] = _attrs_field(init=False, factory=dict)





    def to_dict(self) -> dict[str, Any]:
        from ..models.step_public import StepPublic # noqa: PLC0415
        episode_id = self.episode_id

        version = self.version

        success = self.success

        n_steps = self.n_steps

        created_at = self.created_at.isoformat()

        steps = []
        for steps_item_data in self.steps:
            steps_item = steps_item_data.to_dict()
            steps.append(steps_item)




        field_dict: dict[str, Any] = {}
        field_dict.update(self.additional_properties)
        field_dict.update({
            "episode_id": episode_id,
            "version": version,
            "success": success,
            "n_steps": n_steps,
            "created_at": created_at,
            "steps": steps,
        })

        return field_dict



    @classmethod
    def from_dict(cls: type[T], src_dict: Mapping[str, Any]) -> T:
        from ..models.step_public import StepPublic # noqa: PLC0415
        d = dict(src_dict)
        episode_id = d.pop("episode_id")

        version = d.pop("version")

        success = d.pop("success")

        n_steps = d.pop("n_steps")

        created_at = datetime.datetime.fromisoformat(d.pop("created_at"))




        steps = []
        _steps = d.pop("steps")
        for steps_item_data in (_steps):
            steps_item = StepPublic.from_dict(steps_item_data)



            steps.append(steps_item)


        episode_detail = cls(
            episode_id=episode_id,
            version=version,
            success=success,
            n_steps=n_steps,
            created_at=created_at,
            steps=steps,
        )


        episode_detail.additional_properties = d
        return episode_detail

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
