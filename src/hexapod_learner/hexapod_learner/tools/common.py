"""Helpers every learner tool shares: JSON output, ``--set`` and ``--seeds`` parsing, numbers.

The tools import these from here rather than from each other, so that each tool's module
holds only its own work.
"""

from __future__ import annotations

import argparse
import json
import math
from pathlib import Path
from typing import Any, Sequence

from hexapod_msgs_py.arguments import seed_list


def json_ready(value: Any) -> Any:
    """Return a JSON-friendly copy: NaN and infinities as None, tuples as lists."""
    if isinstance(value, float):
        return value if math.isfinite(value) else None
    if isinstance(value, dict):
        return {str(k): json_ready(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [json_ready(v) for v in value]
    return value


def write_json(path: Path | str, document: Any) -> None:
    """Write a JSON document atomically (NaN as null), one-space indented."""
    from hexapod_terrain.files import write_text_atomic

    write_text_atomic(path, json.dumps(json_ready(document), indent=1) + '\n')


def parse_overrides(items: Sequence[str]) -> dict[str, object]:
    """Parse ``--set section.name=value`` items (values as YAML scalars)."""
    import yaml

    values: dict[str, object] = {}
    for item in items:
        key, equals, text = item.partition('=')
        if not equals or not key.strip():
            raise ValueError(f'--set: expected section.name=value, got {item!r}')
        values[key.strip()] = yaml.safe_load(text)
    return values


def parse_seeds(text: str | None) -> list[int | None]:
    """Parse ``--seeds`` such as ``'3'``, ``'100-109'`` or ``'1,4,7'`` (ValueError if bad)."""
    if not text:
        return [None]
    try:
        return list(seed_list(text))
    except argparse.ArgumentTypeError as error:
        raise ValueError(f'--seeds: {error}') from None


def split_names(text: str) -> list[str]:
    """Split a comma-separated option into its non-empty, stripped names."""
    return [item.strip() for item in text.split(',') if item.strip()]


def number(value: Any, digits: int = 3) -> str:
    """Format a number for a table ('-' for None or a non-finite float)."""
    if value is None or (isinstance(value, float) and not math.isfinite(value)):
        return '-'
    return f'{value:.{digits}f}' if isinstance(value, float) else str(value)
