"""One sweep runner for the tools: independent units in-process or as Ray tasks, resumable.

A *unit* is one independent piece of a sweep (one terrain x policy x mode walk, one audit
batch, one training run) named by a unique key built from its coordinates.  Units never
share state and take their seeds from their own coordinates (:func:`unit_seed`), so a
sweep's results depend neither on the number of workers nor on the order they finish in.

* ``workers=1`` and no address: the units run one after the other in this process, and Ray
  is never imported (debugging, tests, machines without Ray);
* otherwise a local Ray instance with ``workers`` CPUs is started (and stopped) by the
  runner, or, with ``address`` (``--ray-address`` or ``RAY_ADDRESS``), the units run on an
  existing cluster.

Every finished unit is appended to a JSON-lines file as one line, flushed and fsynced, so a
sweep interrupted by Ctrl-C or killed loses nothing that finished; with ``resume`` the units
already in the file are read back and never run again (a half-written last line, from a
kill in the middle of a write, is dropped and its unit run again).  Progress (units done /
total, rate, ETA) goes to stderr.

A tool adopts it in a few lines::

    units = [Unit(f'{family}/{seed}', {'family': family, 'seed': seed}) for ...]
    results = run_sweep(walk_unit, units, options=SweepOptions.from_args(args),
                        path=out / 'units.jsonl')

where ``walk_unit(shared, **unit.args)`` is a module-level function returning a JSON-ready
dict, and ``shared`` (optional, ``run_sweep(..., shared=...)``) is one read-only object every
unit needs (put into Ray's object store once, not once per unit).
"""

from __future__ import annotations

import argparse
import contextlib
from dataclasses import dataclass, field
import hashlib
import json
import os
from pathlib import Path
import sys
import time
from typing import Any, Callable, Iterable, Iterator, Mapping, Sequence, TextIO

#: Keys of a unit's result that hold timings: left out when results are compared.
TIMING_KEYS = ('seconds', 'time_median', 'time_mean', 'time_median_ms', 'time_mean_ms',
               'train_seconds', 'decision_time_mean', 'decision_time_median',
               'decision_time_max')


@dataclass(frozen=True)
class Unit:
    """One independent piece of a sweep: a unique key and the keyword arguments of its run."""

    #: Unique name built from the unit's coordinates, e.g. ``'ditches/source/seed=712'``.
    key: str
    #: Keyword arguments of the unit function (picklable; JSON-ready for the record).
    args: Mapping[str, Any] = field(default_factory=dict)


@dataclass(frozen=True)
class SweepOptions:
    """How a sweep runs: where, with how many workers, resumed or not, with progress or not."""

    #: Worker processes of a local Ray instance; 1 (and no address) runs in-process.
    workers: int = 1
    #: Address of an existing Ray cluster (``'auto'``, ``'HOST:PORT'``); None: local.
    address: str | None = None
    #: Read back the units already in the results file instead of starting it anew.
    resume: bool = False
    #: Progress lines on stderr.
    progress: bool = True

    @property
    def uses_ray(self) -> bool:
        """Whether the sweep runs on Ray (a cluster address, or more than one worker)."""
        return bool(self.address) or self.workers > 1

    @classmethod
    def from_args(cls, args: argparse.Namespace) -> 'SweepOptions':
        """Return the options of :func:`add_sweep_arguments`'s parsed arguments."""
        address = getattr(args, 'ray_address', None) or os.environ.get('RAY_ADDRESS') or None
        return cls(workers=args.workers, address=address, resume=bool(args.resume),
                   progress=not getattr(args, 'quiet', False))


class SweepError(RuntimeError):
    """A unit failed, or the results file cannot be used; the message says which and why."""


def sweep_exit(tool: str, error: BaseException, interrupted: str) -> int:
    """Print why ``tool``'s sweep stopped (``interrupted`` after Ctrl-C); return the exit code.

    1 for a :class:`SweepError`, 130 for a KeyboardInterrupt (the finished units are kept).
    """
    if isinstance(error, KeyboardInterrupt):
        print(f'{tool}: interrupted; {interrupted}', file=sys.stderr)
        return 130
    print(f'{tool}: {error}', file=sys.stderr)
    return 1


def default_workers() -> int:
    """Return the default worker count: one per core this process may use."""
    try:
        return max(len(os.sched_getaffinity(0)), 1)
    except AttributeError:  # pragma: no cover - not on Linux
        return max(os.cpu_count() or 1, 1)


