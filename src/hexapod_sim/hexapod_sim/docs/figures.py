"""The figure files' contract: JSON under docs/figures/ with who measured it, when and how.

A figure file is a JSON object with a top-level ``"measured": {"date", "machine",
"command"}`` (ISO date-time, a short description of the machine, the exact command line
that wrote it) and optionally ``"renderer": "package.module:function"``, a function
``(data: dict) -> str`` that renders the figures as markdown.
"""

from __future__ import annotations

from datetime import datetime, timezone
import json
from pathlib import Path
import shlex
import sys
from typing import Any

from hexapod_terrain.files import atomic_write, machine_description

MEASURED_KEYS = ('date', 'machine', 'command')


class FigureError(ValueError):
    """A figure file that is missing, unreadable or breaks the contract."""


def measured(command: str | list[str] | None = None) -> dict[str, str]:
    """Return the ``measured`` entry for a figure file written now by ``command``."""
    if command is None:
        command = [Path(sys.argv[0]).name, *sys.argv[1:]]
    if not isinstance(command, str):
        command = shlex.join(command)
    return {'date': datetime.now(timezone.utc).isoformat(timespec='seconds'),
            'machine': machine_description(), 'command': command}


def write_figures(path: str | Path, data: dict[str, Any], *,
                  command: str | list[str] | None = None,
                  renderer: str | None = None) -> Path:
    """Write ``data`` as a figure file (atomically), adding ``measured`` and ``renderer``."""
    out = dict(data)
    out.setdefault('measured', measured(command))
    if renderer is not None:
        out['renderer'] = renderer
    check_contract(out, str(path))
    text = json.dumps(out, indent=2, sort_keys=False) + '\n'
    return atomic_write(path, lambda stream: stream.write(text.encode()))


def check_contract(data: Any, where: str) -> None:
    """Raise :class:`FigureError` unless ``data`` keeps the figure file contract."""
    if not isinstance(data, dict):
        raise FigureError(f'{where}: a figure file must hold a JSON object')
    stamp = data.get('measured')
    if not isinstance(stamp, dict) or any(
            not isinstance(stamp.get(key), str) or not stamp.get(key) for key in MEASURED_KEYS):
        raise FigureError(f'{where}: "measured" must be an object with the strings '
                          f'{", ".join(MEASURED_KEYS)}')
    renderer = data.get('renderer')
    if renderer is not None and (not isinstance(renderer, str) or ':' not in renderer):
        raise FigureError(f'{where}: "renderer" must be "package.module:function"')


def load_figures(path: str | Path) -> dict[str, Any]:
    """Read a figure file; raise :class:`FigureError` with one line if it cannot be used."""
    path = Path(path)
    try:
        data = json.loads(path.read_text())
    except FileNotFoundError:
        raise FigureError(f'{path}: figure file missing') from None
    except (OSError, UnicodeDecodeError) as error:
        raise FigureError(f'{path}: cannot read: {error}') from None
    except json.JSONDecodeError as error:
        raise FigureError(f'{path}: not JSON: {error.msg} at line {error.lineno}') from None
    check_contract(data, str(path))
    return data
