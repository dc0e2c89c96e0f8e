"""Specs (``NAME:key=value,...``): parse one, generate its terrain, or load a file instead."""

from __future__ import annotations

import math
import os
from pathlib import Path
from typing import Any

from .registry import generator_parameters, GENERATORS
from ..files import default_terrain_path, load_terrain, path_from_url
from ..grid import Pose2D, Terrain


def _convert(text: str, default: Any, where: str) -> Any:
    """Convert a spec value to the type of the parameter's default."""
    if isinstance(default, bool):
        lowered = text.lower()
        if lowered in ('1', 'true', 'yes', 'on'):
            return True
        if lowered in ('0', 'false', 'no', 'off'):
            return False
        raise ValueError(f'{where}: expected true or false, got {text!r}')
    if isinstance(default, str):
        # A range such as 'lo:hi'; the generator checks it.
        return text
    if isinstance(default, int):
        try:
            return int(text)
        except ValueError:
            raise ValueError(f'{where}: expected an integer, got {text!r}') from None
    try:
        value = float(text)
    except ValueError:
        raise ValueError(f'{where}: expected a number, got {text!r}') from None
    if not math.isfinite(value):
        raise ValueError(f'{where}: expected a finite number, got {text!r}')
    return value


def parse_spec(spec: str) -> tuple[str, dict[str, Any]]:
    """Split ``'NAME:key=value,...'`` into the generator name and typed keyword arguments."""
    name, _, rest = str(spec).strip().partition(':')
    name = name.strip().lower()
    if name not in GENERATORS:
        raise ValueError(f'unknown terrain generator {name!r} in {spec!r}; known: '
                         f'{", ".join(GENERATORS)} (or give a terrain .yaml file)')
    defaults = generator_parameters(name)
    params: dict[str, Any] = {}
    items = [part.strip() for part in rest.split(',')] if rest.strip() else []
    if '' in items:
        raise ValueError(f'{spec!r}: an empty item between commas; expected '
                         'NAME:key=value,key=value')
    for item in items:
        key, equals, value = item.partition('=')
        key = key.strip()
        if not equals or not key or not value.strip():
            raise ValueError(f'{spec!r}: expected key=value, got {item!r}')
        if key not in defaults:
            raise ValueError(f'{name}: unknown parameter {key!r}; accepted: '
                             f'{", ".join(defaults)}')
        if key in params:
            raise ValueError(f'{name}: parameter {key!r} given twice in {spec!r}')
        params[key] = _convert(value.strip(), defaults[key], f'{name}: {key}')
    return name, params


def generate(spec: str, *, seed: int | None = None) -> Terrain:
    """Generate the terrain a spec names; ``seed`` applies unless the spec has its own."""
    name, params = parse_spec(spec)
    if seed is not None:
        params.setdefault('seed', seed)
    try:
        return GENERATORS[name](**params)
    except ValueError as error:
        raise ValueError(f'{name}: {error}') from None


def _is_file_argument(text: str) -> bool:
    """Return whether ``--terrain`` names a file rather than a generator spec."""
    return text.lower().endswith(('.yaml', '.yml')) or Path(text).expanduser().is_file()


def load_terrain_arg(file_or_spec: str | os.PathLike, *, start: Pose2D | None = None,
                     goal_x: float | None = None, seed: int | None = None) -> Terrain:
    """Load a terrain file or generate a spec, then apply ``--start`` / ``--goal-x``.

    An empty string is the shipped default course; ``seed`` only affects specs; a
    ``file://`` URL names a terrain file.
    """
    text = path_from_url(os.fspath(file_or_spec).strip())
    if not text:
        terrain = load_terrain(default_terrain_path())
    elif _is_file_argument(text):
        terrain = load_terrain(Path(text).expanduser())
    else:
        terrain = generate(text, seed=seed)
    return terrain.with_overrides(start=start, goal_x=goal_x)
