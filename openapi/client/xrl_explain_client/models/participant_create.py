from __future__ import annotations

from collections.abc import Mapping
from typing import Any, TypeVar, BinaryIO, TextIO, TYPE_CHECKING, Generator

from attrs import define as _attrs_define
from attrs import field as _attrs_field

from ..types import UNSET, Unset







T = TypeVar("T", bound="ParticipantCreate")



@_attrs_define
class ParticipantCreate:
    """ 
        Attributes:
            participant (str): Chosen by the study; stored as text, shown only as text.
     """

    participant: str





    def to_dict(self) -> dict[str, Any]:
        participant = self.participant


        field_dict: dict[str, Any] = {}

        field_dict.update({
            "participant": participant,
        })

        return field_dict



    @classmethod
    def from_dict(cls: type[T], src_dict: Mapping[str, Any]) -> T:
        d = dict(src_dict)
        participant = d.pop("participant")

        participant_create = cls(
            participant=participant,
        )

        return participant_create