def add_sweep_arguments(parser: argparse.ArgumentParser, *, resume: bool = True) -> None:
    """Add ``--workers``, ``--ray-address`` and (optionally) ``--resume`` to a tool's parser."""
    from hexapod_msgs_py.arguments import positive_int

    parser.add_argument('--workers', type=positive_int, default=default_workers(),
                        help='parallel workers of a local Ray instance (1: in-process, '
                             'without Ray); default one per core')
    parser.add_argument('--ray-address', default=None, metavar='ADDRESS',
                        help='run the units on an existing Ray cluster (default: '
                             '$RAY_ADDRESS, else a local instance)')
    if resume:
        parser.add_argument('--resume', action='store_true',
                            help='keep the units already written by an interrupted run and '
                                 'run only the others')


def unit_seed(*coordinates: Any) -> int:
    """Return a 32-bit seed derived from a unit's coordinates only (stable across runs)."""
    text = json.dumps([str(c) for c in coordinates])
    return int.from_bytes(hashlib.sha256(text.encode('utf-8')).digest()[:4], 'little')


def without_timings(value: Any, keys: Sequence[str] = TIMING_KEYS) -> Any:
    """Return a copy of a result with every timing key removed, at any depth."""
    if isinstance(value, dict):
        return {k: without_timings(v, keys) for k, v in value.items() if k not in keys}
    if isinstance(value, list):
        return [without_timings(v, keys) for v in value]
    return value


def read_results(path: Path) -> dict[str, Any]:
    """Return the results already in a JSON-lines file by key (a torn last line is dropped)."""
    found: dict[str, Any] = {}
    if not path.exists():
        return found
    lines = path.read_bytes().split(b'\n')
    for number, line in enumerate(lines, 1):
        if not line.strip():
            continue
        try:
            record = json.loads(line)
            found[str(record['key'])] = record['result']
        except (ValueError, KeyError, TypeError):
            if number >= len(lines) - 1:
                # A kill in the middle of the last write: that unit simply runs again.
                break
            raise SweepError(f'{path}:{number}: not a sweep record; remove the file or '
                             'start without --resume') from None
    return found


class ResultsFile:
    """The append-only record of finished units: one JSON line each, fsynced at once."""

    def __init__(self, path: Path, *, resume: bool) -> None:
        """Open the file (kept with ``resume``, started anew otherwise)."""
        self.path = Path(path)
        self.path.parent.mkdir(parents=True, exist_ok=True)
        self.done = read_results(self.path) if resume else {}
        if resume and self.path.exists():
            # Cut a torn last line away, so that new records start on a line of their own.
            self._rewrite_clean()
        self._stream = open(self.path, 'a' if resume else 'w', encoding='utf-8')

    def _rewrite_clean(self) -> None:
        """Rewrite the file with only its whole records (atomically)."""
        from hexapod_terrain.files import write_text_atomic

        text = ''.join(json.dumps({'key': k, 'result': v}) + '\n' for k, v in self.done.items())
        write_text_atomic(self.path, text)

    def append(self, key: str, result: Any) -> None:
        """Record one finished unit durably."""
        self._stream.write(json.dumps({'key': key, 'result': result}) + '\n')
        self._stream.flush()
        os.fsync(self._stream.fileno())
        self.done[key] = result

    def close(self) -> None:
        """Close the file."""
        self._stream.close()


class MemoryRecord:
    """The record of a sweep that keeps nothing on disk (no resume)."""

    def __init__(self) -> None:
        """Start empty."""
        self.done: dict[str, Any] = {}

    def append(self, key: str, result: Any) -> None:
        """Keep one finished unit."""
        self.done[key] = result

    def close(self) -> None:
        """Do nothing."""


class Progress:
    """``label 12/40 units, 0.8 units/s, ETA 35 s: last-key`` lines on stderr."""

    def __init__(self, total: int, *, label: str, already: int = 0, enabled: bool = True,
                 stream: TextIO | None = None) -> None:
        """Prepare for ``total`` units of which ``already`` were done before this run."""
        self.total = total
        self.label = label
        self.done = already
        self.already = already
        self.enabled = enabled
        self.stream = stream or sys.stderr
        self.begin = time.monotonic()
        if enabled and already:
            self.stream.write(f'{label}: {already}/{total} units already done (resumed)\n')

    def finished(self, key: str) -> None:
        """Count one more finished unit and show the line."""
        self.done += 1
        if not self.enabled:
            return
        elapsed = time.monotonic() - self.begin
        rate = (self.done - self.already) / elapsed if elapsed > 0 else 0.0
        left = self.total - self.done
        eta = f'{left / rate:.0f} s' if rate > 0 else '?'
        self.stream.write(f'{self.label} {self.done}/{self.total} units, {rate:.2f} units/s, '
                          f'ETA {eta}: {key}\n')
        self.stream.flush()


