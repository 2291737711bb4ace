from __future__ import annotations

from collections.abc import Mapping
from typing import Any, TypeVar, BinaryIO, TextIO, TYPE_CHECKING, Generator

from attrs import define as _attrs_define
from attrs import field as _attrs_field

from ..types import UNSET, Unset

from ..models.condition_method_type_0 import ConditionMethodType0
from ..models.condition_style import ConditionStyle
from ..types import UNSET, Unset
from typing import cast






T = TypeVar("T", bound="Condition")



@_attrs_define
class Condition:
    """ One level of the study's independent variable: how the explanation is shown.

        Attributes:
            name (str): Its name in the export and the summary.
            style (ConditionStyle):
            counterfactuals (bool | Unset): Also why not each other action (`probability` with it: the paper's probability
                with counterfactuals). Default: False.
            method (ConditionMethodType0 | None | Unset): The probability-of-success method (default: the agent's).
     """

    name: str
    style: ConditionStyle
    counterfactuals: bool | Unset = False
    method: ConditionMethodType0 | None | Unset = UNSET





    def to_dict(self) -> dict[str, Any]:
        name = self.name

        style = self.style.value

        counterfactuals = self.counterfactuals

        method: None | str | Unset
        if isinstance(self.method, Unset):
            method = UNSET
        elif isinstance(self.method, ConditionMethodType0):
            method = self.method.value
        else:
            method = self.method


        field_dict: dict[str, Any] = {}

        field_dict.update({
            "name": name,
            "style": style,
        })
        if counterfactuals is not UNSET:
            field_dict["counterfactuals"] = counterfactuals
        if method is not UNSET:
            field_dict["method"] = method

        return field_dict



    @classmethod
    def from_dict(cls: type[T], src_dict: Mapping[str, Any]) -> T:
        d = dict(src_dict)
        name = d.pop("name")

        style = ConditionStyle(d.pop("style"))




        counterfactuals = d.pop("counterfactuals", UNSET)

        def _parse_method(data: object) -> ConditionMethodType0 | None | Unset:
            if data is None:
                return data
            if isinstance(data, Unset):
                return data
            try:
                if not isinstance(data, str):
                    raise TypeError()
                method_type_0 = ConditionMethodType0(data)



                return method_type_0
            except (TypeError, ValueError, AttributeError, KeyError):
                pass
            return cast(ConditionMethodType0 | None | Unset, data)

        method = _parse_method(d.pop("method", UNSET))


        condition = cls(
            name=name,
            style=style,
            counterfactuals=counterfactuals,
            method=method,
        )

        return condition

