from __future__ import annotations

from collections.abc import Mapping
from typing import Any, TypeVar, BinaryIO, TextIO, TYPE_CHECKING, Generator

from attrs import define as _attrs_define
from attrs import field as _attrs_field

from ..types import UNSET, Unset

from ..models.session_public_stage import SessionPublicStage
from typing import cast

if TYPE_CHECKING:
  from ..models.item import Item
  from ..models.trial_public import TrialPublic





T = TypeVar("T", bound="SessionPublic")



@_attrs_define
class SessionPublic:
    """ Where a participant stands; a reload asks for it and goes on from there.

        Attributes:
            study (str):
            stage (SessionPublicStage):
            consent (str):
            debrief (str): Sent once every trial and the questionnaire are done.
            trial (None | TrialPublic): At the `trial` stage: the one to answer.
            questionnaire (list[Item]): At the `questionnaire` stage: its items.
            done (int): Trials answered.
            total (int):
     """

    study: str
    stage: SessionPublicStage
    consent: str
    debrief: str
    trial: None | TrialPublic
    questionnaire: list[Item]
    done: int
    total: int
    additional_properties: dict[str, Any] = _attrs_field(init=False, factory=dict)





    def to_dict(self) -> dict[str, Any]:
        from ..models.item import Item # noqa: PLC0415
        from ..models.trial_public import TrialPublic # noqa: PLC0415
        study = self.study

        stage = self.stage.value

        consent = self.consent

        debrief = self.debrief

        trial: dict[str, Any] | None
        if isinstance(self.trial, TrialPublic):
            trial = self.trial.to_dict()
        else:
            trial = self.trial

        questionnaire = []
        for questionnaire_item_data in self.questionnaire:
            questionnaire_item = questionnaire_item_data.to_dict()
            questionnaire.append(questionnaire_item)



        done = self.done

        total = self.total


        field_dict: dict[str, Any] = {}
        field_dict.update(self.additional_properties)
        field_dict.update({
            "study": study,
            "stage": stage,
            "consent": consent,
            "debrief": debrief,
            "trial": trial,
            "questionnaire": questionnaire,
            "done": done,
            "total": total,
        })

        return field_dict



    @classmethod
    def from_dict(cls: type[T], src_dict: Mapping[str, Any]) -> T:
        from ..models.item import Item # noqa: PLC0415
        from ..models.trial_public import TrialPublic # noqa: PLC0415
        d = dict(src_dict)
        study = d.pop("study")

        stage = SessionPublicStage(d.pop("stage"))




        consent = d.pop("consent")

        debrief = d.pop("debrief")

        def _parse_trial(data: object) -> None | TrialPublic:
            if data is None:
                return data
            try:
                if not isinstance(data, dict):
                    raise TypeError()
                trial_type_0 = TrialPublic.from_dict(data)



                return trial_type_0
            except (TypeError, ValueError, AttributeError, KeyError):
                pass
            return cast(None | TrialPublic, data)

        trial = _parse_trial(d.pop("trial"))


        questionnaire = []
        _questionnaire = d.pop("questionnaire")
        for questionnaire_item_data in (_questionnaire):
            questionnaire_item = Item.from_dict(questionnaire_item_data)



            questionnaire.append(questionnaire_item)


        done = d.pop("done")

        total = d.pop("total")

        session_public = cls(
            study=study,
            stage=stage,
            consent=consent,
            debrief=debrief,
            trial=trial,
            questionnaire=questionnaire,
            done=done,
            total=total,
        )


        session_public.additional_properties = d
        return session_public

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
