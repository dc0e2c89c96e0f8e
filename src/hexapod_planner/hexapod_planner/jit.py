"""The one switch between compiled (numba) hot loops and their pure-Python twins.

``HEXAPOD_JIT=0`` in the environment (or numba missing) selects the pure Python paths
everywhere; otherwise the walking model evaluates stances with the compiled kernel of
:mod:`.stance_kernel`.  Both give the same transitions to the bit (a property test compares
them), so the switch changes speed only.  A model can also choose for itself
(``WalkingModel(..., compiled=False)``).

Compiled functions are cached on disk (``cache=True``) so that only the first process on a
machine pays the compile: in ``NUMBA_CACHE_DIR`` when it is set, else in
``$XDG_CACHE_HOME/hexapod_numba`` (``~/.cache/hexapod_numba``), a place a user can always
write, unlike an installed package's folder.
"""

from __future__ import annotations

import functools
import importlib.util
import os
from pathlib import Path
from typing import Any, Callable, TypeVar

F = TypeVar('F', bound=Callable[..., Any])

#: The environment variable of the switch: '0' (or 'false', 'off', 'no') turns numba off.
ENV = 'HEXAPOD_JIT'


def cache_dir() -> Path:
    """Return where compiled functions are cached (NUMBA_CACHE_DIR, else a user cache dir)."""
    if os.environ.get('NUMBA_CACHE_DIR'):
        return Path(os.environ['NUMBA_CACHE_DIR'])
    base = os.environ.get('XDG_CACHE_HOME') or str(Path.home() / '.cache')
    return Path(base) / 'hexapod_numba'


#: This process's choice where HEXAPOD_JIT is not set (:func:`prefer`); compiled by default.
_preferred = {'compiled': True}


def prefer(compiled: bool) -> None:
    """Choose this process's path where HEXAPOD_JIT is not set; call it before the first model.

    The planner and sim nodes prefer the pure path: they evaluate a stance or two per step,
    where numba's load (seconds of CPU per process, docs/benchmarks.md) buys nothing.
    """
    _preferred['compiled'] = bool(compiled)
    enabled.cache_clear()


def _switched_off() -> bool:
    """Return whether compiled paths are off: HEXAPOD_JIT=0, or unset and :func:`prefer` False."""
    value = os.environ.get(ENV, '').strip().lower()
    if not value:
        return not _preferred['compiled']
    return value in ('0', 'false', 'off', 'no')


@functools.lru_cache(maxsize=1)
def enabled() -> bool:
    """Return whether compiled paths are on (numba installed and HEXAPOD_JIT not '0').

    Does not import numba (half a second): that happens when a compiled module is first
    imported, i.e. when the first model that uses one is built.
    """
    return not _switched_off() and importlib.util.find_spec('numba') is not None


@functools.lru_cache(maxsize=1)
def _numba() -> Any:
    """Return the numba module, its disk cache in :func:`cache_dir`."""
    os.environ.setdefault('NUMBA_CACHE_DIR', str(cache_dir()))
    import numba

    # numba reads NUMBA_CACHE_DIR when it is first imported; set it if it came earlier.
    numba.config.CACHE_DIR = os.environ['NUMBA_CACHE_DIR']
    return numba


def njit(function: F) -> F:
    """Compile ``function`` with numba (no Python objects, cached on disk), or return it as is."""
    if not enabled():
        return function
    # error_model='numpy': no zero check per division (the kernels divide only by non-zero
    # lengths and steps, as the reference does).
    return _numba().njit(cache=True, nogil=True, error_model='numpy')(function)


def _child_seconds(command: list[str], env: dict[str, str]) -> tuple[float, float]:
    """Run ``command``; return its (CPU seconds, wall seconds)."""
    import resource
    import subprocess
    import time

    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    begin = time.perf_counter()
    subprocess.run(command, env=env, check=True, capture_output=True)
    wall = time.perf_counter() - begin
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    return (after.ru_utime - before.ru_utime + after.ru_stime - before.ru_stime), wall


