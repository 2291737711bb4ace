from __future__ import annotations

from collections.abc import Mapping
from typing import Any, TypeVar, BinaryIO, TextIO, TYPE_CHECKING, Generator

from attrs import define as _attrs_define
from attrs import field as _attrs_field

from ..types import UNSET, Unset

from ..types import UNSET, Unset
from typing import cast

if TYPE_CHECKING:
  from ..models.step_in import StepIn





T = TypeVar("T", bound="EpisodeIn")



@_attrs_define
class EpisodeIn:
    """ 
        Attributes:
            episode_id (str): Chosen by the client; re-sending it changes nothing.
            steps (list[StepIn]): The state-action pairs, in order.
            success (bool): Whether the episode reached the goal.
            version (int | None | Unset): Version whose memory counts the episode updates; default the `production` alias,
                else the latest version.
     """

    episode_id: str
    steps: list[StepIn]
    success: bool
    version: int | None | Unset = UNSET





    def to_dict(self) -> dict[str, Any]:
        from ..models.step_in import StepIn # noqa: PLC0415
        episode_id = self.episode_id

        steps = []
        for steps_item_data in self.steps:
            steps_item = steps_item_data.to_dict()
            steps.append(steps_item)



        success = self.success

        version: int | None | Unset
        if isinstance(self.version, Unset):
            version = UNSET
        else:
            version = self.version


        field_dict: dict[str, Any] = {}

        field_dict.update({
            "episode_id": episode_id,
            "steps": steps,
            "success": success,
        })
        if version is not UNSET:
            field_dict["version"] = version

        return field_dict



    @classmethod
    def from_dict(cls: type[T], src_dict: Mapping[str, Any]) -> T:
        from ..models.step_in import StepIn # noqa: PLC0415
        d = dict(src_dict)
        episode_id = d.pop("episode_id")

        steps = []
        _steps = d.pop("steps")
        for steps_item_data in (_steps):
            steps_item = StepIn.from_dict(steps_item_data)



            steps.append(steps_item)


        success = d.pop("success")

        def _parse_version(data: object) -> int | None | Unset:
            if data is None:
                return data
            if isinstance(data, Unset):
                return data
            return cast(int | None | Unset, data)

        version = _parse_version(d.pop("version", UNSET))


        episode_in = cls(
            episode_id=episode_id,
            steps=steps,
            success=success,
            version=version,
        )

        return episode_in

