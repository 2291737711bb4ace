from __future__ import annotations

from collections.abc import Mapping
from typing import Any, TypeVar, BinaryIO, TextIO, TYPE_CHECKING, Generator

from attrs import define as _attrs_define
from attrs import field as _attrs_field

from ..types import UNSET, Unset

from typing import cast

if TYPE_CHECKING:
  from ..models.item import Item





T = TypeVar("T", bound="TrialPublic")



@_attrs_define
class TrialPublic:
    """ One explanation shown to a participant: never says which style or condition it is.

        Attributes:
            trial (int): Answer it with POST .../trials/{trial}/responses.
            study (str):
            number (int): How many trials this participant has been shown.
            total (int): How many trials this participant will be shown.
            agent (str):
            state_label (None | str):
            chosen_action (str):
            explanation (str): The sentence shown (empty: no explanation).
            counterfactuals (list[str]): Why not each other action, when shown.
            items (list[Item]): The questions to answer about it.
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
    items: list[Item]
    additional_properties: dict[str, Any] = _attrs_field(init=False, factory=dict)





    def to_dict(self) -> dict[str, Any]:
        from ..models.item import Item # noqa: PLC0415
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



        items = []
        for items_item_data in self.items:
            items_item = items_item_data.to_dict()
            items.append(items_item)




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
            "items": items,
        })

        return field_dict



    @classmethod
    def from_dict(cls: type[T], src_dict: Mapping[str, Any]) -> T:
        from ..models.item import Item # noqa: PLC0415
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


        items = []
        _items = d.pop("items")
        for items_item_data in (_items):
            items_item = Item.from_dict(items_item_data)



            items.append(items_item)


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
            items=items,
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
