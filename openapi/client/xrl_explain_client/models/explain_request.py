from __future__ import annotations

from collections.abc import Mapping
from typing import Any, TypeVar, BinaryIO, TextIO, TYPE_CHECKING, Generator

from attrs import define as _attrs_define
from attrs import field as _attrs_field

from ..types import UNSET, Unset

from ..models.explain_request_methods_type_0_item import ExplainRequestMethodsType0Item
from ..models.explain_request_style import ExplainRequestStyle
from ..types import UNSET, Unset
from typing import cast






T = TypeVar("T", bound="ExplainRequest")



@_attrs_define
class ExplainRequest:
    """ 
        Attributes:
            agent (str): An agent's name: letters, digits, . _ -
            state (int | list[Any] | str):
            version (int | None | Unset):
            alias (None | str | Unset): Default `production`, else `latest`. With `version` too, the alias must point at
                that version.
            actions (list[str] | None | Unset): Actions to compare (default all).
            methods (list[ExplainRequestMethodsType0Item] | None | Unset): Estimators to report; the first one words the
                sentences.
            style (ExplainRequestStyle | Unset): `q_value` gives the paper's baseline wording. Default:
                ExplainRequestStyle.PROBABILITY.
            chosen_action (None | str | Unset): Default: the action the policy prefers.
            episode_id (None | str | Unset): The robot's episode: the answer is recorded as a statement (committed before it
                is sent) and scored when that episode is reported.
            step (int | None | Unset): The step of the episode; a question asked again for the same episode and step is
                recorded once.
     """

    agent: str
    state: int | list[Any] | str
    version: int | None | Unset = UNSET
    alias: None | str | Unset = UNSET
    actions: list[str] | None | Unset = UNSET
    methods: list[ExplainRequestMethodsType0Item] | None | Unset = UNSET
    style: ExplainRequestStyle | Unset = ExplainRequestStyle.PROBABILITY
    chosen_action: None | str | Unset = UNSET
    episode_id: None | str | Unset = UNSET
    step: int | None | Unset = UNSET





    def to_dict(self) -> dict[str, Any]:
        agent = self.agent

        state: int | list[Any] | str
        if isinstance(self.state, list):
            state = self.state


        else:
            state = self.state

        version: int | None | Unset
        if isinstance(self.version, Unset):
            version = UNSET
        else:
            version = self.version

        alias: None | str | Unset
        if isinstance(self.alias, Unset):
            alias = UNSET
        else:
            alias = self.alias

        actions: list[str] | None | Unset
        if isinstance(self.actions, Unset):
            actions = UNSET
        elif isinstance(self.actions, list):
            actions = self.actions


        else:
            actions = self.actions

        methods: list[str] | None | Unset
        if isinstance(self.methods, Unset):
            methods = UNSET
        elif isinstance(self.methods, list):
            methods = []
            for methods_type_0_item_data in self.methods:
                methods_type_0_item = methods_type_0_item_data.value
                methods.append(methods_type_0_item)


        else:
            methods = self.methods

        style: str | Unset = UNSET
        if not isinstance(self.style, Unset):
            style = self.style.value


        chosen_action: None | str | Unset
        if isinstance(self.chosen_action, Unset):
            chosen_action = UNSET
        else:
            chosen_action = self.chosen_action

        episode_id: None | str | Unset
        if isinstance(self.episode_id, Unset):
            episode_id = UNSET
        else:
            episode_id = self.episode_id

        step: int | None | Unset
        if isinstance(self.step, Unset):
            step = UNSET
        else:
            step = self.step


        field_dict: dict[str, Any] = {}

        field_dict.update({
            "agent": agent,
            "state": state,
        })
        if version is not UNSET:
            field_dict["version"] = version
        if alias is not UNSET:
            field_dict["alias"] = alias
        if actions is not UNSET:
            field_dict["actions"] = actions
        if methods is not UNSET:
            field_dict["methods"] = methods
        if style is not UNSET:
            field_dict["style"] = style
        if chosen_action is not UNSET:
            field_dict["chosen_action"] = chosen_action
        if episode_id is not UNSET:
            field_dict["episode_id"] = episode_id
        if step is not UNSET:
            field_dict["step"] = step

        return field_dict



    @classmethod
    def from_dict(cls: type[T], src_dict: Mapping[str, Any]) -> T:
        d = dict(src_dict)
        agent = d.pop("agent")

        def _parse_state(data: object) -> int | list[Any] | str:
            try:
                if not isinstance(data, list):
                    raise TypeError()
                state_type_2 = cast(list[Any], data)

                return state_type_2
            except (TypeError, ValueError, AttributeError, KeyError):
                pass
            return cast(int | list[Any] | str, data)

        state = _parse_state(d.pop("state"))


        def _parse_version(data: object) -> int | None | Unset:
            if data is None:
                return data
            if isinstance(data, Unset):
                return data
            return cast(int | None | Unset, data)

        version = _parse_version(d.pop("version", UNSET))


        def _parse_alias(data: object) -> None | str | Unset:
            if data is None:
                return data
            if isinstance(data, Unset):
                return data
            return cast(None | str | Unset, data)

        alias = _parse_alias(d.pop("alias", UNSET))


        def _parse_actions(data: object) -> list[str] | None | Unset:
            if data is None:
                return data
            if isinstance(data, Unset):
                return data
            try:
                if not isinstance(data, list):
                    raise TypeError()
                actions_type_0 = cast(list[str], data)

                return actions_type_0
            except (TypeError, ValueError, AttributeError, KeyError):
                pass
            return cast(list[str] | None | Unset, data)

        actions = _parse_actions(d.pop("actions", UNSET))


        def _parse_methods(data: object) -> list[ExplainRequestMethodsType0Item] | None | Unset:
            if data is None:
                return data
            if isinstance(data, Unset):
                return data
            try:
                if not isinstance(data, list):
                    raise TypeError()
                methods_type_0 = []
                _methods_type_0 = data
                for methods_type_0_item_data in (_methods_type_0):
                    methods_type_0_item = ExplainRequestMethodsType0Item(methods_type_0_item_data)



                    methods_type_0.append(methods_type_0_item)

                return methods_type_0
            except (TypeError, ValueError, AttributeError, KeyError):
                pass
            return cast(list[ExplainRequestMethodsType0Item] | None | Unset, data)

        methods = _parse_methods(d.pop("methods", UNSET))


        _style = d.pop("style", UNSET)
        style: ExplainRequestStyle | Unset
        if isinstance(_style,  Unset):
            style = UNSET
        else:
            style = ExplainRequestStyle(_style)




        def _parse_chosen_action(data: object) -> None | str | Unset:
            if data is None:
                return data
            if isinstance(data, Unset):
                return data
            return cast(None | str | Unset, data)

        chosen_action = _parse_chosen_action(d.pop("chosen_action", UNSET))


        def _parse_episode_id(data: object) -> None | str | Unset:
            if data is None:
                return data
            if isinstance(data, Unset):
                return data
            return cast(None | str | Unset, data)

        episode_id = _parse_episode_id(d.pop("episode_id", UNSET))


        def _parse_step(data: object) -> int | None | Unset:
            if data is None:
                return data
            if isinstance(data, Unset):
                return data
            return cast(int | None | Unset, data)

        step = _parse_step(d.pop("step", UNSET))


        explain_request = cls(
            agent=agent,
            state=state,
            version=version,
            alias=alias,
            actions=actions,
            methods=methods,
            style=style,
            chosen_action=chosen_action,
            episode_id=episode_id,
            step=step,
        )

        return explain_request

