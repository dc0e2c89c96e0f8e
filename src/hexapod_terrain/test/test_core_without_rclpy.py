"""The terrain core imports and works with rclpy unavailable."""

from __future__ import annotations

import subprocess
import sys

CORE = ['grid', 'masks', 'footholds', 'noise', 'files', 'generators', 'complexity', 'render',
        'sensing.detector', 'sensing.depth', 'mapping.sensed_map', 'mapping.risk',
        'tools.terrain_gen', 'map_guard']

SCRIPT = f"""
import sys
sys.modules['rclpy'] = None  # any 'import rclpy' now raises ImportError
import importlib
for name in {CORE!r}:
    importlib.import_module('hexapod_terrain.' + name)
from hexapod_terrain.generators import generate
from hexapod_terrain.complexity import course_complexity
print(round(course_complexity(generate('minefield:length=2')), 3))
"""


def test_core_modules_import_and_run_without_rclpy():
    done = subprocess.run([sys.executable, '-c', SCRIPT], capture_output=True, text=True,
                          timeout=120)
    assert done.returncode == 0, done.stderr
    assert 0.0 <= float(done.stdout.strip()) <= 1.0
