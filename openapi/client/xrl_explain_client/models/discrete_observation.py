from __future__ import annotations

from collections.abc import Mapping
from typing import Any, TypeVar, BinaryIO, TextIO, TYPE_CHECKING, Generator

from attrs import define as _attrs_define
from attrs import field as _attrs_field

from ..types import UNSET, Unset

from ..types import UNSET, Unset
from typing import cast
from typing import Literal, cast






T = TypeVar("T", bound="DiscreteObservation")



@_attrs_define
class DiscreteObservation:
    """ 
        Attributes:
            type_ (Literal['discrete']):  Default: 'discrete'.
            n (int): Number of states.
            labels (list[str] | None | Unset): Optional state labels such as `room 0`.
            goal_states (list[int | str] | None | Unset): Terminal states where the goal is reached (ids or labels):
                explanations there say the task is over.
            failure_states (list[int | str] | None | Unset): Terminal states where the task ends without the goal (ids or
                labels).
     """

    n: int
    type_: Literal['discrete'] = 'discrete'
    labels: list[str] | None | Unset = UNSET
    goal_states: list[int | str] | None | Unset = UNSET
    failure_states: list[int | str] | None | Unset = UNSET





    def to_dict(self) -> dict[str, Any]:
        type_ = self.type_

        n = self.n

        labels: list[str] | None | Unset
        if isinstance(self.labels, Unset):
            labels = UNSET
        elif isinstance(self.labels, list):
            labels = self.labels


        else:
            labels = self.labels

        goal_states: list[int | str] | None | Unset
        if isinstance(self.goal_states, Unset):
            goal_states = UNSET
        elif isinstance(self.goal_states, list):
            goal_states = []
            for goal_states_type_0_item_data in self.goal_states:
                goal_states_type_0_item: int | str
                goal_states_type_0_item = goal_states_type_0_item_data
                goal_states.append(goal_states_type_0_item)


        else:
            goal_states = self.goal_states

        failure_states: list[int | str] | None | Unset
        if isinstance(self.failure_states, Unset):
            failure_states = UNSET
        elif isinstance(self.failure_states, list):
            failure_states = []
            for failure_states_type_0_item_data in self.failure_states:
                failure_states_type_0_item: int | str
                failure_states_type_0_item = failure_states_type_0_item_data
                failure_states.append(failure_states_type_0_item)


        else:
            failure_states = self.failure_states


        field_dict: dict[str, Any] = {}

        field_dict.update({
            "type": type_,
            "n": n,
        })
        if labels is not UNSET:
            field_dict["labels"] = labels
        if goal_states is not UNSET:
            field_dict["goal_states"] = goal_states
        if failure_states is not UNSET:
            field_dict["failure_states"] = failure_states

        return field_dict



    @classmethod
    def from_dict(cls: type[T], src_dict: Mapping[str, Any]) -> T:
        d = dict(src_dict)
        type_ = cast(Literal['discrete'] , d.pop("type"))
        if type_ != 'discrete':
            raise ValueError(f"type must match const 'discrete', got '{type_}'")

        n = d.pop("n")

        def _parse_labels(data: object) -> list[str] | None | Unset:
            if data is None:
                return data
            if isinstance(data, Unset):
                return data
            try:
                if not isinstance(data, list):
                    raise TypeError()
                labels_type_0 = cast(list[str], data)

                return labels_type_0
            except (TypeError, ValueError, AttributeError, KeyError):
                pass
            return cast(list[str] | None | Unset, data)

        labels = _parse_labels(d.pop("labels", UNSET))


        def _parse_goal_states(data: object) -> list[int | str] | None | Unset:
            if data is None:
                return data
            if isinstance(data, Unset):
                return data
            try:
                if not isinstance(data, list):
                    raise TypeError()
                goal_states_type_0 = []
                _goal_states_type_0 = data
                for goal_states_type_0_item_data in (_goal_states_type_0):
                    def _parse_goal_states_type_0_item(data: object) -> int | str:
                        return cast(int | str, data)

                    goal_states_type_0_item = _parse_goal_states_type_0_item(goal_states_type_0_item_data)

                    goal_states_type_0.append(goal_states_type_0_item)

                return goal_states_type_0
            except (TypeError, ValueError, AttributeError, KeyError):
                pass
            return cast(list[int | str] | None | Unset, data)

        goal_states = _parse_goal_states(d.pop("goal_states", UNSET))


        def _parse_failure_states(data: object) -> list[int | str] | None | Unset:
            if data is None:
                return data
            if isinstance(data, Unset):
                return data
            try:
                if not isinstance(data, list):
                    raise TypeError()
                failure_states_type_0 = []
                _failure_states_type_0 = data
                for failure_states_type_0_item_data in (_failure_states_type_0):
                    def _parse_failure_states_type_0_item(data: object) -> int | str:
                        return cast(int | str, data)

                    failure_states_type_0_item = _parse_failure_states_type_0_item(failure_states_type_0_item_data)

                    failure_states_type_0.append(failure_states_type_0_item)

                return failure_states_type_0
            except (TypeError, ValueError, AttributeError, KeyError):
                pass
            return cast(list[int | str] | None | Unset, data)

        failure_states = _parse_failure_states(d.pop("failure_states", UNSET))


        discrete_observation = cls(
            type_=type_,
            n=n,
            labels=labels,
            goal_states=goal_states,
            failure_states=failure_states,
        )

        return discrete_observation

