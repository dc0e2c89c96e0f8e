"""The workspace's packages and console scripts, read from the ``setup.py`` files of ``src/``."""

from __future__ import annotations

import ast
from pathlib import Path

from rosenv import REPO

SRC = REPO / 'src'


def package_dirs() -> list[Path]:
    """Return the package folders of ``src/``: those with a package.xml and a setup.py."""
    return sorted(path.parent for path in SRC.glob('*/setup.py')
                  if (path.parent / 'package.xml').exists()
                  and not (path.parent / 'COLCON_IGNORE').exists())


def console_scripts(setup_py: Path) -> list[tuple[str, str]]:
    """Return ``(script, 'module:function')`` of the console_scripts in a setup.py."""
    tree = ast.parse(setup_py.read_text(), filename=str(setup_py))
    for node in ast.walk(tree):
        if isinstance(node, ast.Call) and getattr(node.func, 'id', None) == 'setup':
            for keyword in node.keywords:
                if keyword.arg == 'entry_points':
                    entry_points = ast.literal_eval(keyword.value)
                    return [tuple(part.strip() for part in line.split('=', 1))  # type: ignore
                            for line in entry_points.get('console_scripts', [])]
    return []


PACKAGES = {path.name: path for path in package_dirs()}
SCRIPTS = [(name, script, target) for name, path in PACKAGES.items()
           for script, target in console_scripts(path / 'setup.py')]
