from __future__ import annotations

from collections.abc import Mapping
from typing import Any, TypeVar, BinaryIO, TextIO, TYPE_CHECKING, Generator

from attrs import define as _attrs_define
from attrs import field as _attrs_field

from ..types import UNSET, Unset

from ..types import UNSET, Unset
from typing import cast

if TYPE_CHECKING:
  from ..models.memory_probability import MemoryProbability
  from ..models.probability import Probability





T = TypeVar("T", bound="Probabilities")



@_attrs_define
class Probabilities:
    """ The methods reported, and only those.

        Attributes:
            memory (MemoryProbability | None | Unset):
            learning (None | Probability | Unset):
            introspection (None | Probability | Unset):
     """

    memory: MemoryProbability | None | Unset = UNSET
    learning: None | Probability | Unset = UNSET
    introspection: None | Probability | Unset = UNSET
    additional_properties: dict[str, Any] = _attrs_field(init=False, factory=dict)





    def to_dict(self) -> dict[str, Any]:
        from ..models.memory_probability import MemoryProbability # noqa: PLC0415
        from ..models.probability import Probability # noqa: PLC0415
        memory: dict[str, Any] | None | Unset
        if isinstance(self.memory, Unset):
            memory = UNSET
        elif isinstance(self.memory, MemoryProbability):
            memory = self.memory.to_dict()
        else:
            memory = self.memory

        learning: dict[str, Any] | None | Unset
        if isinstance(self.learning, Unset):
            learning = UNSET
        elif isinstance(self.learning, Probability):
            learning = self.learning.to_dict()
        else:
            learning = self.learning

        introspection: dict[str, Any] | None | Unset
        if isinstance(self.introspection, Unset):
            introspection = UNSET
        elif isinstance(self.introspection, Probability):
            introspection = self.introspection.to_dict()
        else:
            introspection = self.introspection


        field_dict: dict[str, Any] = {}
        field_dict.update(self.additional_properties)
        field_dict.update({
        })
        if memory is not UNSET:
            field_dict["memory"] = memory
        if learning is not UNSET:
            field_dict["learning"] = learning
        if introspection is not UNSET:
            field_dict["introspection"] = introspection

        return field_dict



    @classmethod
    def from_dict(cls: type[T], src_dict: Mapping[str, Any]) -> T:
        from ..models.memory_probability import MemoryProbability # noqa: PLC0415
        from ..models.probability import Probability # noqa: PLC0415
        d = dict(src_dict)
        def _parse_memory(data: object) -> MemoryProbability | None | Unset:
            if data is None:
                return data
            if isinstance(data, Unset):
                return data
            try:
                if not isinstance(data, dict):
                    raise TypeError()
                memory_type_0 = MemoryProbability.from_dict(data)



                return memory_type_0
            except (TypeError, ValueError, AttributeError, KeyError):
                pass
            return cast(MemoryProbability | None | Unset, data)

        memory = _parse_memory(d.pop("memory", UNSET))


        def _parse_learning(data: object) -> None | Probability | Unset:
            if data is None:
                return data
            if isinstance(data, Unset):
                return data
            try:
                if not isinstance(data, dict):
                    raise TypeError()
                learning_type_0 = Probability.from_dict(data)



                return learning_type_0
            except (TypeError, ValueError, AttributeError, KeyError):
                pass
            return cast(None | Probability | Unset, data)

        learning = _parse_learning(d.pop("learning", UNSET))


        def _parse_introspection(data: object) -> None | Probability | Unset:
            if data is None:
                return data
            if isinstance(data, Unset):
                return data
            try:
                if not isinstance(data, dict):
                    raise TypeError()
                introspection_type_0 = Probability.from_dict(data)



                return introspection_type_0
            except (TypeError, ValueError, AttributeError, KeyError):
                pass
            return cast(None | Probability | Unset, data)

        introspection = _parse_introspection(d.pop("introspection", UNSET))


        probabilities = cls(
            memory=memory,
            learning=learning,
            introspection=introspection,
        )


        probabilities.additional_properties = d
        return probabilities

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
