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

if TYPE_CHECKING:
  from ..models.condition import Condition
  from ..models.item import Item





T = TypeVar("T", bound="StudyCreate")



@_attrs_define
class StudyCreate:
    """ A study definition (the API's body, and the YAML of `xrl study create FILE`).

        Attributes:
            agent (str): URL-safe: letters, digits, . _ -
            states (list[int | str]): States shown, in order (ids or labels): each condition's block shows them all.
            design (StudyCreateDesign | Unset): `between`: each participant sees one condition, balanced by block
                randomisation; `within`: every condition, in an order from a balanced Latin square; `random`: each trial's
                condition drawn at random; `fixed`: the conditions in order, one per trial, cycled. Default:
                StudyCreateDesign.RANDOM.
            conditions (list[Condition] | Unset): The conditions (default: one per entry of `styles`).
            styles (list[StudyCreateStylesItem] | Unset): Shorthand for conditions named after their style (used when
                `conditions` is empty).
            items (list[Item] | Unset): Asked after every trial.
            questionnaire (list[Item] | Unset): Asked once, after the last trial.
            consent (str | Unset): The consent page's text (empty: no consent page). Default: ''.
            debrief (str | Unset):  Default: ''.
            seed (int | None | Unset): Of the assignment's randomisation (default: drawn when the study is made).
            description (str | Unset):  Default: ''.
     """

    agent: str
    states: list[int | str]
    design: StudyCreateDesign | Unset = StudyCreateDesign.RANDOM
    conditions: list[Condition] | Unset = UNSET
    styles: list[StudyCreateStylesItem] | Unset = UNSET
    items: list[Item] | Unset = UNSET
    questionnaire: list[Item] | Unset = UNSET
    consent: str | Unset = ''
    debrief: str | Unset = ''
    seed: int | None | Unset = UNSET
    description: str | Unset = ''





    def to_dict(self) -> dict[str, Any]:
        from ..models.condition import Condition # noqa: PLC0415
        from ..models.item import Item # noqa: PLC0415
        agent = self.agent

        states = []
        for states_item_data in self.states:
            states_item: int | str
            states_item = states_item_data
            states.append(states_item)



        design: str | Unset = UNSET
        if not isinstance(self.design, Unset):
            design = self.design.value


        conditions: list[dict[str, Any]] | Unset = UNSET
        if not isinstance(self.conditions, Unset):
            conditions = []
            for conditions_item_data in self.conditions:
                conditions_item = conditions_item_data.to_dict()
                conditions.append(conditions_item)



        styles: list[str] | Unset = UNSET
        if not isinstance(self.styles, Unset):
            styles = []
            for styles_item_data in self.styles:
                styles_item = styles_item_data.value
                styles.append(styles_item)



        items: list[dict[str, Any]] | Unset = UNSET
        if not isinstance(self.items, Unset):
            items = []
            for items_item_data in self.items:
                items_item = items_item_data.to_dict()
                items.append(items_item)



        questionnaire: list[dict[str, Any]] | Unset = UNSET
        if not isinstance(self.questionnaire, Unset):
            questionnaire = []
            for questionnaire_item_data in self.questionnaire:
                questionnaire_item = questionnaire_item_data.to_dict()
                questionnaire.append(questionnaire_item)



        consent = self.consent

        debrief = self.debrief

        seed: int | None | Unset
        if isinstance(self.seed, Unset):
            seed = UNSET
        else:
            seed = self.seed

        description = self.description


        field_dict: dict[str, Any] = {}

        field_dict.update({
            "agent": agent,
            "states": states,
        })
        if design is not UNSET:
            field_dict["design"] = design
        if conditions is not UNSET:
            field_dict["conditions"] = conditions
        if styles is not UNSET:
            field_dict["styles"] = styles
        if items is not UNSET:
            field_dict["items"] = items
        if questionnaire is not UNSET:
            field_dict["questionnaire"] = questionnaire
        if consent is not UNSET:
            field_dict["consent"] = consent
        if debrief is not UNSET:
            field_dict["debrief"] = debrief
        if seed is not UNSET:
            field_dict["seed"] = seed
        if description is not UNSET:
            field_dict["description"] = description

        return field_dict



    @classmethod
    def from_dict(cls: type[T], src_dict: Mapping[str, Any]) -> T:
        from ..models.condition import Condition # noqa: PLC0415
        from ..models.item import Item # noqa: PLC0415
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




        _conditions = d.pop("conditions", UNSET)
        conditions: list[Condition] | Unset = UNSET
        if _conditions is not UNSET:
            conditions = []
            for conditions_item_data in _conditions:
                conditions_item = Condition.from_dict(conditions_item_data)



                conditions.append(conditions_item)


        _styles = d.pop("styles", UNSET)
        styles: list[StudyCreateStylesItem] | Unset = UNSET
        if _styles is not UNSET:
            styles = []
            for styles_item_data in _styles:
                styles_item = StudyCreateStylesItem(styles_item_data)



                styles.append(styles_item)


        _items = d.pop("items", UNSET)
        items: list[Item] | Unset = UNSET
        if _items is not UNSET:
            items = []
            for items_item_data in _items:
                items_item = Item.from_dict(items_item_data)



                items.append(items_item)


        _questionnaire = d.pop("questionnaire", UNSET)
        questionnaire: list[Item] | Unset = UNSET
        if _questionnaire is not UNSET:
            questionnaire = []
            for questionnaire_item_data in _questionnaire:
                questionnaire_item = Item.from_dict(questionnaire_item_data)



                questionnaire.append(questionnaire_item)


        consent = d.pop("consent", UNSET)

        debrief = d.pop("debrief", UNSET)

        def _parse_seed(data: object) -> int | None | Unset:
            if data is None:
                return data
            if isinstance(data, Unset):
                return data
            return cast(int | None | Unset, data)

        seed = _parse_seed(d.pop("seed", UNSET))


        description = d.pop("description", UNSET)

        study_create = cls(
            agent=agent,
            states=states,
            design=design,
            conditions=conditions,
            styles=styles,
            items=items,
            questionnaire=questionnaire,
            consent=consent,
            debrief=debrief,
            seed=seed,
            description=description,
        )

        return study_create

