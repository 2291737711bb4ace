from __future__ import annotations

from collections.abc import Mapping
from typing import Any, TypeVar, BinaryIO, TextIO, TYPE_CHECKING, Generator

from attrs import define as _attrs_define
from attrs import field as _attrs_field

from ..types import UNSET, Unset

from typing import cast

if TYPE_CHECKING:
  from ..models.episode_in import EpisodeIn





T = TypeVar("T", bound="EpisodesIn")



@_attrs_define
class EpisodesIn:
    """ 
        Attributes:
            episodes (list[EpisodeIn]):
     """

    episodes: list[EpisodeIn]





    def to_dict(self) -> dict[str, Any]:
        from ..models.episode_in import EpisodeIn # noqa: PLC0415
        episodes = []
        for episodes_item_data in self.episodes:
            episodes_item = episodes_item_data.to_dict()
            episodes.append(episodes_item)




        field_dict: dict[str, Any] = {}

        field_dict.update({
            "episodes": episodes,
        })

        return field_dict



    @classmethod
    def from_dict(cls: type[T], src_dict: Mapping[str, Any]) -> T:
        from ..models.episode_in import EpisodeIn # noqa: PLC0415
        d = dict(src_dict)
        episodes = []
        _episodes = d.pop("episodes")
        for episodes_item_data in (_episodes):
            episodes_item = EpisodeIn.from_dict(episodes_item_data)



            episodes.append(episodes_item)


        episodes_in = cls(
            episodes=episodes,
        )

        return episodes_in

