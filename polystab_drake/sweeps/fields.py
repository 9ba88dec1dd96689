"""A sweep's values checked against the scenario schema: numbers, counts, field paths and a
grid value converted to its field's type.

YAML 1.1 (PyYAML) reads ``1.0e6`` as a string (it wants a sign after the ``e`` and a dot
before it); Drake's loader reads a scenario's numbers by the schema's types, and so does a
grid: each value is converted to the type of the dataclass field its path names.
"""

from __future__ import annotations

import dataclasses as dc
import math
import types
import typing

from polystab_drake.scenarios import Scenario, ScenarioError


def CheckNumber(where: str, key: str, value, *, positive: bool = False) -> float:
    """`value` as a float; a `ScenarioError` naming `key` if it is not a finite number (or
    not positive, with `positive`)."""
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise ScenarioError(f"{where}: {key}: must be a number, got {value!r}")
    value = float(value)
    if not math.isfinite(value) or (positive and not value > 0):
        raise ScenarioError(f"{where}: {key}: must be finite and positive, got {value}")
    return value


def CheckCount(where: str, key: str, value, minimum: int = 1) -> int:
    """`value` if it is an integer >= `minimum`; else a `ScenarioError` naming `key`."""
    if isinstance(value, bool) or not isinstance(value, int) or value < minimum:
        raise ScenarioError(f"{where}: {key}: must be an integer >= {minimum}, got {value!r}")
    return value


def _FieldTypes(config) -> dict:
    try:
        return typing.get_type_hints(type(config))
    except (NameError, TypeError):  # an annotation that does not resolve: the raw ones
        return {field.name: field.type for field in dc.fields(config)}


def FieldType(where: str, scenario: Scenario, path: str):
    """The type of the field at the dotted `path` of `scenario` (walking its values: the
    path goes into the config that is there, ``transversal.kp`` into a PD or a PID).

    Raises:
        ScenarioError: naming ``grid.<path>`` and the fields there, if a part is no field.
    """
    target, hint = scenario, None
    for part in path.split("."):
        if not dc.is_dataclass(target) or part not in {f.name for f in dc.fields(target)}:
            fields = (
                ", ".join(f.name for f in dc.fields(target)) if dc.is_dataclass(target) else ""
            )
            raise ScenarioError(
                f"{where}: grid.{path}: {type(target).__name__} has no field {part!r}"
                + (f" ({fields})" if fields else "")
            )
        hint = _FieldTypes(target).get(part)
        target = getattr(target, part)
    return hint


class _NotOfTypeError(ValueError):
    pass


def _Convert(value, hint):
    """`value` as `hint` (float, int, bool, str, list[...], X | None); values of other
    types (configs, tagged unions) are returned as they are, for the validation to judge."""
    origin = typing.get_origin(hint)
    if origin in (typing.Union, types.UnionType):
        options = typing.get_args(hint)
        if value is None and type(None) in options:
            return None
        simple = [option for option in options if option is not type(None)]
        return _Convert(value, simple[0]) if len(simple) == 1 else value
    if origin is list:
        if not isinstance(value, list):
            raise _NotOfTypeError
        (item,) = typing.get_args(hint) or (typing.Any,)
        return [_Convert(element, item) for element in value]
    if hint in (float, int):
        if isinstance(value, bool) or not isinstance(value, (int, float, str)):
            raise _NotOfTypeError
        if hint is int and isinstance(value, float):
            if not value.is_integer():
                raise _NotOfTypeError
            return int(value)
        try:
            return hint(value)  # a string too: '1.0e6', '12'
        except ValueError:
            raise _NotOfTypeError from None
    if hint in (bool, str) and not isinstance(value, hint):
        raise _NotOfTypeError
    return value


def _TypeName(hint) -> str:
    return getattr(hint, "__name__", None) if not typing.get_args(hint) else str(hint)


def GridValue(where: str, key: str, value, hint):
    """A grid value read by its field's type `hint` (`FieldType`): ``'1.0e6'`` for a float
    field is 1000000.0.

    Raises:
        ScenarioError: naming ``grid.<key>``, if the value is not of that type.
    """
    try:
        return _Convert(value, hint)
    except _NotOfTypeError:
        raise ScenarioError(
            f"{where}: grid.{key}: {value!r} is not of type {_TypeName(hint)}"
        ) from None


def ReplaceField(config, parts: list[str], value):
    """`config` with the field at the path `parts` set to `value` (`dataclasses.replace`
    down the path)."""
    if not parts:
        return value
    return dc.replace(
        config, **{parts[0]: ReplaceField(getattr(config, parts[0]), parts[1:], value)}
    )
