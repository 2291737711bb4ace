from __future__ import annotations

from collections.abc import Mapping
from typing import Any, TypeVar, BinaryIO, TextIO, TYPE_CHECKING, Generator

from attrs import define as _attrs_define
from attrs import field as _attrs_field

from ..types import UNSET, Unset







T = TypeVar("T", bound="TrialRating")



@_attrs_define
class TrialRating:
    """ 
        Attributes:
            participant (str): Chosen by the study; stored as text, shown only as text.
            rating (int): How useful the explanation was to understand the robot's behaviour: 1 (not at all) to 5 (very).
     """

    participant: str
    rating: int





    def to_dict(self) -> dict[str, Any]:
        participant = self.participant

        rating = self.rating


        field_dict: dict[str, Any] = {}

        field_dict.update({
            "participant": participant,
            "rating": rating,
        })

        return field_dict



    @classmethod
    def from_dict(cls: type[T], src_dict: Mapping[str, Any]) -> T:
        d = dict(src_dict)
        participant = d.pop("participant")

        rating = d.pop("rating")

        trial_rating = cls(
            participant=participant,
            rating=rating,
        )

        return trial_rating

