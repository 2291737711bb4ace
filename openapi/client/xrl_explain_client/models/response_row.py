from __future__ import annotations

from collections.abc import Mapping
from typing import Any, TypeVar, BinaryIO, TextIO, TYPE_CHECKING, Generator

from attrs import define as _attrs_define
from attrs import field as _attrs_field

from ..types import UNSET, Unset

from typing import cast
import datetime






T = TypeVar("T", bound="ResponseRow")



@_attrs_define
class ResponseRow:
    """ One row of the tidy export: one response of one participant to one item.

        Attributes:
            study (str):
            version (int):
            participant (str):
            condition (str):
            order (str): The participant's conditions in the order met, `>`-joined.
            trial (int | None): The trial's number for this participant (null: the questionnaire).
            state (None | str):
            chosen_action (None | str):
            style (None | str):
            method (None | str):
            explanation (None | str):
            counterfactuals (list[str] | None):
            item (str):
            response (str):
            score (float):
            shown_at (datetime.datetime | None):
            responded_at (datetime.datetime):
     """

    study: str
    version: int
    participant: str
    condition: str
    order: str
    trial: int | None
    state: None | str
    chosen_action: None | str
    style: None | str
    method: None | str
    explanation: None | str
    counterfactuals: list[str] | None
    item: str
    response: str
    score: float
    shown_at: datetime.datetime | None
    responded_at: datetime.datetime
    additional_properties: dict[str, Any] = _attrs_field(init=False, factory=dict)





    def to_dict(self) -> dict[str, Any]:
        study = self.study

        version = self.version

        participant = self.participant

        condition = self.condition

        order = self.order

        trial: int | None
        trial = self.trial

        state: None | str
        state = self.state

        chosen_action: None | str
        chosen_action = self.chosen_action

        style: None | str
        style = self.style

        method: None | str
        method = self.method

        explanation: None | str
        explanation = self.explanation

        counterfactuals: list[str] | None
        if isinstance(self.counterfactuals, list):
            counterfactuals = self.counterfactuals


        else:
            counterfactuals = self.counterfactuals

        item = self.item

        response = self.response

        score = self.score

        shown_at: None | str
        if isinstance(self.shown_at, datetime.datetime):
            shown_at = self.shown_at.isoformat()
        else:
            shown_at = self.shown_at

        responded_at = self.responded_at.isoformat()


        field_dict: dict[str, Any] = {}
        field_dict.update(self.additional_properties)
        field_dict.update({
            "study": study,
            "version": version,
            "participant": participant,
            "condition": condition,
            "order": order,
            "trial": trial,
            "state": state,
            "chosen_action": chosen_action,
            "style": style,
            "method": method,
            "explanation": explanation,
            "counterfactuals": counterfactuals,
            "item": item,
            "response": response,
            "score": score,
            "shown_at": shown_at,
            "responded_at": responded_at,
        })

        return field_dict



    @classmethod
    def from_dict(cls: type[T], src_dict: Mapping[str, Any]) -> T:
        d = dict(src_dict)
        study = d.pop("study")

        version = d.pop("version")

        participant = d.pop("participant")

        condition = d.pop("condition")

        order = d.pop("order")

        def _parse_trial(data: object) -> int | None:
            if data is None:
                return data
            return cast(int | None, data)

        trial = _parse_trial(d.pop("trial"))


        def _parse_state(data: object) -> None | str:
            if data is None:
                return data
            return cast(None | str, data)

        state = _parse_state(d.pop("state"))


        def _parse_chosen_action(data: object) -> None | str:
            if data is None:
                return data
            return cast(None | str, data)

        chosen_action = _parse_chosen_action(d.pop("chosen_action"))


        def _parse_style(data: object) -> None | str:
            if data is None:
                return data
            return cast(None | str, data)

        style = _parse_style(d.pop("style"))


        def _parse_method(data: object) -> None | str:
            if data is None:
                return data
            return cast(None | str, data)

        method = _parse_method(d.pop("method"))


        def _parse_explanation(data: object) -> None | str:
            if data is None:
                return data
            return cast(None | str, data)

        explanation = _parse_explanation(d.pop("explanation"))


        def _parse_counterfactuals(data: object) -> list[str] | None:
            if data is None:
                return data
            try:
                if not isinstance(data, list):
                    raise TypeError()
                counterfactuals_type_0 = cast(list[str], data)

                return counterfactuals_type_0
            except (TypeError, ValueError, AttributeError, KeyError):
                pass
            return cast(list[str] | None, data)

        counterfactuals = _parse_counterfactuals(d.pop("counterfactuals"))


        item = d.pop("item")

        response = d.pop("response")

        score = d.pop("score")

        def _parse_shown_at(data: object) -> datetime.datetime | None:
            if data is None:
                return data
            try:
                if not isinstance(data, str):
                    raise TypeError()
                shown_at_type_0 = datetime.datetime.fromisoformat(data)



                return shown_at_type_0
            except (TypeError, ValueError, AttributeError, KeyError):
                pass
            return cast(datetime.datetime | None, data)

        shown_at = _parse_shown_at(d.pop("shown_at"))


        responded_at = datetime.datetime.fromisoformat(d.pop("responded_at"))




        response_row = cls(
            study=study,
            version=version,
            participant=participant,
            condition=condition,
            order=order,
            trial=trial,
            state=state,
            chosen_action=chosen_action,
            style=style,
            method=method,
            explanation=explanation,
            counterfactuals=counterfactuals,
            item=item,
            response=response,
            score=score,
            shown_at=shown_at,
            responded_at=responded_at,
        )


        response_row.additional_properties = d
        return response_row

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
