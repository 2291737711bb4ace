from __future__ import annotations

from collections.abc import Mapping
from typing import Any, TypeVar, BinaryIO, TextIO, TYPE_CHECKING, Generator

from attrs import define as _attrs_define
from attrs import field as _attrs_field

from ..types import UNSET, Unset

from typing import cast

if TYPE_CHECKING:
  from ..models.artifact_public_meta import ArtifactPublicMeta





T = TypeVar("T", bound="ArtifactPublic")



@_attrs_define
class ArtifactPublic:
    """ 
        Attributes:
            kind (str):
            format_ (str):
            sha256 (str):
            size (int):
            meta (ArtifactPublicMeta):
     """

    kind: str
    format_: str
    sha256: str
    size: int
    meta: ArtifactPublicMeta
    additional_properties: dict[str, Any] = _attrs_field(init=False, factory=dict)





    def to_dict(self) -> dict[str, Any]:
        from ..models.artifact_public_meta import ArtifactPublicMeta # noqa: PLC0415
        kind = self.kind

        format_ = self.format_

        sha256 = self.sha256

        size = self.size

        meta = self.meta.to_dict()


        field_dict: dict[str, Any] = {}
        field_dict.update(self.additional_properties)
        field_dict.update({
            "kind": kind,
            "format": format_,
            "sha256": sha256,
            "size": size,
            "meta": meta,
        })

        return field_dict



    @classmethod
    def from_dict(cls: type[T], src_dict: Mapping[str, Any]) -> T:
        from ..models.artifact_public_meta import ArtifactPublicMeta # noqa: PLC0415
        d = dict(src_dict)
        kind = d.pop("kind")

        format_ = d.pop("format")

        sha256 = d.pop("sha256")

        size = d.pop("size")

        meta = ArtifactPublicMeta.from_dict(d.pop("meta"))




        artifact_public = cls(
            kind=kind,
            format_=format_,
            sha256=sha256,
            size=size,
            meta=meta,
        )


        artifact_public.additional_properties = d
        return artifact_public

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
