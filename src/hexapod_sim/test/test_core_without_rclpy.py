"""Every sim core module imports, and the tools run, with rclpy unavailable."""

from __future__ import annotations

from importlib.util import find_spec
from pathlib import Path
import subprocess
import sys

#: Sub-packages that are core through and through: every module in them is checked.
CORE_PACKAGES = ('physics', 'execution')
#: The core modules and tools elsewhere in the package.
OTHER_CORE_MODULES = ('config', 'node_params', 'bringup.urdf_tool', 'bringup.record',
                      'benchmarks.bench', 'benchmarks.turn_bench', 'recording.render')
PACKAGE_DIR = Path(find_spec('hexapod_sim').submodule_search_locations[0])
CORE_MODULES = (*(f'{package}.{path.stem}' for package in CORE_PACKAGES
                  for path in sorted((PACKAGE_DIR / package).glob('*.py'))
                  if path.stem != '__init__'),
                *OTHER_CORE_MODULES)


def test_core_modules_import_without_rclpy():
    assert {'physics.urdf', 'physics.camera', 'execution.backends',
            'execution.step_loop'} <= set(CORE_MODULES)
    code = ('import sys\n'
            'sys.modules["rclpy"] = None\n'  # any import of rclpy now raises ImportError
            'import importlib\n'
            f'for name in {CORE_MODULES!r}:\n'
            '    importlib.import_module("hexapod_sim." + name)\n'
            'assert "rclpy" not in [m for m in sys.modules if sys.modules[m] is not None]\n'
            'print("ok")\n')
    done = subprocess.run([sys.executable, '-c', code], capture_output=True, text=True,
                          timeout=120)
    assert done.returncode == 0, done.stderr
    assert done.stdout.strip().endswith('ok')


def _run_without_rclpy(monkeypatch, capfd, main, argv: list[str]) -> tuple[str, str]:
    """Run a tool's main in this process with ``import rclpy`` failing; return stdout, stderr.

    The tools' modules importing without rclpy is test_core_modules_import_without_rclpy's
    (a fresh process); here any rclpy import the run itself makes fails.  ``capfd`` reads
    the file descriptors, so what PyBullet's C side prints is seen too.
    """
    monkeypatch.setitem(sys.modules, 'rclpy', None)
    status = main(argv)
    out, err = capfd.readouterr()
    assert status in (0, None), err
    return out, err


def test_bench_prints_figures_on_a_tiny_budget(monkeypatch, capfd):
    from hexapod_sim.benchmarks.bench import main
    out, err = _run_without_rclpy(monkeypatch, capfd, main, [
        '--terrains', 'flat:length=2', '--physics-steps', '2', '--kinematic-steps', '50'])
    # PyBullet's C side would print its build time and 'argv[0]=';
    # hexapod_sim.physics.bullet hides it.
    assert 'argv[0]' not in out + err
    assert 'pybullet build time' not in out + err
    lines = [line for line in out.splitlines() if line.strip()]
    assert 'sim/wall' in lines[1] and lines[2].startswith('flat')
    assert lines[2].split()[1] == '2'


def test_turn_bench_prints_figures_on_a_tiny_budget(monkeypatch, capfd):
    from hexapod_sim.benchmarks.turn_bench import main
    out, _ = _run_without_rclpy(monkeypatch, capfd, main,
                                ['--seeds', '1', '--poses', '1', '--no-pybullet'])
    lines = out.splitlines()
    assert [line.split()[1] for line in lines[1:4]] == ['45', '90', '180']
    assert 'dense minefields, seeds 200..200' in lines[4]
