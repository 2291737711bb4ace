from __future__ import annotations

from collections.abc import Mapping
from typing import Any, TypeVar, BinaryIO, TextIO, TYPE_CHECKING, Generator

from attrs import define as _attrs_define
from attrs import field as _attrs_field

from ..types import UNSET, Unset

from typing import cast

if TYPE_CHECKING:
  from ..models.item_summary import ItemSummary
  from ..models.style_summary import StyleSummary





T = TypeVar("T", bound="StudySummary")



@_attrs_define
class StudySummary:
    """ 
        Attributes:
            study (str):
            version (int):
            design (str):
            participants (int): Participants with a response.
            count (int): Responses.
            styles (list[StyleSummary]): The first per-trial item's responses per condition, each response a value.
            items (list[ItemSummary]):
            attention_failed (list[str]): Participants who missed an attention check (kept in the numbers: exclude them
                yourself).
     """

    study: str
    version: int
    design: str
    participants: int
    count: int
    styles: list[StyleSummary]
    items: list[ItemSummary]
    attention_failed: list[str]
    additional_properties: dict[str, Any] = _attrs_field(init=False, factory=dict)





    def to_dict(self) -> dict[str, Any]:
        from ..models.item_summary import ItemSummary # noqa: PLC0415
        from ..models.style_summary import StyleSummary # noqa: PLC0415
        study = self.study

        version = self.version

        design = self.design

        participants = self.participants

        count = self.count

        styles = []
        for styles_item_data in self.styles:
            styles_item = styles_item_data.to_dict()
            styles.append(styles_item)



        items = []
        for items_item_data in self.items:
            items_item = items_item_data.to_dict()
            items.append(items_item)



        attention_failed = self.attention_failed




        field_dict: dict[str, Any] = {}
        field_dict.update(self.additional_properties)
        field_dict.update({
            "study": study,
            "version": version,
            "design": design,
            "participants": participants,
            "count": count,
            "styles": styles,
            "items": items,
            "attention_failed": attention_failed,
        })

        return field_dict



    @classmethod
    def from_dict(cls: type[T], src_dict: Mapping[str, Any]) -> T:
        from ..models.item_summary import ItemSummary # noqa: PLC0415
        from ..models.style_summary import StyleSummary # noqa: PLC0415
        d = dict(src_dict)
        study = d.pop("study")

        version = d.pop("version")

        design = d.pop("design")

        participants = d.pop("participants")

        count = d.pop("count")

        styles = []
        _styles = d.pop("styles")
        for styles_item_data in (_styles):
            styles_item = StyleSummary.from_dict(styles_item_data)



            styles.append(styles_item)


        items = []
        _items = d.pop("items")
        for items_item_data in (_items):
            items_item = ItemSummary.from_dict(items_item_data)



            items.append(items_item)


        attention_failed = cast(list[str], d.pop("attention_failed"))


        study_summary = cls(
            study=study,
            version=version,
            design=design,
            participants=participants,
            count=count,
            styles=styles,
            items=items,
            attention_failed=attention_failed,
        )


        study_summary.additional_properties = d
        return study_summary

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
