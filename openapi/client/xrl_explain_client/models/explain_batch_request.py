from __future__ import annotations

from collections.abc import Mapping
from typing import Any, TypeVar, BinaryIO, TextIO, TYPE_CHECKING, Generator

from attrs import define as _attrs_define
from attrs import field as _attrs_field

from ..types import UNSET, Unset

from ..models.explain_batch_request_methods_type_0_item import ExplainBatchRequestMethodsType0Item
from ..models.explain_batch_request_style import ExplainBatchRequestStyle
from ..types import UNSET, Unset
from typing import cast






T = TypeVar("T", bound="ExplainBatchRequest")



@_attrs_define
class ExplainBatchRequest:
    """ 
        Attributes:
            agent (str): An agent's name: letters, digits, . _ -
            states (list[int | list[Any] | str]):
            version (int | None | Unset):
            alias (None | str | Unset): Default `production`, else `latest`. With `version` too, the alias must point at
                that version.
            actions (list[str] | None | Unset): Actions to compare (default all).
            methods (list[ExplainBatchRequestMethodsType0Item] | None | Unset): Estimators to report; the first one words
                the sentences.
            style (ExplainBatchRequestStyle | Unset): `q_value` gives the paper's baseline wording. Default:
                ExplainBatchRequestStyle.PROBABILITY.
            chosen_actions (list[str] | None | Unset): One per state; default the policy's.
            episode_id (None | str | Unset): The robot's episode: each result is recorded as a statement (committed before
                the answer is sent), scored when the episode is reported.
            steps (list[int] | None | Unset): One step per state, with `episode_id` (default 0, 1, 2, ...).
     """

    agent: str
    states: list[int | list[Any] | str]
    version: int | None | Unset = UNSET
    alias: None | str | Unset = UNSET
    actions: list[str] | None | Unset = UNSET
    methods: list[ExplainBatchRequestMethodsType0Item] | None | Unset = UNSET
    style: ExplainBatchRequestStyle | Unset = ExplainBatchRequestStyle.PROBABILITY
    chosen_actions: list[str] | None | Unset = UNSET
    episode_id: None | str | Unset = UNSET
    steps: list[int] | None | Unset = UNSET





    def to_dict(self) -> dict[str, Any]:
        agent = self.agent

        states = []
        for states_item_data in self.states:
            states_item: int | list[Any] | str
            if isinstance(states_item_data, list):
                states_item = states_item_data


            else:
                states_item = states_item_data
            states.append(states_item)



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


        chosen_actions: list[str] | None | Unset
        if isinstance(self.chosen_actions, Unset):
            chosen_actions = UNSET
        elif isinstance(self.chosen_actions, list):
            chosen_actions = self.chosen_actions


        else:
            chosen_actions = self.chosen_actions

        episode_id: None | str | Unset
        if isinstance(self.episode_id, Unset):
            episode_id = UNSET
        else:
            episode_id = self.episode_id

        steps: list[int] | None | Unset
        if isinstance(self.steps, Unset):
            steps = UNSET
        elif isinstance(self.steps, list):
            steps = self.steps


        else:
            steps = self.steps


        field_dict: dict[str, Any] = {}

        field_dict.update({
            "agent": agent,
            "states": states,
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
        if chosen_actions is not UNSET:
            field_dict["chosen_actions"] = chosen_actions
        if episode_id is not UNSET:
            field_dict["episode_id"] = episode_id
        if steps is not UNSET:
            field_dict["steps"] = steps

        return field_dict



    @classmethod
    def from_dict(cls: type[T], src_dict: Mapping[str, Any]) -> T:
        d = dict(src_dict)
        agent = d.pop("agent")

        states = []
        _states = d.pop("states")
        for states_item_data in (_states):
            def _parse_states_item(data: object) -> int | list[Any] | str:
                try:
                    if not isinstance(data, list):
                        raise TypeError()
                    states_item_type_2 = cast(list[Any], data)

                    return states_item_type_2
                except (TypeError, ValueError, AttributeError, KeyError):
                    pass
                return cast(int | list[Any] | str, data)

            states_item = _parse_states_item(states_item_data)

            states.append(states_item)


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


        def _parse_methods(data: object) -> list[ExplainBatchRequestMethodsType0Item] | None | Unset:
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
                    methods_type_0_item = ExplainBatchRequestMethodsType0Item(methods_type_0_item_data)



                    methods_type_0.append(methods_type_0_item)

                return methods_type_0
            except (TypeError, ValueError, AttributeError, KeyError):
                pass
            return cast(list[ExplainBatchRequestMethodsType0Item] | None | Unset, data)

        methods = _parse_methods(d.pop("methods", UNSET))


        _style = d.pop("style", UNSET)
        style: ExplainBatchRequestStyle | Unset
        if isinstance(_style,  Unset):
            style = UNSET
        else:
            style = ExplainBatchRequestStyle(_style)




        def _parse_chosen_actions(data: object) -> list[str] | None | Unset:
            if data is None:
                return data
            if isinstance(data, Unset):
                return data
            try:
                if not isinstance(data, list):
                    raise TypeError()
                chosen_actions_type_0 = cast(list[str], data)

                return chosen_actions_type_0
            except (TypeError, ValueError, AttributeError, KeyError):
                pass
            return cast(list[str] | None | Unset, data)

        chosen_actions = _parse_chosen_actions(d.pop("chosen_actions", UNSET))


        def _parse_episode_id(data: object) -> None | str | Unset:
            if data is None:
                return data
            if isinstance(data, Unset):
                return data
            return cast(None | str | Unset, data)

        episode_id = _parse_episode_id(d.pop("episode_id", UNSET))


        def _parse_steps(data: object) -> list[int] | None | Unset:
            if data is None:
                return data
            if isinstance(data, Unset):
                return data
            try:
                if not isinstance(data, list):
                    raise TypeError()
                steps_type_0 = cast(list[int], data)

                return steps_type_0
            except (TypeError, ValueError, AttributeError, KeyError):
                pass
            return cast(list[int] | None | Unset, data)

        steps = _parse_steps(d.pop("steps", UNSET))


        explain_batch_request = cls(
            agent=agent,
            states=states,
            version=version,
            alias=alias,
            actions=actions,
            methods=methods,
            style=style,
            chosen_actions=chosen_actions,
            episode_id=episode_id,
            steps=steps,
        )

        return explain_batch_request

