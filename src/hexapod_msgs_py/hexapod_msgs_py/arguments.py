"""Argument types shared by the command-line tools: one clear line for a bad value.

Each function is an ``argparse`` ``type=``: it returns the parsed value or raises
``argparse.ArgumentTypeError`` with the reason, which argparse prints as
``PROG: error: argument --NAME: REASON`` with exit status 2, before any work starts.

>>> positive_int('3')
3
>>> finite_float('nan')
Traceback (most recent call last):
    ...
argparse.ArgumentTypeError: expected a finite number, got 'nan'
"""

from __future__ import annotations

import argparse
import math
import os
from pathlib import Path
import re

#: The most seeds one argument may name (a range beyond it is a typo, not a sweep).
MAX_SEEDS: int = 100_000
#: The largest seed: the terrain node's ``seed`` parameter and numpy's generators take it.
MAX_SEED: int = 2**31 - 1
#: The largest step budget the sim node's ``max_steps`` parameter accepts.
MAX_STEPS: int = 1_000_000

_TOPIC = re.compile(r'^/?[A-Za-z_][A-Za-z0-9_]*(/[A-Za-z_][A-Za-z0-9_]*)*$')
_SPEC_ITEM = re.compile(r'^[A-Za-z_][A-Za-z0-9_]*=[^=,\s]+$')


def _integer(text: str) -> int:
    try:
        return int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f'expected an integer, got {text!r}') from None


def _number(text: str) -> float:
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f'expected a number, got {text!r}') from None
    if not math.isfinite(value):
        raise argparse.ArgumentTypeError(f'expected a finite number, got {text!r}')
    return value


def positive_int(text: str) -> int:
    """Parse an integer >= 1 (a step budget, a horizon, a count of passes)."""
    value = _integer(text)
    if value < 1:
        raise argparse.ArgumentTypeError(f'expected an integer >= 1, got {text!r}')
    return value


def step_budget(text: str) -> int:
    """Parse a step budget: an integer in 1..:data:`MAX_STEPS` (the sim node's range)."""
    value = positive_int(text)
    if value > MAX_STEPS:
        raise argparse.ArgumentTypeError(f'expected at most {MAX_STEPS:,} steps, got {text!r}')
    return value


def seed(text: str) -> int:
    """Parse one seed: an integer in 0..:data:`MAX_SEED`."""
    value = _integer(text)
    if not 0 <= value <= MAX_SEED:
        raise argparse.ArgumentTypeError(f'expected a seed in 0..{MAX_SEED}, got {text!r}')
    return value


def non_negative_int(text: str) -> int:
    """Parse an integer >= 0 (0 usually means 'none')."""
    value = _integer(text)
    if value < 0:
        raise argparse.ArgumentTypeError(f'expected an integer >= 0, got {text!r}')
    return value


def finite_float(text: str) -> float:
    """Parse a finite number (no NaN, no infinity)."""
    return _number(text)


def positive_float(text: str) -> float:
    """Parse a finite number > 0 (a time limit)."""
    value = _number(text)
    if value <= 0:
        raise argparse.ArgumentTypeError(f'expected a number > 0, got {text!r}')
    return value


def non_negative_float(text: str) -> float:
    """Parse a finite number >= 0."""
    value = _number(text)
    if value < 0:
        raise argparse.ArgumentTypeError(f'expected a number >= 0, got {text!r}')
    return value


def seed_list(text: str) -> list[int]:
    """Parse seeds: ``'3'``, ``'100-109'`` or ``'1,4,7-9'`` (each >= 0, ranges low to high)."""
    seeds: list[int] = []
    for part in text.split(','):
        low, dash, high = part.strip().partition('-')
        try:
            first = int(low)
            last = int(high) if dash else first
        except ValueError:
            raise argparse.ArgumentTypeError(
                f'expected N, A-B or a comma list of them, got {text!r}') from None
        if first < 0:
            raise argparse.ArgumentTypeError(f'seeds must be >= 0, got {part.strip()!r}')
        if last < first:
            raise argparse.ArgumentTypeError(
                f'the range {part.strip()!r} is empty (write it low-high)')
        if last > MAX_SEED:
            raise argparse.ArgumentTypeError(f'seeds must be <= {MAX_SEED}, got {part.strip()!r}')
        if len(seeds) + last - first + 1 > MAX_SEEDS:
            raise argparse.ArgumentTypeError(
                f'{text!r} names more than {MAX_SEEDS:,} seeds; give a smaller range')
        seeds.extend(range(first, last + 1))
    return seeds


