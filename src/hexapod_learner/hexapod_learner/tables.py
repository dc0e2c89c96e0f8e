"""Sparse learning tables (T-map counts, Q-values) and their versioned, atomic file format.

Tables are dictionaries keyed by the 12-D state key of :meth:`WalkingModel.key` and then by
action index, so memory grows with the stances actually visited, never with the size of the
13-D space of the source (12 state dimensions plus the action).

File format, version 1 (UTF-8 text, four lines)::

    HEXAPOD-LEARNER-TABLES 1
    {"format_version": 1, "discretisation": {"p_levels": 4, "r_levels": 5},
     "actions": [1, 2, ...], "tables": {"q": {"kind": "q", "entries": 2, "q_init": 0.0}},
     "meta": {...}}
    {"q": [[key, action, value, count], ...], "tmap": [[key, action, count], ...]}
    END sha256=<hex digest of the first three lines> bytes=<their length>

(the header is one line in the file).  The discretisation and the action set are those of
the model the table was learnt on: a table from another geometry or discretisation means
nothing for this one and is refused.  A file is written to a temporary file in the same
folder, flushed to disk and renamed over the old one, so a crash leaves either the old or
the new file, never half of one; a truncated, corrupted, foreign or other-version file is
refused with an error naming it, and nothing that was loaded before is changed.
"""

from __future__ import annotations

from dataclasses import dataclass, field
import hashlib
from itertools import repeat
import json
import os
from pathlib import Path
import sys
from typing import Any, Iterable, Iterator, Mapping, Sequence

from hexapod_planner.model import Discretisation
from hexapod_terrain.files import atomic_write

MAGIC = 'HEXAPOD-LEARNER-TABLES'
FORMAT_VERSION = 1


class TableError(ValueError):
    """A table file that cannot be used; the message names the file and the problem."""


class TableFormatError(TableError):
    """Not a table file of ours, or a truncated or corrupted one."""


class TableVersionError(TableError):
    """A table file of another format version."""


class TableMismatchError(TableError):
    """A table learnt with another discretisation or action set than the current model's."""


def _deep_size(obj: Any, seen: set[int] | None = None) -> int:
    """Return the bytes held by ``obj`` and everything in it (dicts, lists, numbers)."""
    seen = set() if seen is None else seen
    if id(obj) in seen:
        return 0
    seen.add(id(obj))
    size = sys.getsizeof(obj)
    if isinstance(obj, dict):
        size += sum(_deep_size(k, seen) + _deep_size(v, seen) for k, v in obj.items())
    elif isinstance(obj, (list, tuple, set)):
        size += sum(_deep_size(item, seen) for item in obj)
    return size


class CountTable:
    """The T-map ``T(p, r, t)``: how often each action was stored for each state key."""

    kind = 'counts'

    def __init__(self) -> None:
        """Start empty."""
        self.counts: dict[int, dict[int, int]] = {}
        # The most counted action of each key, kept up to date so a hit is one look-up.
        self._best: dict[int, int] = {}

    def add(self, key: int, action: int, amount: int = 1) -> None:
        """Add ``amount`` to ``T(key, action)`` (Alg. 1's ``T(p, r, t) += 1``)."""
        row = self.counts.setdefault(key, {})
        row[action] = row.get(action, 0) + amount
        best = self._best.get(key)
        if best is None or (row[action], -action) > (row[best], -best):
            self._best[key] = action

    def best(self, key: int) -> int | None:
        """Return the most counted action of a key (ties: lower index), None if unknown."""
        return self._best.get(key)

    def count(self, key: int, action: int) -> int:
        """Return ``T(key, action)``."""
        return self.counts.get(key, {}).get(action, 0)

    def __len__(self) -> int:
        """Return the number of (key, action) entries."""
        return sum(len(row) for row in self.counts.values())

    @property
    def states(self) -> int:
        """Number of state keys with an entry."""
        return len(self.counts)

    def rows(self) -> Iterator[list]:
        """Yield ``[key, action, count]`` for every entry, sorted."""
        for key in sorted(self.counts):
            for action in sorted(self.counts[key]):
                yield [key, action, self.counts[key][action]]

    def header(self) -> dict[str, Any]:
        """Return the per-table header fields of the file format."""
        return {'kind': self.kind, 'entries': len(self)}

    @classmethod
    def from_rows(cls, rows: Iterable[Sequence], header: Mapping[str, Any]) -> 'CountTable':
        """Build a table from :meth:`rows` output."""
        table = cls()
        for key, action, count in rows:
            if not (isinstance(count, int) and count > 0):
                raise ValueError(f'count of ({key}, {action}) must be a positive integer')
            table.add(int(key), int(action), count)
        return table

    def memory_bytes(self) -> int:
        """Return the bytes the table's dictionaries hold (Python objects included)."""
        return _deep_size(self.counts) + _deep_size(self._best)


