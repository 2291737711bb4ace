from __future__ import annotations

from collections.abc import Mapping
from typing import Any, TypeVar, BinaryIO, TextIO, TYPE_CHECKING, Generator

from attrs import define as _attrs_define
from attrs import field as _attrs_field

from ..types import UNSET, Unset

from typing import cast






T = TypeVar("T", bound="StepIn")



@_attrs_define
class StepIn:
    """ 
        Attributes:
            state (int | str): State id or label.
            action (str): Action id.
     """

    state: int | str
    action: str





    def to_dict(self) -> dict[str, Any]:
        state: int | str
        state = self.state

        action = self.action


        field_dict: dict[str, Any] = {}

        field_dict.update({
            "state": state,
            "action": action,
        })

        return field_dict



    @classmethod
    def from_dict(cls: type[T], src_dict: Mapping[str, Any]) -> T:
        d = dict(src_dict)
        def _parse_state(data: object) -> int | str:
            return cast(int | str, data)

        state = _parse_state(d.pop("state"))


        action = d.pop("action")

        step_in = cls(
            state=state,
            action=action,
        )

        return step_in

