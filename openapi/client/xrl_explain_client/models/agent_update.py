from __future__ import annotations

from collections.abc import Mapping
from typing import Any, TypeVar, BinaryIO, TextIO, TYPE_CHECKING, Generator

from attrs import define as _attrs_define
from attrs import field as _attrs_field

from ..types import UNSET, Unset

from ..models.agent_update_default_method_type_0 import AgentUpdateDefaultMethodType0
from ..types import UNSET, Unset
from typing import cast

if TYPE_CHECKING:
  from ..models.action_words import ActionWords





T = TypeVar("T", bound="AgentUpdate")



@_attrs_define
class AgentUpdate:
    """ The fields of PATCH /v1/agents/{name}: only those sent change (null clears
    `temperature` and `r_min`). The name, observation, actions' ids and gamma stay.

        Attributes:
            description (None | str | Unset):
            goal (None | str | Unset):
            actions (list[ActionWords] | None | Unset): Every action, in the registered order, with its new phrase (and
                gerund).
            r_t (float | None | Unset):
            sigma (float | None | Unset):
            temperature (float | None | Unset):
            r_min (float | None | Unset):
            default_method (AgentUpdateDefaultMethodType0 | None | Unset):
            min_evidence (int | None | Unset):
     """

    description: None | str | Unset = UNSET
    goal: None | str | Unset = UNSET
    actions: list[ActionWords] | None | Unset = UNSET
    r_t: float | None | Unset = UNSET
    sigma: float | None | Unset = UNSET
    temperature: float | None | Unset = UNSET
    r_min: float | None | Unset = UNSET
    default_method: AgentUpdateDefaultMethodType0 | None | Unset = UNSET
    min_evidence: int | None | Unset = UNSET





    def to_dict(self) -> dict[str, Any]:
        from ..models.action_words import ActionWords # noqa: PLC0415
        description: None | str | Unset
        if isinstance(self.description, Unset):
            description = UNSET
        else:
            description = self.description

        goal: None | str | Unset
        if isinstance(self.goal, Unset):
            goal = UNSET
        else:
            goal = self.goal

        actions: list[dict[str, Any]] | None | Unset
        if isinstance(self.actions, Unset):
            actions = UNSET
        elif isinstance(self.actions, list):
            actions = []
            for actions_type_0_item_data in self.actions:
                actions_type_0_item = actions_type_0_item_data.to_dict()
                actions.append(actions_type_0_item)


        else:
            actions = self.actions

        r_t: float | None | Unset
        if isinstance(self.r_t, Unset):
            r_t = UNSET
        else:
            r_t = self.r_t

        sigma: float | None | Unset
        if isinstance(self.sigma, Unset):
            sigma = UNSET
        else:
            sigma = self.sigma

        temperature: float | None | Unset
        if isinstance(self.temperature, Unset):
            temperature = UNSET
        else:
            temperature = self.temperature

        r_min: float | None | Unset
        if isinstance(self.r_min, Unset):
            r_min = UNSET
        else:
            r_min = self.r_min

        default_method: None | str | Unset
        if isinstance(self.default_method, Unset):
            default_method = UNSET
        elif isinstance(self.default_method, AgentUpdateDefaultMethodType0):
            default_method = self.default_method.value
        else:
            default_method = self.default_method

        min_evidence: int | None | Unset
        if isinstance(self.min_evidence, Unset):
            min_evidence = UNSET
        else:
            min_evidence = self.min_evidence


        field_dict: dict[str, Any] = {}

        field_dict.update({
        })
        if description is not UNSET:
            field_dict["description"] = description
        if goal is not UNSET:
            field_dict["goal"] = goal
        if actions is not UNSET:
            field_dict["actions"] = actions
        if r_t is not UNSET:
            field_dict["r_t"] = r_t
        if sigma is not UNSET:
            field_dict["sigma"] = sigma
        if temperature is not UNSET:
            field_dict["temperature"] = temperature
        if r_min is not UNSET:
            field_dict["r_min"] = r_min
        if default_method is not UNSET:
            field_dict["default_method"] = default_method
        if min_evidence is not UNSET:
            field_dict["min_evidence"] = min_evidence

        return field_dict



    @classmethod
    def from_dict(cls: type[T], src_dict: Mapping[str, Any]) -> T:
        from ..models.action_words import ActionWords # noqa: PLC0415
        d = dict(src_dict)
        def _parse_description(data: object) -> None | str | Unset:
            if data is None:
                return data
            if isinstance(data, Unset):
                return data
            return cast(None | str | Unset, data)

        description = _parse_description(d.pop("description", UNSET))


        def _parse_goal(data: object) -> None | str | Unset:
            if data is None:
                return data
            if isinstance(data, Unset):
                return data
            return cast(None | str | Unset, data)

        goal = _parse_goal(d.pop("goal", UNSET))


        def _parse_actions(data: object) -> list[ActionWords] | None | Unset:
            if data is None:
                return data
            if isinstance(data, Unset):
                return data
            try:
                if not isinstance(data, list):
                    raise TypeError()
                actions_type_0 = []
                _actions_type_0 = data
                for actions_type_0_item_data in (_actions_type_0):
                    actions_type_0_item = ActionWords.from_dict(actions_type_0_item_data)



                    actions_type_0.append(actions_type_0_item)

                return actions_type_0
            except (TypeError, ValueError, AttributeError, KeyError):
                pass
            return cast(list[ActionWords] | None | Unset, data)

        actions = _parse_actions(d.pop("actions", UNSET))


        def _parse_r_t(data: object) -> float | None | Unset:
            if data is None:
                return data
            if isinstance(data, Unset):
                return data
            return cast(float | None | Unset, data)

        r_t = _parse_r_t(d.pop("r_t", UNSET))


        def _parse_sigma(data: object) -> float | None | Unset:
            if data is None:
                return data
            if isinstance(data, Unset):
                return data
            return cast(float | None | Unset, data)

        sigma = _parse_sigma(d.pop("sigma", UNSET))


        def _parse_temperature(data: object) -> float | None | Unset:
            if data is None:
                return data
            if isinstance(data, Unset):
                return data
            return cast(float | None | Unset, data)

        temperature = _parse_temperature(d.pop("temperature", UNSET))


        def _parse_r_min(data: object) -> float | None | Unset:
            if data is None:
                return data
            if isinstance(data, Unset):
                return data
            return cast(float | None | Unset, data)

        r_min = _parse_r_min(d.pop("r_min", UNSET))


        def _parse_default_method(data: object) -> AgentUpdateDefaultMethodType0 | None | Unset:
            if data is None:
                return data
            if isinstance(data, Unset):
                return data
            try:
                if not isinstance(data, str):
                    raise TypeError()
                default_method_type_0 = AgentUpdateDefaultMethodType0(data)



                return default_method_type_0
            except (TypeError, ValueError, AttributeError, KeyError):
                pass
            return cast(AgentUpdateDefaultMethodType0 | None | Unset, data)

        default_method = _parse_default_method(d.pop("default_method", UNSET))


        def _parse_min_evidence(data: object) -> int | None | Unset:
            if data is None:
                return data
            if isinstance(data, Unset):
                return data
            return cast(int | None | Unset, data)

        min_evidence = _parse_min_evidence(d.pop("min_evidence", UNSET))


        agent_update = cls(
            description=description,
            goal=goal,
            actions=actions,
            r_t=r_t,
            sigma=sigma,
            temperature=temperature,
            r_min=r_min,
            default_method=default_method,
            min_evidence=min_evidence,
        )

        return agent_update

