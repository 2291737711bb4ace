from __future__ import annotations

from collections.abc import Mapping
from typing import Any, TypeVar, BinaryIO, TextIO, TYPE_CHECKING, Generator

from attrs import define as _attrs_define
from attrs import field as _attrs_field

from ..types import UNSET, Unset

from ..models.box_observation_dtype import BoxObservationDtype
from ..types import UNSET, Unset
from typing import cast
from typing import Literal, cast






T = TypeVar("T", bound="BoxObservation")



@_attrs_define
class BoxObservation:
    """ 
        Attributes:
            type_ (Literal['box']):  Default: 'box'.
            shape (list[int]):
            dtype (BoxObservationDtype | Unset):  Default: BoxObservationDtype.FLOAT32.
     """

    shape: list[int]
    type_: Literal['box'] = 'box'
    dtype: BoxObservationDtype | Unset = BoxObservationDtype.FLOAT32





    def to_dict(self) -> dict[str, Any]:
        type_ = self.type_

        shape = self.shape



        dtype: str | Unset = UNSET
        if not isinstance(self.dtype, Unset):
            dtype = self.dtype.value



        field_dict: dict[str, Any] = {}

        field_dict.update({
            "type": type_,
            "shape": shape,
        })
        if dtype is not UNSET:
            field_dict["dtype"] = dtype

        return field_dict



    @classmethod
    def from_dict(cls: type[T], src_dict: Mapping[str, Any]) -> T:
        d = dict(src_dict)
        type_ = cast(Literal['box'] , d.pop("type"))
        if type_ != 'box':
            raise ValueError(f"type must match const 'box', got '{type_}'")

        shape = cast(list[int], d.pop("shape"))


        _dtype = d.pop("dtype", UNSET)
        dtype: BoxObservationDtype | Unset
        if isinstance(_dtype,  Unset):
            dtype = UNSET
        else:
            dtype = BoxObservationDtype(_dtype)




        box_observation = cls(
            type_=type_,
            shape=shape,
            dtype=dtype,
        )

        return box_observation