def measure_compile() -> dict[str, Any]:
    """Return the CPU and wall seconds of importing numba, a cold compile and a cached load.

    Each in a fresh process: a cold compile with an empty cache folder, then a load from it.
    """
    import sys
    import tempfile

    figures: dict[str, Any] = {}
    with tempfile.TemporaryDirectory(prefix='hexapod_numba_') as folder:
        env = {**os.environ, 'NUMBA_CACHE_DIR': folder, ENV: '1'}
        warm = [sys.executable, '-c',
                'from hexapod_planner.stance_kernel import warm_up; warm_up()']
        for name, command in (('import', [sys.executable, '-c', 'import numba']),
                              ('cold', warm), ('cached', warm)):
            figures[f'{name}_cpu_s'], figures[f'{name}_wall_s'] = _child_seconds(command, env)
    return figures


def render_compile(data: dict[str, Any]) -> str:
    """Return the compile figures as a markdown sentence (the renderer of jit_compile.json)."""
    return (f'A process that imports numba spends {data["import_cpu_s"]:.1f} s of CPU on it; one '
            f'that compiles the stance kernel with a cold cache {data["cold_cpu_s"]:.1f} s '
            f'({data["cold_wall_s"]:.1f} s of wall time), and one that loads it from the disk '
            f'cache {data["cached_cpu_s"]:.1f} s ({data["cached_wall_s"]:.1f} s), numba\'s '
            'import included.')


def main(argv: list[str] | None = None) -> int:
    """Compile the kernels into the disk cache now (``python -m hexapod_planner.jit``)."""
    import argparse
    import sys

    parser = argparse.ArgumentParser(prog='python -m hexapod_planner.jit',
                                     description=main.__doc__)
    parser.add_argument('--figures', default='',
                        help='instead: measure a cold compile and a cached load in fresh '
                             'processes and write the figures to this JSON file')
    args = parser.parse_args(argv)
    if not enabled():
        print('hexapod_planner.jit: numba is off or not installed; nothing to compile',
              file=sys.stderr)
        return 0
    if args.figures:
        from .bench import write_figure_file

        print('hexapod_planner.jit: measuring a cold compile and a cached load...',
              file=sys.stderr)
        figures = measure_compile()
        print(render_compile(figures))
        write_figure_file(args.figures, figures, renderer='hexapod_planner.jit:render_compile',
                          program='python -m hexapod_planner.jit')
        return 0
    stamp = ready_stamp()
    if stamp.exists():
        # Seconds of numba import and cache load saved on every `make test` and `make run`.
        print(f'hexapod_planner.jit: kernels cached ({stamp.name})', file=sys.stderr)
        return 0
    from .stance_kernel import warm_up

    print(f'hexapod_planner.jit: kernels ready in {warm_up():.1f} s (cache {cache_dir()})',
          file=sys.stderr)
    stamp.parent.mkdir(parents=True, exist_ok=True)
    stamp.write_text('the kernels in this folder were compiled for the key in the name\n')
    return 0


def ready_stamp() -> Path:
    """Return the file that says this folder's kernels are compiled for the current sources.

    Its name is keyed on what decides whether numba reuses its cache: the kernel module's
    path, modification time and size (numba's own staleness test), numba's version, the
    Python and the machine; any change of them names another stamp, and the next warm-up
    compiles.
    """
    import hashlib
    from importlib.metadata import version
    import platform
    import sys

    path = Path(__file__).with_name('stance_kernel.py').resolve()
    source = path.stat()
    key = repr((str(path), source.st_mtime_ns, source.st_size, version('numba'), sys.version,
                platform.machine(), platform.processor()))
    return cache_dir() / f'ready-{hashlib.sha256(key.encode()).hexdigest()[:16]}'


if __name__ == '__main__':
    raise SystemExit(main())
