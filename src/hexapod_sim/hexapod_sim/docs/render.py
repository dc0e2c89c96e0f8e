"""A figure file as markdown: its own renderer when it names one, else the generic renderer."""

from __future__ import annotations

import importlib
import math
from typing import Any, Callable

from .figures import FigureError

#: Keys of the contract that are not figures.
META_KEYS = ('measured', 'renderer')


def resolve_renderer(spec: str, where: str) -> Callable[[dict], str]:
    """Import ``package.module:function``; raise :class:`FigureError` with one line."""
    module_name, _, function_name = spec.partition(':')
    try:
        module = importlib.import_module(module_name)
    except ImportError as error:
        raise FigureError(f'{where}: renderer {spec!r}: cannot import {module_name}: '
                          f'{error}') from None
    function = getattr(module, function_name, None)
    if not callable(function):
        raise FigureError(f'{where}: renderer {spec!r}: {module_name} has no function '
                          f'{function_name!r}')
    return function


def format_value(value: Any) -> str:
    """Format one figure for a table cell: floats to four significant places, lists joined."""
    if isinstance(value, bool) or value is None:
        return {True: 'yes', False: 'no', None: '-'}[value]
    if isinstance(value, float):
        if not math.isfinite(value):
            return str(value)
        return f'{value:,.4g}' if abs(value) >= 1e-3 or value == 0 else f'{value:.3g}'
    if isinstance(value, int):
        return f'{value:,}'
    if isinstance(value, (list, tuple)):
        return ', '.join(format_value(item) for item in value)
    if isinstance(value, dict):
        return ', '.join(f'{key} {format_value(item)}' for key, item in value.items())
    return str(value).replace('|', '\\|').replace('\n', ' ')


def table(rows: list[dict[str, Any]]) -> str:
    """Return markdown rows of a list of objects, the columns in order of first appearance."""
    columns: list[str] = []
    for row in rows:
        columns.extend(key for key in row if key not in columns)
    lines = ['| ' + ' | '.join(columns) + ' |', '|' + ' --- |' * len(columns)]
    lines += ['| ' + ' | '.join(format_value(row.get(key)) for key in columns) + ' |'
              for row in rows]
    return '\n'.join(lines)


def generic(data: dict[str, Any]) -> str:
    """Render any figure file: lists of objects as tables, everything else as key/value rows."""
    parts: list[str] = []
    scalars: list[dict[str, Any]] = []
    for key, value in data.items():
        if key in META_KEYS:
            continue
        if isinstance(value, list) and value and all(isinstance(row, dict) for row in value):
            parts.append(f'**{key}**\n\n{table(value)}')
        else:
            scalars.append({'figure': key, 'value': value})
    if scalars:
        parts.insert(0, table(scalars))
    return '\n\n'.join(parts) if parts else '(no figures)'


def measured_line(stamp: dict[str, str]) -> str:
    """Return the line under each block: when, on what machine and by what command."""
    return (f'<sub>Measured {stamp["date"]} on {stamp["machine"]} by '
            f'`{stamp["command"]}`.</sub>')


def render_block_body(data: dict[str, Any], where: str, view: str = '') -> str:
    """Return a block's whole body: the rendered figures and the measured line.

    ``view`` names another function of the renderer's module (a block's ``view=``).
    """
    spec = data.get('renderer')
    if view:
        if not spec:
            raise FigureError(f'{where}: view={view}: the file names no renderer module')
        spec = f'{spec.partition(":")[0]}:{view}'
    render = resolve_renderer(spec, where) if spec else generic
    try:
        text = render(data)
    except Exception as error:  # a renderer's bug must name the file, not crash the tool
        raise FigureError(f'{where}: renderer {spec or "generic"} failed: '
                          f'{type(error).__name__}: {error}') from None
    if not isinstance(text, str):
        raise FigureError(f'{where}: renderer {spec} returned {type(text).__name__}, not str')
    return f'{text.strip()}\n\n{measured_line(data["measured"])}\n'
