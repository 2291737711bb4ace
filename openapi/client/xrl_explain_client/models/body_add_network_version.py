from __future__ import annotations

from collections.abc import Mapping
from typing import Any, TypeVar, BinaryIO, TextIO, TYPE_CHECKING, Generator

from attrs import define as _attrs_define
from attrs import field as _attrs_field
import json
from .. import types

from ..types import UNSET, Unset

from ..types import File, FileTypes
from ..types import UNSET, Unset
from io import BytesIO






T = TypeVar("T", bound="BodyAddNetworkVersion")



@_attrs_define
class BodyAddNetworkVersion:
    """ 
        Attributes:
            architecture (str): `paper-cnn` or `mlp`.
            weights (File): The weights, as a safetensors file.
            spec (str | Unset): The architecture's arguments, a JSON object. Default: '{}'.
            description (str | Unset):  Default: ''.
            aliases (str | Unset): Comma-separated aliases to point here. Default: ''.
     """

    architecture: str
    weights: File
    spec: str | Unset = '{}'
    description: str | Unset = ''
    aliases: str | Unset = ''
    additional_properties: dict[str, Any] = _attrs_field(init=False, factory=dict)





    def to_dict(self) -> dict[str, Any]:
        architecture = self.architecture

        weights = self.weights.to_tuple()


        spec = self.spec

        description = self.description

        aliases = self.aliases


        field_dict: dict[str, Any] = {}
        field_dict.update(self.additional_properties)
        field_dict.update({
            "architecture": architecture,
            "weights": weights,
        })
        if spec is not UNSET:
            field_dict["spec"] = spec
        if description is not UNSET:
            field_dict["description"] = description
        if aliases is not UNSET:
            field_dict["aliases"] = aliases

        return field_dict


    def to_multipart(self) -> types.RequestFiles:
        files: types.RequestFiles = []

        files.append(("architecture", (None, str(self.architecture).encode(), "text/plain")))



        files.append(("weights", self.weights.to_tuple()))



        if not isinstance(self.spec, Unset):
            files.append(("spec", (None, str(self.spec).encode(), "text/plain")))



        if not isinstance(self.description, Unset):
            files.append(("description", (None, str(self.description).encode(), "text/plain")))



        if not isinstance(self.aliases, Unset):
            files.append(("aliases", (None, str(self.aliases).encode(), "text/plain")))




        for prop_name, prop in self.additional_properties.items():
            files.append((prop_name, (None, str(prop).encode(), "text/plain")))



        return files


    @classmethod
    def from_dict(cls: type[T], src_dict: Mapping[str, Any]) -> T:
        d = dict(src_dict)
        architecture = d.pop("architecture")

        weights = File(
             payload = BytesIO(d.pop("weights"))
        )




        spec = d.pop("spec", UNSET)

        description = d.pop("description", UNSET)

        aliases = d.pop("aliases", UNSET)

        body_add_network_version = cls(
            architecture=architecture,
            weights=weights,
            spec=spec,
            description=description,
            aliases=aliases,
        )


        body_add_network_version.additional_properties = d
        return body_add_network_version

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