class QTable:
    """The Q-table ``Q(p, r, t)`` with the update count ``n(p, r, t)`` of every entry."""

    kind = 'q'

    def __init__(self, *, q_init: float = 0.0) -> None:
        """Start empty; an entry never updated reads as ``q_init``."""
        self.q_init = float(q_init)
        self.values: dict[int, dict[int, float]] = {}
        self.counts: dict[int, dict[int, int]] = {}
        # The sum of each key's counts, kept up to date (the learners' exploration clocks).
        self._visits: dict[int, int] = {}

    def value(self, key: int, action: int) -> float:
        """Return ``Q(key, action)``."""
        row = self.values.get(key)
        if row is None:
            return self.q_init
        return row.get(action, self.q_init)

    def count(self, key: int, action: int) -> int:
        """Return ``n(key, action)``, how often the entry was updated."""
        row = self.counts.get(key)
        return 0 if row is None else row.get(action, 0)

    def visits(self, key: int) -> int:
        """Return the number of updates of every action of a key."""
        return self._visits.get(key, 0)

    def best_value(self, key: int, actions: Iterable[int]) -> float:
        """Return ``max_t Q(key, t)`` over ``actions`` (``q_init`` for an empty set)."""
        row = self.values.get(key)
        if row is None:
            return self.q_init
        # map over row.get runs in C: the learners ask this for every update they make.
        return max(map(row.get, actions, repeat(self.q_init)), default=self.q_init)

    def set_entry(self, key: int, action: int, value: float, count: int) -> None:
        """Set an entry and its update count."""
        self.values.setdefault(key, {})[action] = float(value)
        counts = self.counts.setdefault(key, {})
        self._visits[key] = self._visits.get(key, 0) - counts.get(action, 0) + int(count)
        counts[action] = int(count)

    def update(self, key: int, action: int, target: float, alpha: float, *,
               initial: float | None = None) -> float:
        """Move ``Q(key, action)`` by ``alpha`` towards ``target``, count it; return the value.

        ``initial`` is the value of the entry if it was never updated (default ``q_init``).
        """
        values = self.values.get(key)
        if values is None:
            values = self.values[key] = {}
            self.counts[key] = {}
        old = values.get(action, self.q_init if initial is None else initial)
        new = values[action] = old + alpha * (target - old)
        counts = self.counts[key]
        counts[action] = counts.get(action, 0) + 1
        visits = self._visits
        visits[key] = visits.get(key, 0) + 1
        return new

    def __len__(self) -> int:
        """Return the number of (key, action) entries."""
        return sum(len(row) for row in self.values.values())

    @property
    def states(self) -> int:
        """Number of state keys with an entry."""
        return len(self.values)

    def rows(self) -> Iterator[list]:
        """Yield ``[key, action, value, count]`` for every entry, sorted."""
        for key in sorted(self.values):
            for action in sorted(self.values[key]):
                yield [key, action, self.values[key][action], self.counts[key][action]]

    def header(self) -> dict[str, Any]:
        """Return the per-table header fields of the file format."""
        return {'kind': self.kind, 'entries': len(self), 'q_init': self.q_init}

    @classmethod
    def from_rows(cls, rows: Iterable[Sequence], header: Mapping[str, Any]) -> 'QTable':
        """Build a table from :meth:`rows` output."""
        table = cls(q_init=float(header.get('q_init', 0.0)))
        for key, action, value, count in rows:
            if not (isinstance(value, (int, float)) and isinstance(count, int) and count >= 0):
                raise ValueError(f'entry ({key}, {action}) must have a number and a count')
            table.set_entry(int(key), int(action), float(value), count)
        return table

    def memory_bytes(self) -> int:
        """Return the bytes the table's dictionaries hold (Python objects included)."""
        return _deep_size(self.values) + _deep_size(self.counts)


