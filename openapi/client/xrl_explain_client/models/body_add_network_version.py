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
from typing import cast






T = TypeVar("T", bound="BodyAddNetworkVersion")



@_attrs_define
class BodyAddNetworkVersion:
    """ 
        Attributes:
            architecture (str): `onnx` (any Q-network, the file in `model`), or `paper-cnn` or `mlp` (the weights in
                `weights`).
            model (File | None | Unset): The ONNX model (architecture `onnx`): one float32 input (N, *observation shape),
                the Q-values (N, n_actions) and optionally the success head as outputs.
            weights (File | None | Unset): The weights, as a safetensors file (architectures `paper-cnn`, `mlp`).
            spec (str | Unset): A JSON object: the architecture's arguments, or for `onnx` optionally `input`, `q_output`,
                `success_output`, `channels_first`, `divide_by`. Default: '{}'.
            probes (str | Unset): Optional JSON list of `{observation, q_values, success?}` computed by the uploader's
                framework; the version is refused when the served model differs. Default: ''.
            description (str | Unset):  Default: ''.
            aliases (str | Unset): Comma-separated aliases to point here. Default: ''.
     """

    architecture: str
    model: File | None | Unset = UNSET
    weights: File | None | Unset = UNSET
    spec: str | Unset = '{}'
    probes: str | Unset = ''
    description: str | Unset = ''
    aliases: str | Unset = ''
    additional_properties: dict[str, Any] = _attrs_field(init=False, factory=dict)





    def to_dict(self) -> dict[str, Any]:
        architecture = self.architecture

        model: FileTypes | None | Unset
        if isinstance(self.model, Unset):
            model = UNSET
        elif isinstance(self.model, File):
            model = self.model.to_tuple()

        else:
            model = self.model

        weights: FileTypes | None | Unset
        if isinstance(self.weights, Unset):
            weights = UNSET
        elif isinstance(self.weights, File):
            weights = self.weights.to_tuple()

        else:
            weights = self.weights

        spec = self.spec

        probes = self.probes

        description = self.description

        aliases = self.aliases


        field_dict: dict[str, Any] = {}
        field_dict.update(self.additional_properties)
        field_dict.update({
            "architecture": architecture,
        })
        if model is not UNSET:
            field_dict["model"] = model
        if weights is not UNSET:
            field_dict["weights"] = weights
        if spec is not UNSET:
            field_dict["spec"] = spec
        if probes is not UNSET:
            field_dict["probes"] = probes
        if description is not UNSET:
            field_dict["description"] = description
        if aliases is not UNSET:
            field_dict["aliases"] = aliases

        return field_dict


    def to_multipart(self) -> types.RequestFiles:
        files: types.RequestFiles = []

        files.append(("architecture", (None, str(self.architecture).encode(), "text/plain")))



        if not isinstance(self.model, Unset):
            if isinstance(self.model, File):

                files.append(("model", self.model.to_tuple()))
            else:
                files.append(("model", (None, str(self.model).encode(), "text/plain")))


        if not isinstance(self.weights, Unset):
            if isinstance(self.weights, File):

                files.append(("weights", self.weights.to_tuple()))
            else:
                files.append(("weights", (None, str(self.weights).encode(), "text/plain")))


        if not isinstance(self.spec, Unset):
            files.append(("spec", (None, str(self.spec).encode(), "text/plain")))



        if not isinstance(self.probes, Unset):
            files.append(("probes", (None, str(self.probes).encode(), "text/plain")))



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

        def _parse_model(data: object) -> File | None | Unset:
            if data is None:
                return data
            if isinstance(data, Unset):
                return data
            try:
                if not isinstance(data, bytes):
                    raise TypeError()
                model_type_0 = File(
                     payload = BytesIO(data)
                )



                return model_type_0
            except (TypeError, ValueError, AttributeError, KeyError):
                pass
            return cast(File | None | Unset, data)

        model = _parse_model(d.pop("model", UNSET))


        def _parse_weights(data: object) -> File | None | Unset:
            if data is None:
                return data
            if isinstance(data, Unset):
                return data
            try:
                if not isinstance(data, bytes):
                    raise TypeError()
                weights_type_0 = File(
                     payload = BytesIO(data)
                )



                return weights_type_0
            except (TypeError, ValueError, AttributeError, KeyError):
                pass
            return cast(File | None | Unset, data)

        weights = _parse_weights(d.pop("weights", UNSET))


        spec = d.pop("spec", UNSET)

        probes = d.pop("probes", UNSET)

        description = d.pop("description", UNSET)

        aliases = d.pop("aliases", UNSET)

        body_add_network_version = cls(
            architecture=architecture,
            model=model,
            weights=weights,
            spec=spec,
            probes=probes,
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
