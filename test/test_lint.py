"""The whole tree passes flake8 configured like ament_flake8 / ament_pep257 (see ``.flake8``).

flake8's findings on a file depend only on its text, the configuration and the versions of
flake8 and its plugins (every check is per file), so a file that passed with the same three is
not checked again: the hashes of passing files are kept in pytest's cache (``.pytest_cache``).
``--cache-clear`` or ``-p no:cacheprovider`` checks every file, as a clean clone does.
"""

from __future__ import annotations

import hashlib
from importlib import metadata
from pathlib import Path
import subprocess

from flake8.discover_files import expand_paths
from flake8.options.parse_args import parse_args
import pytest

from rosenv import REPO, VENV_PYTHON

LINT_TIMEOUT = 300
#: The folders flake8 checks.
ROOTS = ('src', 'test')
#: The distributions whose versions decide flake8's findings.
LINTERS = ('flake8', 'flake8-builtins', 'flake8-comprehensions', 'flake8-docstrings',
           'flake8-quotes', 'flake8-import-order', 'pydocstyle', 'pycodestyle', 'pyflakes')
CACHE_KEY = 'hexapod/flake8-clean'


def python_files() -> list[Path]:
    """Return every file ``flake8 src test`` checks, found as flake8 finds them."""
    _, options = parse_args(['--config', str(REPO / '.flake8'), *(str(REPO / r) for r in ROOTS)])
    found = expand_paths(paths=options.filenames, stdin_display_name=options.stdin_display_name,
                         filename_patterns=options.filename, exclude=options.exclude)
    return sorted(Path(path).relative_to(REPO) for path in found)


def lint_context() -> str:
    """Return a digest of the configuration and the linters' versions."""
    digest = hashlib.sha256((REPO / '.flake8').read_bytes())
    for name in LINTERS:
        digest.update(f'{name}=={metadata.version(name)}\n'.encode())
    return digest.hexdigest()


def file_digest(path: Path) -> str:
    """Return the digest of one file's text."""
    return hashlib.sha256((REPO / path).read_bytes()).hexdigest()


def files_to_check(files: dict[str, str], remembered: dict, context: str) -> list[str]:
    """Return the files of ``files`` (path: digest) not remembered as passing in ``context``."""
    clean = set(remembered.get('files', [])) if remembered.get('context') == context else set()
    return sorted(path for path, digest in files.items() if f'{path}:{digest}' not in clean)


def remember(files: dict[str, str], context: str) -> dict:
    """Return the cache entry saying that ``files`` passed in ``context``."""
    return {'context': context, 'files': sorted(f'{p}:{d}' for p, d in files.items())}


def test_flake8_finds_nothing(request: pytest.FixtureRequest) -> None:
    cache = getattr(request.config, 'cache', None)
    context = lint_context()
    files = {str(path): file_digest(path) for path in python_files()}
    assert len(files) > 100, f'too few Python files found under {ROOTS}: {len(files)}'
    todo = files_to_check(files, cache.get(CACHE_KEY, {}) if cache else {}, context)
    if todo:
        command = [str(VENV_PYTHON), '-m', 'flake8', *todo]
        result = subprocess.run(command, cwd=REPO, capture_output=True, text=True,
                                timeout=LINT_TIMEOUT)
        assert result.returncode == 0, f'flake8 findings:\n{result.stdout}\n{result.stderr}'
    if cache is not None:
        cache.set(CACHE_KEY, remember(files, context))


def test_an_edited_file_or_a_new_linter_is_checked_again() -> None:
    files = {'a.py': '1', 'b.py': '2'}
    entry = remember(files, 'ctx')
    assert files_to_check(files, entry, 'ctx') == []
    assert files_to_check({'a.py': '1', 'b.py': '3'}, entry, 'ctx') == ['b.py']
    assert files_to_check({**files, 'c.py': '4'}, entry, 'ctx') == ['c.py']
    assert files_to_check(files, entry, 'new flake8') == ['a.py', 'b.py']
    assert files_to_check(files, {}, 'ctx') == ['a.py', 'b.py']
