"""Every package imports only the floors below it, and declares every third-party import.

The five packages stand on five floors (:data:`FLOORS`): a package's modules and tests may
import its own package and the ones below, never one above (docs/architecture.md).  Every
third-party import of a package is declared in its package.xml (as rosdep sees it).

The imports of each package's modules and tests are read with ``ast`` (function-local ones
too); the standard library, the workspace's own packages and test helpers are left out, and
each remaining top-level module name is mapped to its rosdep key: a ROS package's key is its
name, a Python library's is the key of :data:`ROSDEP_KEYS` (``python3-...``, or
``python3-...-pip`` where Debian packages none).
"""

import ast
import functools
from pathlib import Path
import sys
from xml.etree import ElementTree

import pytest

REPO = Path(__file__).resolve().parents[1]
PACKAGES = sorted(p.parent for p in (REPO / 'src').glob('*/package.xml'))

#: The floors, lowest first: each package may import only itself and the ones before it.
FLOORS = ('hexapod_msgs_py', 'hexapod_terrain', 'hexapod_planner', 'hexapod_learner',
          'hexapod_sim')
#: Import name -> rosdep key, for everything that is not a ROS package of the same name.
ROSDEP_KEYS = {
    'numpy': 'python3-numpy',
    'numba': 'python3-numba',
    'ray': 'python3-ray-pip',
    'optuna': 'python3-optuna-pip',
    'scipy': 'python3-scipy',
    'yaml': 'python3-yaml',
    'PIL': 'python3-pil',
    'matplotlib': 'python3-matplotlib',
    'imageio': 'python3-imageio',
    'pybullet': 'python3-pybullet',
    'pybullet_utils': 'python3-pybullet',
    'pybullet_data': 'python3-pybullet',
    'gymnasium': 'python3-gymnasium-pip',
    'mcap': 'python3-mcap-pip',
    'mcap_ros2': 'python3-mcap-ros2-support-pip',
    'hypothesis': 'python3-hypothesis',
    'pytest': 'python3-pytest',
}
#: Test helpers of the workspace's top-level test folder (on sys.path in every test run).
WORKSPACE_TEST_HELPERS = {p.stem for p in (REPO / 'test').glob('*.py')}


@functools.lru_cache(maxsize=None)
def imported_modules(package: Path) -> dict[str, set[str]]:
    """Return ``{top-level module: files}`` of every absolute import of a package's files.

    Parsed once per package for both tests (their callers copy what they keep).
    """
    found: dict[str, set[str]] = {}
    for folder in (package / package.name, package / 'test', package / 'launch'):
        for path in folder.rglob('*.py'):
            for node in ast.walk(ast.parse(path.read_text(), str(path))):
                if isinstance(node, ast.Import):
                    modules = [alias.name for alias in node.names]
                elif isinstance(node, ast.ImportFrom) and node.level == 0 and node.module:
                    modules = [node.module]
                else:
                    continue
                for module in modules:
                    found.setdefault(module.split('.')[0], set()).add(
                        str(path.relative_to(package.parent)))
    return found


def third_party_imports(package: Path) -> dict[str, set[str]]:
    """Return ``{module: files}`` of the top-level modules a package's code and tests import."""
    local = {p.stem for p in package.rglob('*.py')} | WORKSPACE_TEST_HELPERS
    return {top: files for top, files in imported_modules(package).items()
            if top not in sys.stdlib_module_names and not top.startswith('hexapod_')
            and top not in local}


def imports_above(package: Path) -> dict[str, set[str]]:
    """Return ``{package: files}`` of the workspace packages imported from a floor above."""
    allowed = set(FLOORS[:FLOORS.index(package.name) + 1])
    return {top: files for top, files in imported_modules(package).items()
            if top.startswith('hexapod_') and top not in allowed}


def declared_keys(package: Path) -> set[str]:
    """Return every dependency key of a package.xml (depend, exec/build/test_depend)."""
    root = ElementTree.parse(package / 'package.xml').getroot()
    return {element.text.strip() for element in root
            if element.tag.endswith('depend') and element.text}


def test_the_floors_are_the_workspace_packages():
    assert sorted(FLOORS) == [p.name for p in PACKAGES]


@pytest.mark.parametrize('package', PACKAGES, ids=[p.name for p in PACKAGES])
def test_no_import_runs_up_a_floor(package):
    above = {f'{top} (in {sorted(files)[0]})' for top, files in imports_above(package).items()}
    assert not above, f'{package.name} imports from a floor above it: {sorted(above)}'


@pytest.mark.parametrize('package', PACKAGES, ids=[p.name for p in PACKAGES])
def test_every_third_party_import_is_declared(package):
    declared = declared_keys(package)
    missing = {f'{ROSDEP_KEYS.get(module, module)} (import {module} in {sorted(files)[0]})'
               for module, files in third_party_imports(package).items()
               if ROSDEP_KEYS.get(module, module) not in declared}
    assert not missing, f'{package.name}/package.xml does not declare: {sorted(missing)}'


def test_the_scan_sees_imports_inside_functions(tmp_path):
    package = tmp_path / 'demo_pkg'
    (package / 'demo_pkg').mkdir(parents=True)
    (package / 'demo_pkg' / 'mod.py').write_text(
        'import os\nfrom . import sibling\n\ndef f():\n    import yaml.constructor\n'
        '    from tf2_msgs.msg import TFMessage\n')
    assert set(third_party_imports(package)) == {'yaml', 'tf2_msgs'}


def test_the_floor_scan_sees_an_import_running_up(tmp_path):
    package = tmp_path / 'hexapod_terrain'
    (package / 'hexapod_terrain').mkdir(parents=True)
    (package / 'hexapod_terrain' / 'mod.py').write_text(
        'from hexapod_msgs_py import names\n\ndef f():\n    import hexapod_learner.policy\n')
    (package / 'test').mkdir()
    (package / 'test' / 'test_mod.py').write_text('from hexapod_sim.docs import tool\n')
    assert imports_above(package) == {
        'hexapod_learner': {'hexapod_terrain/hexapod_terrain/mod.py'},
        'hexapod_sim': {'hexapod_terrain/test/test_mod.py'}}
