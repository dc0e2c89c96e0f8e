"""``HEXAPOD_PROFILE_DIR`` runs every node the launcher starts under cProfile."""

from __future__ import annotations

import pstats
import sys

from hexapod_sim.bringup import processes


def test_a_node_process_writes_its_profile_when_asked(tmp_path, monkeypatch):
    lines = []
    monkeypatch.setenv(processes.PROFILE_ENV, str(tmp_path / 'profiles'))
    # A module that exits at once stands in for a node (cProfile passes --ros-args on).
    node = processes.NodeProcess('demo', 'json.tool', ros_args=['--help'], output=lines.append)
    node.start()
    assert node.process is not None and node.process.wait(60) == 0
    assert sys.executable in node.process.args and 'cProfile' in node.process.args
    stats = pstats.Stats(str(tmp_path / 'profiles' / 'demo.prof'))
    assert any(name.endswith('tool.py') for name, _, _ in stats.stats)


def test_without_the_variable_a_node_runs_plainly(monkeypatch):
    monkeypatch.delenv(processes.PROFILE_ENV, raising=False)
    assert processes._profiler('demo') == []
