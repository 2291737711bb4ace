from __future__ import annotations

from collections.abc import Mapping
from typing import Any, TypeVar, BinaryIO, TextIO, TYPE_CHECKING, Generator

from attrs import define as _attrs_define
from attrs import field as _attrs_field

from ..types import UNSET, Unset

from ..models.item_summary_scope import ItemSummaryScope
from ..types import UNSET, Unset
from typing import cast

if TYPE_CHECKING:
  from ..models.condition_stats import ConditionStats
  from ..models.test_result import TestResult





T = TypeVar("T", bound="ItemSummary")



@_attrs_define
class ItemSummary:
    """ 
        Attributes:
            item (str):
            scope (ItemSummaryScope):
            conditions (list[ConditionStats]):
            test (None | TestResult): The test the design calls for (null: the design has none, or too few participants).
            note (str | Unset):  Default: ''.
     """

    item: str
    scope: ItemSummaryScope
    conditions: list[ConditionStats]
    test: None | TestResult
    note: str | Unset = ''
    additional_properties: dict[str, Any] = _attrs_field(init=False, factory=dict)





    def to_dict(self) -> dict[str, Any]:
        from ..models.condition_stats import ConditionStats # noqa: PLC0415
        from ..models.test_result import TestResult # noqa: PLC0415
        item = self.item

        scope = self.scope.value

        conditions = []
        for conditions_item_data in self.conditions:
            conditions_item = conditions_item_data.to_dict()
            conditions.append(conditions_item)



        test: dict[str, Any] | None
        if isinstance(self.test, TestResult):
            test = self.test.to_dict()
        else:
            test = self.test

        note = self.note


        field_dict: dict[str, Any] = {}
        field_dict.update(self.additional_properties)
        field_dict.update({
            "item": item,
            "scope": scope,
            "conditions": conditions,
            "test": test,
        })
        if note is not UNSET:
            field_dict["note"] = note

        return field_dict



    @classmethod
    def from_dict(cls: type[T], src_dict: Mapping[str, Any]) -> T:
        from ..models.condition_stats import ConditionStats # noqa: PLC0415
        from ..models.test_result import TestResult # noqa: PLC0415
        d = dict(src_dict)
        item = d.pop("item")

        scope = ItemSummaryScope(d.pop("scope"))




        conditions = []
        _conditions = d.pop("conditions")
        for conditions_item_data in (_conditions):
            conditions_item = ConditionStats.from_dict(conditions_item_data)



            conditions.append(conditions_item)


        def _parse_test(data: object) -> None | TestResult:
            if data is None:
                return data
            try:
                if not isinstance(data, dict):
                    raise TypeError()
                test_type_0 = TestResult.from_dict(data)



                return test_type_0
            except (TypeError, ValueError, AttributeError, KeyError):
                pass
            return cast(None | TestResult, data)

        test = _parse_test(d.pop("test"))


        note = d.pop("note", UNSET)

        item_summary = cls(
            item=item,
            scope=scope,
            conditions=conditions,
            test=test,
            note=note,
        )


        item_summary.additional_properties = d
        return item_summary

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
