from __future__ import annotations

from collections.abc import Mapping
from typing import Any, TypeVar, BinaryIO, TextIO, TYPE_CHECKING, Generator

from attrs import define as _attrs_define
from attrs import field as _attrs_field

from ..types import UNSET, Unset

from ..types import UNSET, Unset
from typing import cast

if TYPE_CHECKING:
  from ..models.responses_responses import ResponsesResponses





T = TypeVar("T", bound="Responses")



@_attrs_define
class Responses:
    """ Answers to every item asked (per-trial items, or the questionnaire), sent once.

        Attributes:
            responses (ResponsesResponses):
            participant (None | str | Unset): The participant's name: only with a key with the manage role on the study's
                agent (or in local mode); otherwise send `token`.
            token (None | str | Unset):
     """

    responses: ResponsesResponses
    participant: None | str | Unset = UNSET
    token: None | str | Unset = UNSET





    def to_dict(self) -> dict[str, Any]:
        from ..models.responses_responses import ResponsesResponses # noqa: PLC0415
        responses = self.responses.to_dict()

        participant: None | str | Unset
        if isinstance(self.participant, Unset):
            participant = UNSET
        else:
            participant = self.participant

        token: None | str | Unset
        if isinstance(self.token, Unset):
            token = UNSET
        else:
            token = self.token


        field_dict: dict[str, Any] = {}

        field_dict.update({
            "responses": responses,
        })
        if participant is not UNSET:
            field_dict["participant"] = participant
        if token is not UNSET:
            field_dict["token"] = token

        return field_dict



    @classmethod
    def from_dict(cls: type[T], src_dict: Mapping[str, Any]) -> T:
        from ..models.responses_responses import ResponsesResponses # noqa: PLC0415
        d = dict(src_dict)
        responses = ResponsesResponses.from_dict(d.pop("responses"))




        def _parse_participant(data: object) -> None | str | Unset:
            if data is None:
                return data
            if isinstance(data, Unset):
                return data
            return cast(None | str | Unset, data)

        participant = _parse_participant(d.pop("participant", UNSET))


        def _parse_token(data: object) -> None | str | Unset:
            if data is None:
                return data
            if isinstance(data, Unset):
                return data
            return cast(None | str | Unset, data)

        token = _parse_token(d.pop("token", UNSET))


        responses = cls(
            responses=responses,
            participant=participant,
            token=token,
        )

        return responses

