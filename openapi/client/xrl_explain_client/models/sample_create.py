from __future__ import annotations

from collections.abc import Mapping
from typing import Any, TypeVar, BinaryIO, TextIO, TYPE_CHECKING, Generator

from attrs import define as _attrs_define
from attrs import field as _attrs_field

from ..types import UNSET, Unset







T = TypeVar("T", bound="SampleCreate")



@_attrs_define
class SampleCreate:
    """ A sample observation of an image agent, which its page offers people to try.

        Attributes:
            name (str): Shown on the agent's page, e.g. `start 1`.
            image (str): The observation as a base64-encoded PNG (or a data: URL) of the agent's observation shape, as
                /explain takes it.
     """

    name: str
    image: str





    def to_dict(self) -> dict[str, Any]:
        name = self.name

        image = self.image


        field_dict: dict[str, Any] = {}

        field_dict.update({
            "name": name,
            "image": image,
        })

        return field_dict



    @classmethod
    def from_dict(cls: type[T], src_dict: Mapping[str, Any]) -> T:
        d = dict(src_dict)
        name = d.pop("name")

        image = d.pop("image")

        sample_create = cls(
            name=name,
            image=image,
        )

        return sample_create

