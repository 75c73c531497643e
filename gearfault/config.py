"""Config files: a :class:`~gearfault.params.Scenario` as TOML or JSON, read strictly.

Layout (TOML shown; JSON has the same nesting)::

    [pair.pinion]
    teeth = 21
    normal_module = 0.0016          # m
    ...
    [pair.gear]
    ...
    [operating]
    speed = 1047.1975511965977      # rad/s
    ...
    [crack]                         # optional; absent = healthy
    depth = 0.003                   # m
    angle = 0.3490658503988659      # rad
    [mesh]
    slices = 50
    [integration]
    steps_per_mesh_period = 128

All values are SI.  A section may list only some fields: the others keep their defaults
(the paper's pair and :mod:`gearfault.assumptions`).  An unknown key or a value of the wrong
type is an error naming the key, never silently ignored.
"""

from __future__ import annotations

import dataclasses
import json
import os
import tomllib
import types
import typing
from pathlib import Path
from typing import Any

import tomli_w

from gearfault.fileio import atomic_write_text
from gearfault.params import (
    Crack,
    Gear,
    GearPair,
    IntegrationOptions,
    MeshOptions,
    Operating,
    ParameterError,
    Scenario,
    paper_gear,
)

__all__ = ["dump_config", "load_config", "scenario_from_dict", "scenario_to_dict"]

_SECTIONS: dict[str, type] = {
    "operating": Operating,
    "crack": Crack,
    "mesh": MeshOptions,
    "integration": IntegrationOptions,
}


def _to_plain(obj: Any) -> Any:
    if dataclasses.is_dataclass(obj) and not isinstance(obj, type):
        return {
            f.name: _to_plain(getattr(obj, f.name))
            for f in dataclasses.fields(obj)
            if getattr(obj, f.name) is not None
        }
    return obj


def scenario_to_dict(scenario: Scenario) -> dict[str, Any]:
    """A plain nested dict (SI values) of ``scenario``; ``None`` fields are left out."""
    out: dict[str, Any] = {
        "pair": {"pinion": _to_plain(scenario.pair.pinion), "gear": _to_plain(scenario.pair.gear)},
        "operating": _to_plain(scenario.operating),
        "mesh": _to_plain(scenario.mesh),
        "integration": _to_plain(scenario.integration),
    }
    if scenario.crack is not None:
        out["crack"] = _to_plain(scenario.crack)
    return out


def _type_ok(value: Any, annotation: Any) -> bool:
    origin = typing.get_origin(annotation)
    if annotation is Any:
        return True
    if origin in (typing.Union, types.UnionType):
        return any(_type_ok(value, a) for a in typing.get_args(annotation))
    if origin is typing.Literal:
        return value in typing.get_args(annotation)
    if annotation is type(None):
        return value is None
    if annotation is bool:
        return isinstance(value, bool)
    if annotation is int:
        return isinstance(value, int) and not isinstance(value, bool)
    if annotation is float:
        return isinstance(value, int | float) and not isinstance(value, bool)
    if annotation is str:
        return isinstance(value, str)
    return isinstance(value, annotation)


def _type_text(annotation: Any) -> str:
    """``annotation`` in words, as a config file author would write the value."""
    origin = typing.get_origin(annotation)
    if origin in (typing.Union, types.UnionType):
        args = [a for a in typing.get_args(annotation) if a is not type(None)]
        return " or ".join(_type_text(a) for a in args)
    if origin is typing.Literal:
        return f"one of {typing.get_args(annotation)}"
    words = {bool: "true or false", int: "a whole number", float: "a number", str: "a string"}
    return words.get(annotation, getattr(annotation, "__name__", str(annotation)))


def _build(cls: type, data: Any, where: str, base: Any = None, source: str = "config") -> Any:
    if not isinstance(data, dict):
        raise ValueError(f"{source} [{where}] must be a table of keys, got {type(data).__name__}")
    hints = typing.get_type_hints(cls)
    names = {f.name for f in dataclasses.fields(cls)}
    unknown = sorted(set(data) - names)
    if unknown:
        raise ValueError(
            f"{source} [{where}]: unknown key(s) {unknown}; allowed keys are {sorted(names)}"
        )
    for key, value in data.items():
        if not _type_ok(value, hints[key]):
            raise ValueError(
                f"{source} [{where}].{key} = {value!r} has the wrong type "
                f"({type(value).__name__}); expected {_type_text(hints[key])}"
            )
    if base is None:
        missing = [
            f.name
            for f in dataclasses.fields(cls)
            if f.default is dataclasses.MISSING
            and f.default_factory is dataclasses.MISSING
            and f.name not in data
        ]
        if missing:
            raise ValueError(f"{source} [{where}]: missing required key(s) {missing}")
    try:
        return dataclasses.replace(base, **data) if base is not None else cls(**data)
    except ParameterError as exc:  # name the file's key, not the Python field
        if exc.owner == cls.__name__ and exc.name in data:
            raise ValueError(f"{source} [{where}].{exc.name}{exc.detail}") from exc
        raise ValueError(f"{source} [{where}]: {exc}") from exc
    except ValueError as exc:  # a check across keys of one section
        raise ValueError(f"{source} [{where}]: {exc}") from exc


