from __future__ import annotations

from collections.abc import Mapping
from typing import Any, TypeVar, BinaryIO, TextIO, TYPE_CHECKING, Generator

from attrs import define as _attrs_define
from attrs import field as _attrs_field

from ..types import UNSET, Unset

from ..models.study_public_design import StudyPublicDesign
from typing import cast
import datetime

if TYPE_CHECKING:
  from ..models.condition import Condition
  from ..models.item import Item





T = TypeVar("T", bound="StudyPublic")



@_attrs_define
class StudyPublic:
    """ 
        Attributes:
            name (str):
            agent (str):
            states (list[int | str]):
            design (StudyPublicDesign):
            styles (list[str]): The conditions' styles, in order.
            conditions (list[Condition]):
            items (list[Item]):
            questionnaire (list[Item]):
            consent (str):
            debrief (str):
            description (str):
            version (int): 1, and one more for each change before it was locked.
            locked (bool): Since its first participant started: no change then.
            created_at (datetime.datetime):
     """

    name: str
    agent: str
    states: list[int | str]
    design: StudyPublicDesign
    styles: list[str]
    conditions: list[Condition]
    items: list[Item]
    questionnaire: list[Item]
    consent: str
    debrief: str
    description: str
    version: int
    locked: bool
    created_at: datetime.datetime
    additional_properties: dict[str, Any] = _attrs_field(init=False, factory=dict)





    def to_dict(self) -> dict[str, Any]:
        from ..models.condition import Condition # noqa: PLC0415
        from ..models.item import Item # noqa: PLC0415
        name = self.name

        agent = self.agent

        states = []
        for states_item_data in self.states:
            states_item: int | str
            states_item = states_item_data
            states.append(states_item)



        design = self.design.value

        styles = self.styles



        conditions = []
        for conditions_item_data in self.conditions:
            conditions_item = conditions_item_data.to_dict()
            conditions.append(conditions_item)



        items = []
        for items_item_data in self.items:
            items_item = items_item_data.to_dict()
            items.append(items_item)



        questionnaire = []
        for questionnaire_item_data in self.questionnaire:
            questionnaire_item = questionnaire_item_data.to_dict()
            questionnaire.append(questionnaire_item)



        consent = self.consent

        debrief = self.debrief

        description = self.description

        version = self.version

        locked = self.locked

        created_at = self.created_at.isoformat()


        field_dict: dict[str, Any] = {}
        field_dict.update(self.additional_properties)
        field_dict.update({
            "name": name,
            "agent": agent,
            "states": states,
            "design": design,
            "styles": styles,
            "conditions": conditions,
            "items": items,
            "questionnaire": questionnaire,
            "consent": consent,
            "debrief": debrief,
            "description": description,
            "version": version,
            "locked": locked,
            "created_at": created_at,
        })

        return field_dict



    @classmethod
    def from_dict(cls: type[T], src_dict: Mapping[str, Any]) -> T:
        from ..models.condition import Condition # noqa: PLC0415
        from ..models.item import Item # noqa: PLC0415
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




        styles = cast(list[str], d.pop("styles"))


        conditions = []
        _conditions = d.pop("conditions")
        for conditions_item_data in (_conditions):
            conditions_item = Condition.from_dict(conditions_item_data)



            conditions.append(conditions_item)


        items = []
        _items = d.pop("items")
        for items_item_data in (_items):
            items_item = Item.from_dict(items_item_data)



            items.append(items_item)


        questionnaire = []
        _questionnaire = d.pop("questionnaire")
        for questionnaire_item_data in (_questionnaire):
            questionnaire_item = Item.from_dict(questionnaire_item_data)



            questionnaire.append(questionnaire_item)


        consent = d.pop("consent")

        debrief = d.pop("debrief")

        description = d.pop("description")

        version = d.pop("version")

        locked = d.pop("locked")

        created_at = datetime.datetime.fromisoformat(d.pop("created_at"))




        study_public = cls(
            name=name,
            agent=agent,
            states=states,
            design=design,
            styles=styles,
            conditions=conditions,
            items=items,
            questionnaire=questionnaire,
            consent=consent,
            debrief=debrief,
            description=description,
            version=version,
            locked=locked,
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
