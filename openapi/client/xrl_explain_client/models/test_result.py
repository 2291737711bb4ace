from __future__ import annotations

from collections.abc import Mapping
from typing import Any, TypeVar, BinaryIO, TextIO, TYPE_CHECKING, Generator

from attrs import define as _attrs_define
from attrs import field as _attrs_field

from ..types import UNSET, Unset

from ..models.test_result_effect import TestResultEffect
from ..models.test_result_name import TestResultName
from typing import cast






T = TypeVar("T", bound="TestResult")



@_attrs_define
class TestResult:
    """ 
        Attributes:
            name (TestResultName):
            statistic (float):
            p (float | None): Two-sided; null where SciPy cannot give one.
            effect (TestResultEffect):
            effect_size (float | None):
            n (int): Participants in the test (within: those with every condition).
     """

    name: TestResultName
    statistic: float
    p: float | None
    effect: TestResultEffect
    effect_size: float | None
    n: int
    additional_properties: dict[str, Any] = _attrs_field(init=False, factory=dict)





    def to_dict(self) -> dict[str, Any]:
        name = self.name.value

        statistic = self.statistic

        p: float | None
        p = self.p

        effect = self.effect.value

        effect_size: float | None
        effect_size = self.effect_size

        n = self.n


        field_dict: dict[str, Any] = {}
        field_dict.update(self.additional_properties)
        field_dict.update({
            "name": name,
            "statistic": statistic,
            "p": p,
            "effect": effect,
            "effect_size": effect_size,
            "n": n,
        })

        return field_dict



    @classmethod
    def from_dict(cls: type[T], src_dict: Mapping[str, Any]) -> T:
        d = dict(src_dict)
        name = TestResultName(d.pop("name"))




        statistic = d.pop("statistic")

        def _parse_p(data: object) -> float | None:
            if data is None:
                return data
            return cast(float | None, data)

        p = _parse_p(d.pop("p"))


        effect = TestResultEffect(d.pop("effect"))




        def _parse_effect_size(data: object) -> float | None:
            if data is None:
                return data
            return cast(float | None, data)

        effect_size = _parse_effect_size(d.pop("effect_size"))


        n = d.pop("n")

        test_result = cls(
            name=name,
            statistic=statistic,
            p=p,
            effect=effect,
            effect_size=effect_size,
            n=n,
        )


        test_result.additional_properties = d
        return test_result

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
