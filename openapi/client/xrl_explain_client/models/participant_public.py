from __future__ import annotations

from collections.abc import Mapping
from typing import Any, TypeVar, BinaryIO, TextIO, TYPE_CHECKING, Generator

from attrs import define as _attrs_define
from attrs import field as _attrs_field

from ..types import UNSET, Unset







T = TypeVar("T", bound="ParticipantPublic")



@_attrs_define
class ParticipantPublic:
    """ An invited participant; the token is shown this once (only its SHA-256 is kept).

        Attributes:
            study (str):
            participant (str):
            token (str): Give it to the participant: it is their access to the study's trials, as `?token=` in the study
                page's URL.
            url (str): The study page for this participant, token included.
     """

    study: str
    participant: str
    token: str
    url: str
    additional_properties: dict[str, Any] = _attrs_field(init=False, factory=dict)





    def to_dict(self) -> dict[str, Any]:
        study = self.study

        participant = self.participant

        token = self.token

        url = self.url


        field_dict: dict[str, Any] = {}
        field_dict.update(self.additional_properties)
        field_dict.update({
            "study": study,
            "participant": participant,
            "token": token,
            "url": url,
        })

        return field_dict



    @classmethod
    def from_dict(cls: type[T], src_dict: Mapping[str, Any]) -> T:
        d = dict(src_dict)
        study = d.pop("study")

        participant = d.pop("participant")

        token = d.pop("token")

        url = d.pop("url")

        participant_public = cls(
            study=study,
            participant=participant,
            token=token,
            url=url,
        )


        participant_public.additional_properties = d
        return participant_public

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
