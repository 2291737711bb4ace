from __future__ import annotations

from collections.abc import Mapping
from typing import Any, TypeVar, BinaryIO, TextIO, TYPE_CHECKING, Generator

from attrs import define as _attrs_define
from attrs import field as _attrs_field

from ..types import UNSET, Unset

from ..types import UNSET, Unset
from typing import cast






T = TypeVar("T", bound="ParticipantCreate")



@_attrs_define
class ParticipantCreate:
    """ 
        Attributes:
            participant (None | str | Unset): A pseudonymous code (default: one is made); never a name or an e-mail address.
     """

    participant: None | str | Unset = UNSET





    def to_dict(self) -> dict[str, Any]:
        participant: None | str | Unset
        if isinstance(self.participant, Unset):
            participant = UNSET
        else:
            participant = self.participant


        field_dict: dict[str, Any] = {}

        field_dict.update({
        })
        if participant is not UNSET:
            field_dict["participant"] = participant

        return field_dict



    @classmethod
    def from_dict(cls: type[T], src_dict: Mapping[str, Any]) -> T:
        d = dict(src_dict)
        def _parse_participant(data: object) -> None | str | Unset:
            if data is None:
                return data
            if isinstance(data, Unset):
                return data
            return cast(None | str | Unset, data)

        participant = _parse_participant(d.pop("participant", UNSET))


        participant_create = cls(
            participant=participant,
        )

        return participant_create

