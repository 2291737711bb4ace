from __future__ import annotations

from collections.abc import Mapping
from typing import Any, TypeVar, BinaryIO, TextIO, TYPE_CHECKING, Generator

from attrs import define as _attrs_define
from attrs import field as _attrs_field

from ..types import UNSET, Unset

from ..types import UNSET, Unset
from typing import cast






T = TypeVar("T", bound="StepPublic")



@_attrs_define
class StepPublic:
    """ 
        Attributes:
            state (int):
            action (str):
            state_label (None | str | Unset):
     """

    state: int
    action: str
    state_label: None | str | Unset = UNSET
    additional_properties: dict[str, Any] = _attrs_field(init=False, factory=dict)





    def to_dict(self) -> dict[str, Any]:
        state = self.state

        action = self.action

        state_label: None | str | Unset
        if isinstance(self.state_label, Unset):
            state_label = UNSET
        else:
            state_label = self.state_label


        field_dict: dict[str, Any] = {}
        field_dict.update(self.additional_properties)
        field_dict.update({
            "state": state,
            "action": action,
        })
        if state_label is not UNSET:
            field_dict["state_label"] = state_label

        return field_dict



    @classmethod
    def from_dict(cls: type[T], src_dict: Mapping[str, Any]) -> T:
        d = dict(src_dict)
        state = d.pop("state")

        action = d.pop("action")

        def _parse_state_label(data: object) -> None | str | Unset:
            if data is None:
                return data
            if isinstance(data, Unset):
                return data
            return cast(None | str | Unset, data)

        state_label = _parse_state_label(d.pop("state_label", UNSET))


        step_public = cls(
            state=state,
            action=action,
            state_label=state_label,
        )


        step_public.additional_properties = d
        return step_public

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
