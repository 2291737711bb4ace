from __future__ import annotations

from collections.abc import Mapping
from typing import Any, TypeVar, BinaryIO, TextIO, TYPE_CHECKING, Generator

from attrs import define as _attrs_define
from attrs import field as _attrs_field

from ..types import UNSET, Unset

from ..types import UNSET, Unset
from typing import cast

if TYPE_CHECKING:
  from ..models.probabilities import Probabilities





T = TypeVar("T", bound="ActionExplanation")



@_attrs_define
class ActionExplanation:
    """ 
        Attributes:
            action (str):
            phrase (str):
            q_value (float):
            distance (float | None): Estimated actions to the goal, log_gamma(Q / R_T); null where Q <= 0.
            probabilities (Probabilities): The methods reported, and only those.
            policy_probability (float | None | Unset): Softmax policy, with a temperature.
     """

    action: str
    phrase: str
    q_value: float
    distance: float | None
    probabilities: Probabilities
    policy_probability: float | None | Unset = UNSET
    additional_properties: dict[str, Any] = _attrs_field(init=False, factory=dict)





    def to_dict(self) -> dict[str, Any]:
        from ..models.probabilities import Probabilities # noqa: PLC0415
        action = self.action

        phrase = self.phrase

        q_value = self.q_value

        distance: float | None
        distance = self.distance

        probabilities = self.probabilities.to_dict()

        policy_probability: float | None | Unset
        if isinstance(self.policy_probability, Unset):
            policy_probability = UNSET
        else:
            policy_probability = self.policy_probability


        field_dict: dict[str, Any] = {}
        field_dict.update(self.additional_properties)
        field_dict.update({
            "action": action,
            "phrase": phrase,
            "q_value": q_value,
            "distance": distance,
            "probabilities": probabilities,
        })
        if policy_probability is not UNSET:
            field_dict["policy_probability"] = policy_probability

        return field_dict



    @classmethod
    def from_dict(cls: type[T], src_dict: Mapping[str, Any]) -> T:
        from ..models.probabilities import Probabilities # noqa: PLC0415
        d = dict(src_dict)
        action = d.pop("action")

        phrase = d.pop("phrase")

        q_value = d.pop("q_value")

        def _parse_distance(data: object) -> float | None:
            if data is None:
                return data
            return cast(float | None, data)

        distance = _parse_distance(d.pop("distance"))


        probabilities = Probabilities.from_dict(d.pop("probabilities"))




        def _parse_policy_probability(data: object) -> float | None | Unset:
            if data is None:
                return data
            if isinstance(data, Unset):
                return data
            return cast(float | None | Unset, data)

        policy_probability = _parse_policy_probability(d.pop("policy_probability", UNSET))


        action_explanation = cls(
            action=action,
            phrase=phrase,
            q_value=q_value,
            distance=distance,
            probabilities=probabilities,
            policy_probability=policy_probability,
        )


        action_explanation.additional_properties = d
        return action_explanation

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
