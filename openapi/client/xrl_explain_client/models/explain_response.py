from __future__ import annotations

from collections.abc import Mapping
from typing import Any, TypeVar, BinaryIO, TextIO, TYPE_CHECKING, Generator

from attrs import define as _attrs_define
from attrs import field as _attrs_field

from ..types import UNSET, Unset

from ..models.explain_response_method import ExplainResponseMethod
from ..models.explain_response_style import ExplainResponseStyle
from ..types import UNSET, Unset
from typing import cast

if TYPE_CHECKING:
  from ..models.action_explanation import ActionExplanation
  from ..models.explain_response_calibration_type_0 import ExplainResponseCalibrationType0





T = TypeVar("T", bound="ExplainResponse")



@_attrs_define
class ExplainResponse:
    """ 
        Attributes:
            state (int | None): State id (discrete agents).
            state_label (None | str):
            chosen_action (str):
            actions (list[ActionExplanation]):
            explanation (str):
            counterfactuals (list[str]):
            agent (str):
            version (int):
            method (ExplainResponseMethod): The method the sentences used.
            style (ExplainResponseStyle):
            calibration (ExplainResponseCalibrationType0 | None | Unset): Per method, its calibration so far for this
                version, where it has enough resolved statements (the agent's `calibration_min_n`); absent where none has.
     """

    state: int | None
    state_label: None | str
    chosen_action: str
    actions: list[ActionExplanation]
    explanation: str
    counterfactuals: list[str]
    agent: str
    version: int
    method: ExplainResponseMethod
    style: ExplainResponseStyle
    calibration: ExplainResponseCalibrationType0 | None | Unset = UNSET
    additional_properties: dict[str, Any] = _attrs_field(init=False, factory=dict)





    def to_dict(self) -> dict[str, Any]:
        from ..models.action_explanation import ActionExplanation # noqa: PLC0415
        from ..models.explain_response_calibration_type_0 import ExplainResponseCalibrationType0 # noqa: PLC0415
        state: int | None
        state = self.state

        state_label: None | str
        state_label = self.state_label

        chosen_action = self.chosen_action

        actions = []
        for actions_item_data in self.actions:
            actions_item = actions_item_data.to_dict()
            actions.append(actions_item)



        explanation = self.explanation

        counterfactuals = self.counterfactuals



        agent = self.agent

        version = self.version

        method = self.method.value

        style = self.style.value

        calibration: dict[str, Any] | None | Unset
        if isinstance(self.calibration, Unset):
            calibration = UNSET
        elif isinstance(self.calibration, ExplainResponseCalibrationType0):
            calibration = self.calibration.to_dict()
        else:
            calibration = self.calibration


        field_dict: dict[str, Any] = {}
        field_dict.update(self.additional_properties)
        field_dict.update({
            "state": state,
            "state_label": state_label,
            "chosen_action": chosen_action,
            "actions": actions,
            "explanation": explanation,
            "counterfactuals": counterfactuals,
            "agent": agent,
            "version": version,
            "method": method,
            "style": style,
        })
        if calibration is not UNSET:
            field_dict["calibration"] = calibration

        return field_dict



    @classmethod
    def from_dict(cls: type[T], src_dict: Mapping[str, Any]) -> T:
        from ..models.action_explanation import ActionExplanation # noqa: PLC0415
        from ..models.explain_response_calibration_type_0 import ExplainResponseCalibrationType0 # noqa: PLC0415
        d = dict(src_dict)
        def _parse_state(data: object) -> int | None:
            if data is None:
                return data
            return cast(int | None, data)

        state = _parse_state(d.pop("state"))


        def _parse_state_label(data: object) -> None | str:
            if data is None:
                return data
            return cast(None | str, data)

        state_label = _parse_state_label(d.pop("state_label"))


        chosen_action = d.pop("chosen_action")

        actions = []
        _actions = d.pop("actions")
        for actions_item_data in (_actions):
            actions_item = ActionExplanation.from_dict(actions_item_data)



            actions.append(actions_item)


        explanation = d.pop("explanation")

        counterfactuals = cast(list[str], d.pop("counterfactuals"))


        agent = d.pop("agent")

        version = d.pop("version")

        method = ExplainResponseMethod(d.pop("method"))




        style = ExplainResponseStyle(d.pop("style"))




        def _parse_calibration(data: object) -> ExplainResponseCalibrationType0 | None | Unset:
            if data is None:
                return data
            if isinstance(data, Unset):
                return data
            try:
                if not isinstance(data, dict):
                    raise TypeError()
                calibration_type_0 = ExplainResponseCalibrationType0.from_dict(data)



                return calibration_type_0
            except (TypeError, ValueError, AttributeError, KeyError):
                pass
            return cast(ExplainResponseCalibrationType0 | None | Unset, data)

        calibration = _parse_calibration(d.pop("calibration", UNSET))


        explain_response = cls(
            state=state,
            state_label=state_label,
            chosen_action=chosen_action,
            actions=actions,
            explanation=explanation,
            counterfactuals=counterfactuals,
            agent=agent,
            version=version,
            method=method,
            style=style,
            calibration=calibration,
        )


        explain_response.additional_properties = d
        return explain_response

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
