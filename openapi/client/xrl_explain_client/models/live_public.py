from __future__ import annotations

from collections.abc import Mapping
from typing import Any, TypeVar, BinaryIO, TextIO, TYPE_CHECKING, Generator

from attrs import define as _attrs_define
from attrs import field as _attrs_field

from ..types import UNSET, Unset

from typing import cast
import datetime

if TYPE_CHECKING:
  from ..models.explain_response import ExplainResponse





T = TypeVar("T", bound="LivePublic")



@_attrs_define
class LivePublic:
    """ 
        Attributes:
            agent (str):
            asked_at (datetime.datetime):
            answer (ExplainResponse):
     """

    agent: str
    asked_at: datetime.datetime
    answer: ExplainResponse
    additional_properties: dict[str, Any] = _attrs_field(init=False, factory=dict)





    def to_dict(self) -> dict[str, Any]:
        from ..models.explain_response import ExplainResponse # noqa: PLC0415
        agent = self.agent

        asked_at = self.asked_at.isoformat()

        answer = self.answer.to_dict()


        field_dict: dict[str, Any] = {}
        field_dict.update(self.additional_properties)
        field_dict.update({
            "agent": agent,
            "asked_at": asked_at,
            "answer": answer,
        })

        return field_dict



    @classmethod
    def from_dict(cls: type[T], src_dict: Mapping[str, Any]) -> T:
        from ..models.explain_response import ExplainResponse # noqa: PLC0415
        d = dict(src_dict)
        agent = d.pop("agent")

        asked_at = datetime.datetime.fromisoformat(d.pop("asked_at"))




        answer = ExplainResponse.from_dict(d.pop("answer"))




        live_public = cls(
            agent=agent,
            asked_at=asked_at,
            answer=answer,
        )


        live_public.additional_properties = d
        return live_public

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
