from __future__ import annotations

from collections.abc import Mapping
from typing import Any, TypeVar, BinaryIO, TextIO, TYPE_CHECKING, Generator

from attrs import define as _attrs_define
from attrs import field as _attrs_field

from ..types import UNSET, Unset

from typing import cast






T = TypeVar("T", bound="TrialPublic")



@_attrs_define
class TrialPublic:
    """ One explanation shown to a participant: never says which style it is in.

        Attributes:
            trial (int): Rate it with POST .../trials/{trial}/rating.
            study (str):
            number (int): How many explanations this participant has been shown.
            total (int): How many states the study has.
            agent (str):
            state_label (None | str):
            chosen_action (str):
            explanation (str):
            counterfactuals (list[str]):
     """

    trial: int
    study: str
    number: int
    total: int
    agent: str
    state_label: None | str
    chosen_action: str
    explanation: str
    counterfactuals: list[str]
    additional_properties: dict[str, Any] = _attrs_field(init=False, factory=dict)





    def to_dict(self) -> dict[str, Any]:
        trial = self.trial

        study = self.study

        number = self.number

        total = self.total

        agent = self.agent

        state_label: None | str
        state_label = self.state_label

        chosen_action = self.chosen_action

        explanation = self.explanation

        counterfactuals = self.counterfactuals




        field_dict: dict[str, Any] = {}
        field_dict.update(self.additional_properties)
        field_dict.update({
            "trial": trial,
            "study": study,
            "number": number,
            "total": total,
            "agent": agent,
            "state_label": state_label,
            "chosen_action": chosen_action,
            "explanation": explanation,
            "counterfactuals": counterfactuals,
        })

        return field_dict



    @classmethod
    def from_dict(cls: type[T], src_dict: Mapping[str, Any]) -> T:
        d = dict(src_dict)
        trial = d.pop("trial")

        study = d.pop("study")

        number = d.pop("number")

        total = d.pop("total")

        agent = d.pop("agent")

        def _parse_state_label(data: object) -> None | str:
            if data is None:
                return data
            return cast(None | str, data)

        state_label = _parse_state_label(d.pop("state_label"))


        chosen_action = d.pop("chosen_action")

        explanation = d.pop("explanation")

        counterfactuals = cast(list[str], d.pop("counterfactuals"))


        trial_public = cls(
            trial=trial,
            study=study,
            number=number,
            total=total,
            agent=agent,
            state_label=state_label,
            chosen_action=chosen_action,
            explanation=explanation,
            counterfactuals=counterfactuals,
        )


        trial_public.additional_properties = d
        return trial_public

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