def pose(text: str) -> str:
    """Check a pose ``'X,Y,YAW'`` (metres, radians; three finite numbers) and return it.

    The text is returned unchanged, for the tools that hand it on (``Pose2D.parse``).
    """
    parts = text.split(',')
    if len(parts) != 3:
        raise argparse.ArgumentTypeError(f'expected X,Y,YAW (three numbers), got {text!r}')
    for part in parts:
        try:
            value = float(part)
        except ValueError:
            raise argparse.ArgumentTypeError(f'expected X,Y,YAW (three numbers), got {text!r}'
                                             ) from None
        if not math.isfinite(value):
            raise argparse.ArgumentTypeError(f'expected finite X,Y,YAW, got {text!r}')
    return text


def topic_name(text: str) -> str:
    """Parse a ROS topic name (``/hexapod/leg_state``; relative names get a leading ``/``)."""
    if not _TOPIC.match(text):
        raise argparse.ArgumentTypeError(
            f'{text!r} is not a valid ROS topic name (letters, digits and _ between single '
            "'/', no token starting with a digit, no '/' at the end)")
    return text if text.startswith('/') else '/' + text


def terrain_argument(text: str) -> str:
    """Check the syntax of a terrain argument and return it unchanged.

    A generator spec ``NAME:key=value,key=value`` must have one ``key=value`` between each
    two commas (``minefield:density=2,,,`` is refused); a file path (it contains ``/`` or
    ends in ``.yaml``) and a bare generator name pass, for the terrain loader to check.
    """
    if '/' in text or text.endswith(('.yaml', '.yml')) or ':' not in text:
        return text
    name, _, options = text.partition(':')
    if not name or (options and not all(_SPEC_ITEM.match(item)
                                        for item in options.split(','))):
        raise argparse.ArgumentTypeError(
            f'{text!r}: expected a spec NAME:key=value,key=value (one key=value between '
            'each two commas)')
    return text


def output_file(text: str) -> Path:
    """Parse a file to write: not a folder, in a folder that exists and is writable.

    ``'-'`` (standard output) passes unchanged.
    """
    if text == '-':
        return Path(text)
    reason = output_file_problem(Path(text))
    if reason:
        raise argparse.ArgumentTypeError(reason)
    return Path(text)


def output_file_problem(path: Path, *, create_folder: bool = False) -> str:
    """Return why ``path`` cannot be written as a file, or ''.

    With ``create_folder`` a missing folder is created, only in a folder that exists (as
    the tools that own an output folder do, :func:`output_folder_problem`); otherwise it is
    a problem.
    """
    if path.is_dir():
        return f'{path} is a folder, expected a file name'
    if path.exists() and not path.is_file():
        return f'{path} is not a regular file'
    folder = path.parent if str(path.parent) else Path('.')
    if create_folder:
        problem = output_folder_problem(folder)
        if problem:
            return f'{path}: {problem}'
    if not folder.is_dir():
        return f'{path}: the folder {folder} does not exist'
    if not os.access(folder, os.W_OK | os.X_OK):
        return f'{path}: the folder {folder} is not writable'
    if path.exists() and not os.access(path, os.W_OK):
        return f'{path}: not writable'
    return ''


def output_folder(text: str) -> Path:
    """Parse an output folder: an existing one, or a new one in an existing folder.

    Nothing is created here (the tool creates it when it starts writing).
    """
    reason = output_folder_problem(Path(text), create=False)
    if reason:
        raise argparse.ArgumentTypeError(reason)
    return Path(text)


def output_folder_problem(path: Path, *, create: bool = True) -> str:
    """Return why ``path`` cannot be used as an output folder, or ''; create it if asked.

    Only the folder itself is created, in a folder that exists: a typo in a parent never
    makes a tree of new folders (not at the filesystem root either).
    """
    if path.exists() and not path.is_dir():
        return f'{path} exists and is not a folder'
    parent = path.parent if str(path.parent) else Path('.')
    if not path.exists() and not parent.is_dir():
        return f'{path}: the folder {parent} does not exist (only the last folder is created)'
    if not path.exists() and not os.access(parent, os.W_OK | os.X_OK):
        return f'{path}: cannot create the folder: {parent} is not writable'
    if not create:
        return ''
    try:
        path.mkdir(exist_ok=True)
    except OSError as error:
        return f'{path}: cannot create the folder: {error.strerror or error}'
    if not os.access(path, os.W_OK | os.X_OK):
        return f'{path}: the folder is not writable'
    return ''