def _call(function: Callable[..., Any], shared: Any, args: Mapping[str, Any]) -> Any:
    """Run one unit (the same call in-process and in a Ray worker)."""
    if shared is None:
        return function(**args)
    return function(shared, **args)


def run_sweep(function: Callable[..., Any], units: Iterable[Unit], *, path: Path | str | None,
              options: SweepOptions = SweepOptions(), shared: Any = None,
              label: str = 'sweep') -> dict[str, Any]:
    """Run every unit not yet in ``path``; return all results by key, in the units' order.

    ``function`` must be importable by module and name (Ray sends it by reference) and return
    a JSON-ready value.  A failing unit raises :class:`SweepError` naming it; units finished
    before stay written.  With ``path`` None nothing is recorded (and nothing can resume); a
    sweep with a single unit left runs in-process (Ray's start-up would cost more).
    """
    units = list(units)
    keys = [unit.key for unit in units]
    if len(set(keys)) != len(keys):
        raise SweepError(f'{label}: unit keys are not unique')
    record: ResultsFile | MemoryRecord = (ResultsFile(Path(path), resume=options.resume)
                                          if path is not None else MemoryRecord())
    try:
        pending = [unit for unit in units if unit.key not in record.done]
        progress = Progress(len(units), label=label, already=len(units) - len(pending),
                            enabled=options.progress)
        if len(pending) > 1 and options.uses_ray:
            _run_on_ray(function, pending, shared, options, record, progress)
        else:
            for unit in pending:
                try:
                    result = _call(function, shared, unit.args)
                except Exception as error:
                    raise SweepError(f'{label}: unit {unit.key} failed: '
                                     f'{type(error).__name__}: {error}') from error
                record.append(unit.key, result)
                progress.finished(unit.key)
        return {key: record.done[key] for key in keys}
    finally:
        record.close()


@contextlib.contextmanager
def ray_session(options: SweepOptions) -> Iterator[None]:
    """Keep one Ray instance (or cluster connection) up across several sweeps, if any."""
    if not options.uses_ray:
        yield
        return
    import ray

    started_here = not ray.is_initialized()
    if started_here:
        _init_ray(options)
    try:
        yield
    finally:
        if started_here:
            ray.shutdown()


def _init_ray(options: SweepOptions) -> None:
    """Connect to the cluster at ``options.address`` or start a local instance."""
    import ray

    try:
        if options.address:
            ray.init(address=options.address, logging_level='WARNING', log_to_driver=False)
        else:
            # 'local': a new instance of our own, even where another cluster runs here.
            ray.init(address='local', num_cpus=options.workers, include_dashboard=False,
                     logging_level='WARNING', log_to_driver=False)
    except Exception as error:  # Ray raises plain Exceptions for a node that never came up
        where = f'the Ray cluster at {options.address}' if options.address else 'local Ray'
        raise SweepError(f'{where} did not start ({error}); --workers 1 runs without '
                         'Ray') from error


def _run_on_ray(function: Callable[..., Any], units: Sequence[Unit], shared: Any,
                options: SweepOptions, record: ResultsFile | MemoryRecord,
                progress: Progress) -> None:
    """Run the units as Ray tasks, recording each as soon as it finishes."""
    import ray

    started_here = not ray.is_initialized()
    if started_here:
        _init_ray(options)
    try:
        remote = ray.remote(num_cpus=1, max_retries=0)(_call)
        shared_ref = ray.put(shared)
        by_ref = {remote.remote(function, shared_ref, unit.args): unit for unit in units}
        try:
            while by_ref:
                ready, _ = ray.wait(list(by_ref), num_returns=1)
                for ref in ready:
                    unit = by_ref.pop(ref)
                    try:
                        result = ray.get(ref)
                    except Exception as error:
                        raise SweepError(f'{progress.label}: unit {unit.key} failed: '
                                         f'{error}') from error
                    record.append(unit.key, result)
                    progress.finished(unit.key)
        finally:
            for ref in by_ref:
                ray.cancel(ref, force=True)
    finally:
        if started_here:
            ray.shutdown()
