from __future__ import annotations

from collections.abc import Mapping
from typing import Any, TypeVar, BinaryIO, TextIO, TYPE_CHECKING, Generator

from attrs import define as _attrs_define
from attrs import field as _attrs_field

from ..types import UNSET, Unset

from ..models.study_create_design import StudyCreateDesign
from ..models.study_create_styles_item import StudyCreateStylesItem
from ..types import UNSET, Unset
from typing import cast






T = TypeVar("T", bound="StudyCreate")



@_attrs_define
class StudyCreate:
    """ 
        Attributes:
            agent (str): URL-safe: letters, digits, . _ -
            states (list[int | str]): States shown, in order (ids or labels).
            design (StudyCreateDesign | Unset): `random`: each explanation's style drawn from `styles`; `fixed`: `styles` in
                order, one per explanation, cycled. Default: StudyCreateDesign.RANDOM.
            styles (list[StudyCreateStylesItem] | Unset):
            description (str | Unset):  Default: ''.
     """

    agent: str
    states: list[int | str]
    design: StudyCreateDesign | Unset = StudyCreateDesign.RANDOM
    styles: list[StudyCreateStylesItem] | Unset = UNSET
    description: str | Unset = ''





    def to_dict(self) -> dict[str, Any]:
        agent = self.agent

        states = []
        for states_item_data in self.states:
            states_item: int | str
            states_item = states_item_data
            states.append(states_item)



        design: str | Unset = UNSET
        if not isinstance(self.design, Unset):
            design = self.design.value


        styles: list[str] | Unset = UNSET
        if not isinstance(self.styles, Unset):
            styles = []
            for styles_item_data in self.styles:
                styles_item = styles_item_data.value
                styles.append(styles_item)



        description = self.description


        field_dict: dict[str, Any] = {}

        field_dict.update({
            "agent": agent,
            "states": states,
        })
        if design is not UNSET:
            field_dict["design"] = design
        if styles is not UNSET:
            field_dict["styles"] = styles
        if description is not UNSET:
            field_dict["description"] = description

        return field_dict



    @classmethod
    def from_dict(cls: type[T], src_dict: Mapping[str, Any]) -> T:
        d = dict(src_dict)
        agent = d.pop("agent")

        states = []
        _states = d.pop("states")
        for states_item_data in (_states):
            def _parse_states_item(data: object) -> int | str:
                return cast(int | str, data)

            states_item = _parse_states_item(states_item_data)

            states.append(states_item)


        _design = d.pop("design", UNSET)
        design: StudyCreateDesign | Unset
        if isinstance(_design,  Unset):
            design = UNSET
        else:
            design = StudyCreateDesign(_design)




        _styles = d.pop("styles", UNSET)
        styles: list[StudyCreateStylesItem] | Unset = UNSET
        if _styles is not UNSET:
            styles = []
            for styles_item_data in _styles:
                styles_item = StudyCreateStylesItem(styles_item_data)



                styles.append(styles_item)


        description = d.pop("description", UNSET)

        study_create = cls(
            agent=agent,
            states=states,
            design=design,
            styles=styles,
            description=description,
        )

        return study_create

