from __future__ import annotations

from collections.abc import Mapping
from typing import Any, TypeVar, BinaryIO, TextIO, TYPE_CHECKING, Generator

from attrs import define as _attrs_define
from attrs import field as _attrs_field

from ..types import UNSET, Unset

from ..models.study_public_design import StudyPublicDesign
from ..models.study_public_styles_item import StudyPublicStylesItem
from typing import cast
import datetime






T = TypeVar("T", bound="StudyPublic")



@_attrs_define
class StudyPublic:
    """ 
        Attributes:
            name (str):
            agent (str):
            states (list[int | str]):
            design (StudyPublicDesign):
            styles (list[StudyPublicStylesItem]):
            description (str):
            created_at (datetime.datetime):
     """

    name: str
    agent: str
    states: list[int | str]
    design: StudyPublicDesign
    styles: list[StudyPublicStylesItem]
    description: str
    created_at: datetime.datetime
    additional_properties: dict[str, Any] = _attrs_field(init=False, factory=dict)





    def to_dict(self) -> dict[str, Any]:
        name = self.name

        agent = self.agent

        states = []
        for states_item_data in self.states:
            states_item: int | str
            states_item = states_item_data
            states.append(states_item)



        design = self.design.value

        styles = []
        for styles_item_data in self.styles:
            styles_item = styles_item_data.value
            styles.append(styles_item)



        description = self.description

        created_at = self.created_at.isoformat()


        field_dict: dict[str, Any] = {}
        field_dict.update(self.additional_properties)
        field_dict.update({
            "name": name,
            "agent": agent,
            "states": states,
            "design": design,
            "styles": styles,
            "description": description,
            "created_at": created_at,
        })

        return field_dict



    @classmethod
    def from_dict(cls: type[T], src_dict: Mapping[str, Any]) -> T:
        d = dict(src_dict)
        name = d.pop("name")

        agent = d.pop("agent")

        states = []
        _states = d.pop("states")
        for states_item_data in (_states):
            def _parse_states_item(data: object) -> int | str:
                return cast(int | str, data)

            states_item = _parse_states_item(states_item_data)

            states.append(states_item)


        design = StudyPublicDesign(d.pop("design"))




        styles = []
        _styles = d.pop("styles")
        for styles_item_data in (_styles):
            styles_item = StudyPublicStylesItem(styles_item_data)



            styles.append(styles_item)


        description = d.pop("description")

        created_at = datetime.datetime.fromisoformat(d.pop("created_at"))




        study_public = cls(
            name=name,
            agent=agent,
            states=states,
            design=design,
            styles=styles,
            description=description,
            created_at=created_at,
        )


        study_public.additional_properties = d
        return study_public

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
