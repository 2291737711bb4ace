from __future__ import annotations

from collections.abc import Mapping
from typing import Any, TypeVar, BinaryIO, TextIO, TYPE_CHECKING, Generator

from attrs import define as _attrs_define
from attrs import field as _attrs_field

from ..types import UNSET, Unset

from typing import cast

if TYPE_CHECKING:
  from ..models.codebook_columns import CodebookColumns
  from ..models.condition import Condition
  from ..models.item import Item





T = TypeVar("T", bound="Codebook")



@_attrs_define
class Codebook:
    """ 
        Attributes:
            study (str):
            version (int):
            design (str):
            columns (CodebookColumns):
            conditions (list[Condition]):
            items (list[Item]):
            questionnaire (list[Item]):
     """

    study: str
    version: int
    design: str
    columns: CodebookColumns
    conditions: list[Condition]
    items: list[Item]
    questionnaire: list[Item]
    additional_properties: dict[str, Any] = _attrs_field(init=False, factory=dict)





    def to_dict(self) -> dict[str, Any]:
        from ..models.codebook_columns import CodebookColumns # noqa: PLC0415
        from ..models.condition import Condition # noqa: PLC0415
        from ..models.item import Item # noqa: PLC0415
        study = self.study

        version = self.version

        design = self.design

        columns = self.columns.to_dict()

        conditions = []
        for conditions_item_data in self.conditions:
            conditions_item = conditions_item_data.to_dict()
            conditions.append(conditions_item)



        items = []
        for items_item_data in self.items:
            items_item = items_item_data.to_dict()
            items.append(items_item)



        questionnaire = []
        for questionnaire_item_data in self.questionnaire:
            questionnaire_item = questionnaire_item_data.to_dict()
            questionnaire.append(questionnaire_item)




        field_dict: dict[str, Any] = {}
        field_dict.update(self.additional_properties)
        field_dict.update({
            "study": study,
            "version": version,
            "design": design,
            "columns": columns,
            "conditions": conditions,
            "items": items,
            "questionnaire": questionnaire,
        })

        return field_dict



    @classmethod
    def from_dict(cls: type[T], src_dict: Mapping[str, Any]) -> T:
        from ..models.codebook_columns import CodebookColumns # noqa: PLC0415
        from ..models.condition import Condition # noqa: PLC0415
        from ..models.item import Item # noqa: PLC0415
        d = dict(src_dict)
        study = d.pop("study")

        version = d.pop("version")

        design = d.pop("design")

        columns = CodebookColumns.from_dict(d.pop("columns"))




        conditions = []
        _conditions = d.pop("conditions")
        for conditions_item_data in (_conditions):
            conditions_item = Condition.from_dict(conditions_item_data)



            conditions.append(conditions_item)


        items = []
        _items = d.pop("items")
        for items_item_data in (_items):
            items_item = Item.from_dict(items_item_data)



            items.append(items_item)


        questionnaire = []
        _questionnaire = d.pop("questionnaire")
        for questionnaire_item_data in (_questionnaire):
            questionnaire_item = Item.from_dict(questionnaire_item_data)



            questionnaire.append(questionnaire_item)


        codebook = cls(
            study=study,
            version=version,
            design=design,
            columns=columns,
            conditions=conditions,
            items=items,
            questionnaire=questionnaire,
        )


        codebook.additional_properties = d
        return codebook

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