Table = CountTable | QTable
TABLE_KINDS: dict[str, type] = {CountTable.kind: CountTable, QTable.kind: QTable}


@dataclass
class TableFile:
    """What a table file holds."""

    #: The tables by name (e.g. ``'tmap'``, ``'q'``).
    tables: dict[str, Table]
    #: The discretisation the tables were learnt with.
    discretisation: Discretisation
    #: The action set (stable actions of the geometry) the tables were learnt with.
    actions: tuple[int, ...]
    #: Free-form facts stored with the tables (method, configuration, passes, ...).
    meta: dict[str, Any] = field(default_factory=dict)


def bytes_per_entry(table: Table) -> float:
    """Return the memory of a table divided by its number of entries (0 when empty)."""
    entries = len(table)
    return table.memory_bytes() / entries if entries else 0.0


def encode_tables(tables: Mapping[str, Table], *, discretisation: Discretisation,
                  actions: Sequence[int], meta: Mapping[str, Any] | None = None) -> bytes:
    """Return the file contents of version 1 for some tables."""
    header = {
        'format_version': FORMAT_VERSION,
        'discretisation': {'p_levels': discretisation.p_levels,
                           'r_levels': discretisation.r_levels},
        'actions': [int(a) for a in actions],
        'tables': {name: table.header() for name, table in tables.items()},
        'meta': dict(meta or {}),
    }
    body = {name: list(table.rows()) for name, table in tables.items()}
    text = (f'{MAGIC} {FORMAT_VERSION}\n' + json.dumps(header, sort_keys=True) + '\n'
            + json.dumps(body, separators=(',', ':')) + '\n').encode()
    digest = hashlib.sha256(text).hexdigest()
    return text + f'END sha256={digest} bytes={len(text)}\n'.encode()


def save_tables(path: str | Path, tables: Mapping[str, Table], *,
                discretisation: Discretisation, actions: Sequence[int],
                meta: Mapping[str, Any] | None = None) -> Path:
    """Write tables atomically (temporary file in the same folder, fsync, rename); return path."""
    path = Path(path)
    data = encode_tables(tables, discretisation=discretisation, actions=actions, meta=meta)
    folder = path.parent if str(path.parent) else Path('.')
    folder.mkdir(parents=True, exist_ok=True)
    atomic_write(folder / path.name, lambda stream: stream.write(data), mode=None)
    try:
        directory = os.open(folder, os.O_RDONLY)
    except OSError:  # pragma: no cover - some file systems cannot open folders
        return path
    try:
        os.fsync(directory)
    except OSError:  # pragma: no cover
        pass
    finally:
        os.close(directory)
    return path


