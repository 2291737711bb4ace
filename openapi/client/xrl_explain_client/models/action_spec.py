from __future__ import annotations

from collections.abc import Mapping
from typing import Any, TypeVar, BinaryIO, TextIO, TYPE_CHECKING, Generator

from attrs import define as _attrs_define
from attrs import field as _attrs_field

from ..types import UNSET, Unset

from ..types import UNSET, Unset
from typing import cast






T = TypeVar("T", bound="ActionSpec")



@_attrs_define
class ActionSpec:
    """ 
        Attributes:
            id (str): How clients name the action, e.g. `right`.
            phrase (str): Infinitive phrase for sentences, e.g. `move to the right`.
            gerund (None | str | Unset): Gerund phrase (`moving to the right`); derived from the phrase when omitted.
     """

    id: str
    phrase: str
    gerund: None | str | Unset = UNSET





    def to_dict(self) -> dict[str, Any]:
        id = self.id

        phrase = self.phrase

        gerund: None | str | Unset
        if isinstance(self.gerund, Unset):
            gerund = UNSET
        else:
            gerund = self.gerund


        field_dict: dict[str, Any] = {}

        field_dict.update({
            "id": id,
            "phrase": phrase,
        })
        if gerund is not UNSET:
            field_dict["gerund"] = gerund

        return field_dict



    @classmethod
    def from_dict(cls: type[T], src_dict: Mapping[str, Any]) -> T:
        d = dict(src_dict)
        id = d.pop("id")

        phrase = d.pop("phrase")

        def _parse_gerund(data: object) -> None | str | Unset:
            if data is None:
                return data
            if isinstance(data, Unset):
                return data
            return cast(None | str | Unset, data)

        gerund = _parse_gerund(d.pop("gerund", UNSET))


        action_spec = cls(
            id=id,
            phrase=phrase,
            gerund=gerund,
        )

        return action_spec

