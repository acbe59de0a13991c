"""YAML configs validated on load into typed dataclasses (unknown keys and wrong types rejected)."""

from __future__ import annotations

import dataclasses
import types
import typing
from pathlib import Path
from typing import Any, TypeVar

import yaml

T = TypeVar("T")


def config_dir() -> Path:
    """``configs/`` of the source tree, or the copy packaged inside the wheel."""
    here = Path(__file__).resolve().parent
    for cand in (here.parent / "configs", here / "_configs"):
        if cand.is_dir():
            return cand
    raise FileNotFoundError("coni-gym configs not found (neither ./configs nor coni_gym/_configs)")


def load_yaml(path: str | Path) -> dict[str, Any]:
    path = Path(path)
    if not path.is_absolute() and not path.exists():
        path = config_dir() / path
    with open(path) as f:
        data = yaml.safe_load(f) or {}
    if not isinstance(data, dict):
        raise ValueError(f"{path}: expected a mapping at the top level, got {type(data).__name__}")
    return data


def _check(name: str, value: Any, tp: Any, where: str) -> Any:
    origin = typing.get_origin(tp)
    if tp is Any:
        return value
    if origin in (typing.Union, types.UnionType):
        errors = []
        for arm in typing.get_args(tp):
            try:
                return _check(name, value, arm, where)
            except (TypeError, ValueError) as e:
                errors.append(str(e))
        raise TypeError(f"{where}: {name!r} = {value!r} matches none of {tp}")
    if tp is type(None):
        if value is not None:
            raise TypeError(f"{where}: {name!r} must be null")
        return None
    if tp is float:
        if isinstance(value, bool) or not isinstance(value, int | float):
            raise TypeError(f"{where}: {name!r} must be a number, got {value!r}")
        return float(value)
    if tp is int:
        if isinstance(value, bool) or not isinstance(value, int):
            raise TypeError(f"{where}: {name!r} must be an integer, got {value!r}")
        return value
    if tp in (str, bool):
        if not isinstance(value, tp):
            raise TypeError(f"{where}: {name!r} must be {tp.__name__}, got {value!r}")
        return value
    if origin in (list, tuple):
        if not isinstance(value, list | tuple):
            raise TypeError(f"{where}: {name!r} must be a list, got {value!r}")
        args = typing.get_args(tp)
        if origin is tuple and args and args[-1] is not Ellipsis:
            if len(value) != len(args):
                raise TypeError(f"{where}: {name!r} must have {len(args)} items, got {value!r}")
            return tuple(_check(name, v, a, where) for v, a in zip(value, args, strict=True))
        arm = args[0] if args else Any
        return origin(_check(name, v, arm, where) for v in value)
    if origin is dict:
        if not isinstance(value, dict):
            raise TypeError(f"{where}: {name!r} must be a mapping, got {value!r}")
        _, vt = typing.get_args(tp) or (Any, Any)
        return {k: _check(f"{name}.{k}", v, vt, where) for k, v in value.items()}
    if dataclasses.is_dataclass(tp):
        return from_dict(tp, value, where=f"{where}: {name}")
    return value


def from_dict(cls: type[T], data: dict[str, Any], where: str = "config") -> T:
    """Build dataclass ``cls`` from ``data``, naming any unknown key and the accepted ones."""
    if not isinstance(data, dict):
        raise TypeError(f"{where}: expected a mapping, got {data!r}")
    hints = typing.get_type_hints(cls)
    flds = {f.name: f for f in dataclasses.fields(cls)}
    unknown = sorted(set(data) - set(flds))
    if unknown:
        raise ValueError(f"{where}: unknown key(s) {unknown}; accepted: {sorted(flds)}")
    kwargs = {k: _check(k, v, hints[k], where) for k, v in data.items()}
    obj = cls(**kwargs)
    validate = getattr(obj, "validate", None)
    if callable(validate):
        validate()
    return obj


def load_config(cls: type[T], path: str | Path, overrides: dict[str, Any] | None = None) -> T:
    data = load_yaml(path)
    if overrides:
        data.update(overrides)
    return from_dict(cls, data, where=str(path))
