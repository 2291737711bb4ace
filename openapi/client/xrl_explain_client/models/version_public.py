from __future__ import annotations

from collections.abc import Mapping
from typing import Any, TypeVar, BinaryIO, TextIO, TYPE_CHECKING, Generator

from attrs import define as _attrs_define
from attrs import field as _attrs_field

from ..types import UNSET, Unset

from ..models.version_public_kind import VersionPublicKind
from ..models.version_public_methods_item import VersionPublicMethodsItem
from ..types import UNSET, Unset
from typing import cast
import datetime

if TYPE_CHECKING:
  from ..models.artifact_public import ArtifactPublic





T = TypeVar("T", bound="VersionPublic")



@_attrs_define
class VersionPublic:
    """ 
        Attributes:
            agent (str):
            number (int):
            kind (VersionPublicKind):
            description (str):
            created_at (datetime.datetime):
            aliases (list[str]):
            artifacts (list[ArtifactPublic]):
            methods (list[VersionPublicMethodsItem]): Estimators this version can answer with.
            warnings (list[str] | Unset): At registration: what in the Q-values (the table's, or the probes') would make the
                explanations misleading with the agent's r_t and r_min.
     """

    agent: str
    number: int
    kind: VersionPublicKind
    description: str
    created_at: datetime.datetime
    aliases: list[str]
    artifacts: list[ArtifactPublic]
    methods: list[VersionPublicMethodsItem]
    warnings: list[str] | Unset = UNSET
    additional_properties: dict[str, Any] = _attrs_field(init=False, factory=dict)





    def to_dict(self) -> dict[str, Any]:
        from ..models.artifact_public import ArtifactPublic # noqa: PLC0415
        agent = self.agent

        number = self.number

        kind = self.kind.value

        description = self.description

        created_at = self.created_at.isoformat()

        aliases = self.aliases



        artifacts = []
        for artifacts_item_data in self.artifacts:
            artifacts_item = artifacts_item_data.to_dict()
            artifacts.append(artifacts_item)



        methods = []
        for methods_item_data in self.methods:
            methods_item = methods_item_data.value
            methods.append(methods_item)



        warnings: list[str] | Unset = UNSET
        if not isinstance(self.warnings, Unset):
            warnings = self.warnings




        field_dict: dict[str, Any] = {}
        field_dict.update(self.additional_properties)
        field_dict.update({
            "agent": agent,
            "number": number,
            "kind": kind,
            "description": description,
            "created_at": created_at,
            "aliases": aliases,
            "artifacts": artifacts,
            "methods": methods,
        })
        if warnings is not UNSET:
            field_dict["warnings"] = warnings

        return field_dict



    @classmethod
    def from_dict(cls: type[T], src_dict: Mapping[str, Any]) -> T:
        from ..models.artifact_public import ArtifactPublic # noqa: PLC0415
        d = dict(src_dict)
        agent = d.pop("agent")

        number = d.pop("number")

        kind = VersionPublicKind(d.pop("kind"))




        description = d.pop("description")

        created_at = datetime.datetime.fromisoformat(d.pop("created_at"))




        aliases = cast(list[str], d.pop("aliases"))


        artifacts = []
        _artifacts = d.pop("artifacts")
        for artifacts_item_data in (_artifacts):
            artifacts_item = ArtifactPublic.from_dict(artifacts_item_data)



            artifacts.append(artifacts_item)


        methods = []
        _methods = d.pop("methods")
        for methods_item_data in (_methods):
            methods_item = VersionPublicMethodsItem(methods_item_data)



            methods.append(methods_item)


        warnings = cast(list[str], d.pop("warnings", UNSET))


        version_public = cls(
            agent=agent,
            number=number,
            kind=kind,
            description=description,
            created_at=created_at,
            aliases=aliases,
            artifacts=artifacts,
            methods=methods,
            warnings=warnings,
        )


        version_public.additional_properties = d
        return version_public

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
