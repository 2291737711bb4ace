from __future__ import annotations

from collections.abc import Mapping
from typing import Any, TypeVar, BinaryIO, TextIO, TYPE_CHECKING, Generator

from attrs import define as _attrs_define
from attrs import field as _attrs_field

from ..types import UNSET, Unset

from ..types import UNSET, Unset
from typing import cast






T = TypeVar("T", bound="VersionCreate")



@_attrs_define
class VersionCreate:
    """ A tabular version: tables as JSON arrays of shape (n_states, n_actions).

        Attributes:
            q_table (list[list[float]]):
            description (str | Unset):  Default: ''.
            p_table (list[list[float]] | None | Unset):
            t_total (list[list[int]] | None | Unset): Memory counts T_t.
            t_success (list[list[int]] | None | Unset): Memory counts T_s.
            aliases (list[str] | Unset): Aliases to point here.
     """

    q_table: list[list[float]]
    description: str | Unset = ''
    p_table: list[list[float]] | None | Unset = UNSET
    t_total: list[list[int]] | None | Unset = UNSET
    t_success: list[list[int]] | None | Unset = UNSET
    aliases: list[str] | Unset = UNSET





    def to_dict(self) -> dict[str, Any]:
        q_table = []
        for q_table_item_data in self.q_table:
            q_table_item = q_table_item_data


            q_table.append(q_table_item)



        description = self.description

        p_table: list[list[float]] | None | Unset
        if isinstance(self.p_table, Unset):
            p_table = UNSET
        elif isinstance(self.p_table, list):
            p_table = []
            for p_table_type_0_item_data in self.p_table:
                p_table_type_0_item = p_table_type_0_item_data


                p_table.append(p_table_type_0_item)


        else:
            p_table = self.p_table

        t_total: list[list[int]] | None | Unset
        if isinstance(self.t_total, Unset):
            t_total = UNSET
        elif isinstance(self.t_total, list):
            t_total = []
            for t_total_type_0_item_data in self.t_total:
                t_total_type_0_item = t_total_type_0_item_data


                t_total.append(t_total_type_0_item)


        else:
            t_total = self.t_total

        t_success: list[list[int]] | None | Unset
        if isinstance(self.t_success, Unset):
            t_success = UNSET
        elif isinstance(self.t_success, list):
            t_success = []
            for t_success_type_0_item_data in self.t_success:
                t_success_type_0_item = t_success_type_0_item_data


                t_success.append(t_success_type_0_item)


        else:
            t_success = self.t_success

        aliases: list[str] | Unset = UNSET
        if not isinstance(self.aliases, Unset):
            aliases = self.aliases




        field_dict: dict[str, Any] = {}

        field_dict.update({
            "q_table": q_table,
        })
        if description is not UNSET:
            field_dict["description"] = description
        if p_table is not UNSET:
            field_dict["p_table"] = p_table
        if t_total is not UNSET:
            field_dict["t_total"] = t_total
        if t_success is not UNSET:
            field_dict["t_success"] = t_success
        if aliases is not UNSET:
            field_dict["aliases"] = aliases

        return field_dict



    @classmethod
    def from_dict(cls: type[T], src_dict: Mapping[str, Any]) -> T:
        d = dict(src_dict)
        q_table = []
        _q_table = d.pop("q_table")
        for q_table_item_data in (_q_table):
            q_table_item = cast(list[float], q_table_item_data)

            q_table.append(q_table_item)


        description = d.pop("description", UNSET)

        def _parse_p_table(data: object) -> list[list[float]] | None | Unset:
            if data is None:
                return data
            if isinstance(data, Unset):
                return data
            try:
                if not isinstance(data, list):
                    raise TypeError()
                p_table_type_0 = []
                _p_table_type_0 = data
                for p_table_type_0_item_data in (_p_table_type_0):
                    p_table_type_0_item = cast(list[float], p_table_type_0_item_data)

                    p_table_type_0.append(p_table_type_0_item)

                return p_table_type_0
            except (TypeError, ValueError, AttributeError, KeyError):
                pass
            return cast(list[list[float]] | None | Unset, data)

        p_table = _parse_p_table(d.pop("p_table", UNSET))


        def _parse_t_total(data: object) -> list[list[int]] | None | Unset:
            if data is None:
                return data
            if isinstance(data, Unset):
                return data
            try:
                if not isinstance(data, list):
                    raise TypeError()
                t_total_type_0 = []
                _t_total_type_0 = data
                for t_total_type_0_item_data in (_t_total_type_0):
                    t_total_type_0_item = cast(list[int], t_total_type_0_item_data)

                    t_total_type_0.append(t_total_type_0_item)

                return t_total_type_0
            except (TypeError, ValueError, AttributeError, KeyError):
                pass
            return cast(list[list[int]] | None | Unset, data)

        t_total = _parse_t_total(d.pop("t_total", UNSET))


        def _parse_t_success(data: object) -> list[list[int]] | None | Unset:
            if data is None:
                return data
            if isinstance(data, Unset):
                return data
            try:
                if not isinstance(data, list):
                    raise TypeError()
                t_success_type_0 = []
                _t_success_type_0 = data
                for t_success_type_0_item_data in (_t_success_type_0):
                    t_success_type_0_item = cast(list[int], t_success_type_0_item_data)

                    t_success_type_0.append(t_success_type_0_item)

                return t_success_type_0
            except (TypeError, ValueError, AttributeError, KeyError):
                pass
            return cast(list[list[int]] | None | Unset, data)

        t_success = _parse_t_success(d.pop("t_success", UNSET))


        aliases = cast(list[str], d.pop("aliases", UNSET))


        version_create = cls(
            q_table=q_table,
            description=description,
            p_table=p_table,
            t_total=t_total,
            t_success=t_success,
            aliases=aliases,
        )

        return version_create

