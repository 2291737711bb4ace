from __future__ import annotations

from collections.abc import Mapping
from typing import Any, TypeVar, BinaryIO, TextIO, TYPE_CHECKING, Generator

from attrs import define as _attrs_define
from attrs import field as _attrs_field

from ..types import UNSET, Unset

from ..models.item_kind import ItemKind
from ..types import UNSET, Unset
from typing import cast

if TYPE_CHECKING:
  from ..models.option import Option





T = TypeVar("T", bound="Item")



@_attrs_define
class Item:
    """ A question: a Likert item (integers `min` to `max`, `low` and `high` its anchors) or a
    choice among `options`.

        Attributes:
            id (str): The item's id: the export's `item` column.
            text (str):
            kind (ItemKind | Unset):  Default: ItemKind.LIKERT.
            min_ (int | Unset):  Default: 1.
            max_ (int | Unset):  Default: 5.
            low (str | Unset): The anchor of `min`. Default: ''.
            high (str | Unset): The anchor of `max`. Default: ''.
            reverse (bool | Unset): Reverse-scored: score = min + max - response. Default: False.
            options (list[Option] | Unset):
            expected (int | None | str | Unset): An attention check: the response an attentive participant gives.
     """

    id: str
    text: str
    kind: ItemKind | Unset = ItemKind.LIKERT
    min_: int | Unset = 1
    max_: int | Unset = 5
    low: str | Unset = ''
    high: str | Unset = ''
    reverse: bool | Unset = False
    options: list[Option] | Unset = UNSET
    expected: int | None | str | Unset = UNSET





    def to_dict(self) -> dict[str, Any]:
        from ..models.option import Option # noqa: PLC0415
        id = self.id

        text = self.text

        kind: str | Unset = UNSET
        if not isinstance(self.kind, Unset):
            kind = self.kind.value


        min_ = self.min_

        max_ = self.max_

        low = self.low

        high = self.high

        reverse = self.reverse

        options: list[dict[str, Any]] | Unset = UNSET
        if not isinstance(self.options, Unset):
            options = []
            for options_item_data in self.options:
                options_item = options_item_data.to_dict()
                options.append(options_item)



        expected: int | None | str | Unset
        if isinstance(self.expected, Unset):
            expected = UNSET
        else:
            expected = self.expected


        field_dict: dict[str, Any] = {}

        field_dict.update({
            "id": id,
            "text": text,
        })
        if kind is not UNSET:
            field_dict["kind"] = kind
        if min_ is not UNSET:
            field_dict["min"] = min_
        if max_ is not UNSET:
            field_dict["max"] = max_
        if low is not UNSET:
            field_dict["low"] = low
        if high is not UNSET:
            field_dict["high"] = high
        if reverse is not UNSET:
            field_dict["reverse"] = reverse
        if options is not UNSET:
            field_dict["options"] = options
        if expected is not UNSET:
            field_dict["expected"] = expected

        return field_dict



    @classmethod
    def from_dict(cls: type[T], src_dict: Mapping[str, Any]) -> T:
        from ..models.option import Option # noqa: PLC0415
        d = dict(src_dict)
        id = d.pop("id")

        text = d.pop("text")

        _kind = d.pop("kind", UNSET)
        kind: ItemKind | Unset
        if isinstance(_kind,  Unset):
            kind = UNSET
        else:
            kind = ItemKind(_kind)




        min_ = d.pop("min", UNSET)

        max_ = d.pop("max", UNSET)

        low = d.pop("low", UNSET)

        high = d.pop("high", UNSET)

        reverse = d.pop("reverse", UNSET)

        _options = d.pop("options", UNSET)
        options: list[Option] | Unset = UNSET
        if _options is not UNSET:
            options = []
            for options_item_data in _options:
                options_item = Option.from_dict(options_item_data)



                options.append(options_item)


        def _parse_expected(data: object) -> int | None | str | Unset:
            if data is None:
                return data
            if isinstance(data, Unset):
                return data
            return cast(int | None | str | Unset, data)

        expected = _parse_expected(d.pop("expected", UNSET))


        item = cls(
            id=id,
            text=text,
            kind=kind,
            min_=min_,
            max_=max_,
            low=low,
            high=high,
            reverse=reverse,
            options=options,
            expected=expected,
        )

        return item

