from __future__ import annotations

from collections.abc import Mapping
from typing import Any, TypeVar, BinaryIO, TextIO, TYPE_CHECKING, Generator

from attrs import define as _attrs_define
from attrs import field as _attrs_field

from ..types import UNSET, Unset

from ..types import UNSET, Unset
from typing import cast






T = TypeVar("T", bound="ActionWords")



@_attrs_define
class ActionWords:
    """ New words for an existing action: its id stays.

        Attributes:
            id (str): URL-safe: letters, digits, . _ -
            phrase (str):
            gerund (None | str | Unset):
     """

    id: str
    phrase: str
    gerund: None | str | Unset = UNSET
    additional_properties: dict[str, Any] = _attrs_field(init=False, factory=dict)





    def to_dict(self) -> dict[str, Any]:
        id = self.id

        phrase = self.phrase

        gerund: None | str | Unset
        if isinstance(self.gerund, Unset):
            gerund = UNSET
        else:
            gerund = self.gerund


        field_dict: dict[str, Any] = {}
        field_dict.update(self.additional_properties)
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


        action_words = cls(
            id=id,
            phrase=phrase,
            gerund=gerund,
        )


        action_words.additional_properties = d
        return action_words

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
