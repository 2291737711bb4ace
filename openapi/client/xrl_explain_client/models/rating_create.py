from __future__ import annotations

from collections.abc import Mapping
from typing import Any, TypeVar, BinaryIO, TextIO, TYPE_CHECKING, Generator

from attrs import define as _attrs_define
from attrs import field as _attrs_field

from ..types import UNSET, Unset

from ..models.rating_create_method import RatingCreateMethod
from ..models.rating_create_source import RatingCreateSource
from ..models.rating_create_style import RatingCreateStyle
from ..types import UNSET, Unset
from typing import cast






T = TypeVar("T", bound="RatingCreate")



@_attrs_define
class RatingCreate:
    """ A rating of an explanation read on an agent's page or its live view.

        Attributes:
            agent (str): URL-safe: letters, digits, . _ -
            version (int):
            state (int | str): The state as asked: id or label.
            chosen_action (str): URL-safe: letters, digits, . _ -
            style (RatingCreateStyle):
            method (RatingCreateMethod):
            explanation (str): The sentence the person read.
            rating (int): How useful the explanation was to understand the robot's behaviour: 1 (not at all) to 5 (very).
            participant (str | Unset): Chosen by the study; stored as text, shown only as text. Default: ''.
            source (RatingCreateSource | Unset):  Default: RatingCreateSource.PANEL.
     """

    agent: str
    version: int
    state: int | str
    chosen_action: str
    style: RatingCreateStyle
    method: RatingCreateMethod
    explanation: str
    rating: int
    participant: str | Unset = ''
    source: RatingCreateSource | Unset = RatingCreateSource.PANEL





    def to_dict(self) -> dict[str, Any]:
        agent = self.agent

        version = self.version

        state: int | str
        state = self.state

        chosen_action = self.chosen_action

        style = self.style.value

        method = self.method.value

        explanation = self.explanation

        rating = self.rating

        participant = self.participant

        source: str | Unset = UNSET
        if not isinstance(self.source, Unset):
            source = self.source.value



        field_dict: dict[str, Any] = {}

        field_dict.update({
            "agent": agent,
            "version": version,
            "state": state,
            "chosen_action": chosen_action,
            "style": style,
            "method": method,
            "explanation": explanation,
            "rating": rating,
        })
        if participant is not UNSET:
            field_dict["participant"] = participant
        if source is not UNSET:
            field_dict["source"] = source

        return field_dict



    @classmethod
    def from_dict(cls: type[T], src_dict: Mapping[str, Any]) -> T:
        d = dict(src_dict)
        agent = d.pop("agent")

        version = d.pop("version")

        def _parse_state(data: object) -> int | str:
            return cast(int | str, data)

        state = _parse_state(d.pop("state"))


        chosen_action = d.pop("chosen_action")

        style = RatingCreateStyle(d.pop("style"))




        method = RatingCreateMethod(d.pop("method"))




        explanation = d.pop("explanation")

        rating = d.pop("rating")

        participant = d.pop("participant", UNSET)

        _source = d.pop("source", UNSET)
        source: RatingCreateSource | Unset
        if isinstance(_source,  Unset):
            source = UNSET
        else:
            source = RatingCreateSource(_source)




        rating_create = cls(
            agent=agent,
            version=version,
            state=state,
            chosen_action=chosen_action,
            style=style,
            method=method,
            explanation=explanation,
            rating=rating,
            participant=participant,
            source=source,
        )

        return rating_create

