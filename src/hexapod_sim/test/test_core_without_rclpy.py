"""Every sim core module imports, and the tools run, with rclpy unavailable."""

from __future__ import annotations

import subprocess
import sys

CORE_MODULES = ('kinematics', 'urdf', 'urdf_tool', 'world', 'robot', 'trajectory', 'interlock',
                'outcome', 'backends', 'walk', 'camera', 'record', 'bench', 'config', 'frames',
                'joint_trajectory', 'bullet', 'recording.render', 'stance_keeper',
                'turn_bench', 'step_loop', 'node_params')


def test_core_modules_import_without_rclpy():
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


def test_bench_prints_figures_on_a_tiny_budget():
    code = ('import sys\n'
            'sys.modules["rclpy"] = None\n'
            'from hexapod_sim.bench import main\n'
            'sys.exit(main(["--terrains", "flat:length=2", "--physics-steps", "2",'
            ' "--kinematic-steps", "50"]))\n')
    done = subprocess.run([sys.executable, '-c', code], capture_output=True, text=True,
                          timeout=120)
    assert done.returncode == 0, done.stderr
    # PyBullet's C side would print its build time and 'argv[0]='; hexapod_sim.bullet hides it.
    assert 'argv[0]' not in done.stdout + done.stderr
    assert 'pybullet build time' not in done.stdout + done.stderr
    lines = [line for line in done.stdout.splitlines() if line.strip()]
    assert 'sim/wall' in lines[1] and lines[2].startswith('flat')
    assert lines[2].split()[1] == '2'


def test_turn_bench_prints_figures_on_a_tiny_budget():
    code = ('import sys\n'
            'sys.modules["rclpy"] = None\n'
            'from hexapod_sim.turn_bench import main\n'
            'sys.exit(main(["--seeds", "1", "--poses", "1", "--no-pybullet"]))\n')
    done = subprocess.run([sys.executable, '-c', code], capture_output=True, text=True,
                          timeout=120)
    assert done.returncode == 0, done.stderr
    lines = done.stdout.splitlines()
    assert [line.split()[1] for line in lines[1:4]] == ['45', '90', '180']
    assert 'dense minefields, seeds 200..200' in lines[4]
