"""Small conversions shared by the wrappers."""

from __future__ import annotations

import ctypes
import enum
import operator

from ._native import _Struct


def struct_with(cls: type[_Struct], base: _Struct, overrides: dict) -> _Struct:
    """A copy of ``base`` with ``overrides`` applied; unknown or reserved names are a TypeError."""
    out = cls.from_buffer_copy(bytes(base))
    names = {name for name, _ in cls._fields_ if name != "reserved"}
    for key, value in overrides.items():
        if key not in names:
            raise TypeError(f"{cls.__name__} has no field {key!r} (fields: {', '.join(sorted(names))})")
        setattr(out, key, value)
    return out


def enum_code(enum_type: type[enum.IntEnum], value) -> int:
    """The integer code of ``value``: a member, its name (case-insensitive) or an int.

    Unknown ints pass through unchanged, so the library itself reports them (as INVALID_ARGUMENT).
    """
    if isinstance(value, str):
        try:
            return int(enum_type[value.upper().replace("-", "_").replace(" ", "_")])
        except KeyError:
            names = ", ".join(m.name.lower() for m in enum_type)
            raise ValueError(f"unknown {enum_type.__name__} {value!r} (one of {names})") from None
    if isinstance(value, bool):
        raise TypeError(f"{enum_type.__name__} must be a member, a name or an int, not bool")
    try:
        return operator.index(value)
    except TypeError:
        raise TypeError(f"{enum_type.__name__} must be a member, a name or an int, not {type(value).__name__}") from None


def out_pointer(struct_type):
    """A fresh zeroed struct and its pointer, for an out-parameter."""
    value = struct_type()
    return value, ctypes.byref(value)
