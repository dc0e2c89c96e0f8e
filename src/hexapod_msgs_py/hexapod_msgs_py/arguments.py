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
        seeds.extend(range(first, last + 1))
    return seeds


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

    With ``create_folder`` a missing folder is created (as the tools that own an output
    folder do); otherwise it is a problem.
    """
    if path.is_dir():
        return f'{path} is a folder, expected a file name'
    if path.exists() and not path.is_file():
        return f'{path} is not a regular file'
    folder = path.parent if str(path.parent) else Path('.')
    if create_folder:
        try:
            folder.mkdir(parents=True, exist_ok=True)
        except OSError as error:
            return f'{path}: cannot create the folder {folder}: {error.strerror or error}'
    if not folder.is_dir():
        return f'{path}: the folder {folder} does not exist'
    if not os.access(folder, os.W_OK | os.X_OK):
        return f'{path}: the folder {folder} is not writable'
    if path.exists() and not os.access(path, os.W_OK):
        return f'{path}: not writable'
    return ''


def output_folder_problem(path: Path) -> str:
    """Return why ``path`` cannot be used (created if need be) as an output folder, or ''."""
    if path.exists() and not path.is_dir():
        return f'{path} exists and is not a folder'
    try:
        path.mkdir(parents=True, exist_ok=True)
    except OSError as error:
        return f'{path}: cannot create the folder: {error.strerror or error}'
    if not os.access(path, os.W_OK | os.X_OK):
        return f'{path}: the folder is not writable'
    return ''