def scenario_from_dict(data: dict[str, Any], source: str = "config") -> Scenario:
    """Build a validated :class:`Scenario` from a nested dict (as read from TOML/JSON).

    ``source`` names where the dict came from in every refusal (``config file 'x.toml'``).
    """
    if not isinstance(data, dict):
        raise ValueError(f"{source} must be a table at top level")
    allowed = {"pair", *_SECTIONS}
    unknown = sorted(set(data) - allowed)
    if unknown:
        raise ValueError(f"{source}: unknown section(s) {unknown}; allowed are {sorted(allowed)}")
    pair_data = data.get("pair", {})
    if not isinstance(pair_data, dict):
        raise ValueError(f"{source} [pair] must be a table with [pair.pinion] and [pair.gear]")
    bad = sorted(set(pair_data) - {"pinion", "gear"})
    if bad:
        raise ValueError(f"{source} [pair]: unknown key(s) {bad}; allowed are ['gear', 'pinion']")
    pinion = _build(Gear, pair_data.get("pinion", {}), "pair.pinion", paper_gear("pinion"), source)
    gear = _build(Gear, pair_data.get("gear", {}), "pair.gear", paper_gear("gear"), source)
    try:  # (the two gears against each other: module, hand)
        kwargs: dict[str, Any] = {"pair": GearPair(pinion=pinion, gear=gear)}
    except ValueError as exc:
        raise ValueError(f"{source} [pair]: {exc}") from exc
    for name, cls in _SECTIONS.items():
        if name in data:
            if name == "crack":
                kwargs[name] = _build(cls, data[name], name, source=source)
            else:
                kwargs[name] = _build(cls, data[name], name, cls(), source)
    try:
        return Scenario(**kwargs)
    except ParameterError as exc:  # a check across sections (the cracked tooth against the pair)
        if exc.owner == "Crack" and exc.name in data.get("crack", {}):
            raise ValueError(f"{source} [crack].{exc.name}{exc.detail}") from exc
        raise ValueError(f"{source}: {exc}") from exc
    except ValueError as exc:
        raise ValueError(f"{source}: {exc}") from exc


def load_config(path: str | os.PathLike[str]) -> Scenario:
    """Read a TOML (``.toml``) or JSON (``.json``) config file into a :class:`Scenario`."""
    p = Path(path)
    if not p.is_file():
        what = "is a directory" if p.is_dir() else "does not exist"
        raise ValueError(f"config file {str(p)!r} {what}")
    suffix = p.suffix.lower()
    try:
        if suffix == ".toml":
            data = tomllib.loads(p.read_text(encoding="utf-8"))
        elif suffix == ".json":
            data = json.loads(p.read_text(encoding="utf-8"))
        else:
            raise ValueError(
                f"config file {str(p)!r}: unknown format {suffix!r}; use .toml or .json"
            )
    except (tomllib.TOMLDecodeError, json.JSONDecodeError, UnicodeDecodeError) as exc:
        raise ValueError(
            f"config file {str(p)!r} is not valid {suffix[1:].upper()}: {exc}"
        ) from exc
    return scenario_from_dict(data, source=f"config file {str(p)!r}")


def dump_config(scenario: Scenario, path: str | os.PathLike[str]) -> None:
    """Write ``scenario`` to a TOML or JSON file (by extension), atomically."""
    p = Path(path)
    data = scenario_to_dict(scenario)
    suffix = p.suffix.lower()
    if suffix == ".toml":
        text = tomli_w.dumps(data)
    elif suffix == ".json":
        text = json.dumps(data, indent=2) + "\n"
    else:
        raise ValueError(f"config file {str(p)!r}: unknown format {suffix!r}; use .toml or .json")
    atomic_write_text(p, text)
