from __future__ import annotations

from collections.abc import Mapping
from typing import Any, TypeVar, BinaryIO, TextIO, TYPE_CHECKING, Generator

from attrs import define as _attrs_define
from attrs import field as _attrs_field

from ..types import UNSET, Unset

from ..models.rating_public_method import RatingPublicMethod
from typing import cast
import datetime






T = TypeVar("T", bound="RatingPublic")



@_attrs_define
class RatingPublic:
    """ 
        Attributes:
            id (int):
            study (None | str):
            participant (str):
            source (str):
            agent (str):
            version (int):
            state (str):
            chosen_action (str):
            style (str): probability or q_value (in a study also none).
            method (RatingPublicMethod):
            explanation (str):
            rating (int | None):
            shown_at (datetime.datetime):
            rated_at (datetime.datetime | None):
     """

    id: int
    study: None | str
    participant: str
    source: str
    agent: str
    version: int
    state: str
    chosen_action: str
    style: str
    method: RatingPublicMethod
    explanation: str
    rating: int | None
    shown_at: datetime.datetime
    rated_at: datetime.datetime | None
    additional_properties: dict[str, Any] = _attrs_field(init=False, factory=dict)





    def to_dict(self) -> dict[str, Any]:
        id = self.id

        study: None | str
        study = self.study

        participant = self.participant

        source = self.source

        agent = self.agent

        version = self.version

        state = self.state

        chosen_action = self.chosen_action

        style = self.style

        method = self.method.value

        explanation = self.explanation

        rating: int | None
        rating = self.rating

        shown_at = self.shown_at.isoformat()

        rated_at: None | str
        if isinstance(self.rated_at, datetime.datetime):
            rated_at = self.rated_at.isoformat()
        else:
            rated_at = self.rated_at


        field_dict: dict[str, Any] = {}
        field_dict.update(self.additional_properties)
        field_dict.update({
            "id": id,
            "study": study,
            "participant": participant,
            "source": source,
            "agent": agent,
            "version": version,
            "state": state,
            "chosen_action": chosen_action,
            "style": style,
            "method": method,
            "explanation": explanation,
            "rating": rating,
            "shown_at": shown_at,
            "rated_at": rated_at,
        })

        return field_dict



    @classmethod
    def from_dict(cls: type[T], src_dict: Mapping[str, Any]) -> T:
        d = dict(src_dict)
        id = d.pop("id")

        def _parse_study(data: object) -> None | str:
            if data is None:
                return data
            return cast(None | str, data)

        study = _parse_study(d.pop("study"))


        participant = d.pop("participant")

        source = d.pop("source")

        agent = d.pop("agent")

        version = d.pop("version")

        state = d.pop("state")

        chosen_action = d.pop("chosen_action")

        style = d.pop("style")

        method = RatingPublicMethod(d.pop("method"))




        explanation = d.pop("explanation")

        def _parse_rating(data: object) -> int | None:
            if data is None:
                return data
            return cast(int | None, data)

        rating = _parse_rating(d.pop("rating"))


        shown_at = datetime.datetime.fromisoformat(d.pop("shown_at"))




        def _parse_rated_at(data: object) -> datetime.datetime | None:
            if data is None:
                return data
            try:
                if not isinstance(data, str):
                    raise TypeError()
                rated_at_type_0 = datetime.datetime.fromisoformat(data)



                return rated_at_type_0
            except (TypeError, ValueError, AttributeError, KeyError):
                pass
            return cast(datetime.datetime | None, data)

        rated_at = _parse_rated_at(d.pop("rated_at"))


        rating_public = cls(
            id=id,
            study=study,
            participant=participant,
            source=source,
            agent=agent,
            version=version,
            state=state,
            chosen_action=chosen_action,
            style=style,
            method=method,
            explanation=explanation,
            rating=rating,
            shown_at=shown_at,
            rated_at=rated_at,
        )


        rating_public.additional_properties = d
        return rating_public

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