def decode_tables(data: bytes, *, source: str = '<bytes>') -> TableFile:
    """Parse file contents; raise a :class:`TableError` naming ``source`` when they are bad."""
    first, _, rest = data.partition(b'\n')
    words = first.decode('utf-8', 'replace').split()
    if len(words) != 2 or words[0] != MAGIC:
        # The file's own text is not quoted: a path set over ROS may name any file.
        raise TableFormatError(f'{source}: not a hexapod_learner table file (its first line '
                               f'is not {MAGIC!r} and a version)')
    if words[1] != str(FORMAT_VERSION):
        raise TableVersionError(f'{source}: table format version {words[1]!r}, this '
                                f'hexapod_learner reads version {FORMAT_VERSION} only')
    lines = data.split(b'\n')
    if len(lines) != 5 or lines[4] != b'' or not lines[3].startswith(b'END '):
        raise TableFormatError(f'{source}: truncated or corrupted table file (no END line)')
    text = b'\n'.join(lines[:3]) + b'\n'
    expected = f'END sha256={hashlib.sha256(text).hexdigest()} bytes={len(text)}'.encode()
    if lines[3] != expected:
        raise TableFormatError(f'{source}: truncated or corrupted table file '
                               '(checksum does not match)')
    try:
        header = json.loads(lines[1])
        body = json.loads(lines[2])
        if header.get('format_version') != FORMAT_VERSION:
            raise TableVersionError(f'{source}: header format_version '
                                    f'{header.get("format_version")!r}, expected '
                                    f'{FORMAT_VERSION}')
        levels = header['discretisation']
        discretisation = Discretisation(int(levels['p_levels']), int(levels['r_levels']))
        actions = tuple(int(a) for a in header['actions'])
        tables: dict[str, Table] = {}
        for name, info in header['tables'].items():
            kind = TABLE_KINDS.get(info.get('kind'))
            if kind is None:
                raise TableFormatError(f'{source}: table {name!r} has unknown kind '
                                       f'{info.get("kind")!r}')
            table = kind.from_rows(body[name], info)
            if len(table) != info.get('entries'):
                raise TableFormatError(f'{source}: table {name!r} has {len(table)} entries, '
                                       f'the header says {info.get("entries")}')
            tables[name] = table
    except TableError:
        raise
    except (KeyError, TypeError, ValueError, AttributeError) as error:
        raise TableFormatError(f'{source}: malformed table file ({error})') from None
    return TableFile(tables, discretisation, actions, dict(header.get('meta', {})))


def load_tables(path: str | Path, *, discretisation: Discretisation | None = None,
                actions: Sequence[int] | None = None) -> TableFile:
    """Read a table file; refuse it if it is bad or was learnt for another model.

    ``discretisation`` and ``actions``, when given, must equal the file's
    (:class:`TableMismatchError` otherwise).
    """
    path = Path(path)
    try:
        data = path.read_bytes()
    except OSError as error:
        raise TableError(f'{path}: cannot read table file: {error.strerror or error}') from None
    loaded = decode_tables(data, source=str(path))
    if discretisation is not None and loaded.discretisation != discretisation:
        raise TableMismatchError(
            f'{path}: learnt with {loaded.discretisation.p_levels} p levels and '
            f'{loaded.discretisation.r_levels} r levels, the model uses '
            f'{discretisation.p_levels} and {discretisation.r_levels}')
    if actions is not None and tuple(actions) != loaded.actions:
        raise TableMismatchError(
            f'{path}: learnt for the action set {list(loaded.actions)}, the model has '
            f'{list(actions)} (another geometry?)')
    return loaded


def check_table_file(path: str | Path, *, discretisation: Discretisation | None = None,
                     actions: Sequence[int] | None = None) -> None:
    """Refuse a table path that must not be saved to: a folder, or a file that is not our table.

    A path that does not exist yet is fine (the first save creates it); an existing file must
    load as a table (of ``discretisation`` and ``actions`` when given), so that a save never
    writes over a file of something else, or over a table that could not be read.
    """
    path = Path(path)
    if path.is_dir():
        raise TableError(f'{path}: is a folder, expected a table file')
    if not path.exists():
        return
    if not path.is_file():
        raise TableError(f'{path}: not a regular file, expected a table file')
    try:
        load_tables(path, discretisation=discretisation, actions=actions)
    except TableError as error:
        raise type(error)(f'{error}; it is not written over') from None
