"""The safety audit: its own geometry, a small sample of the sweep, a seeded defect it finds."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from hexapod_learner.tools import safety_audit
from hexapod_learner.tools.safety_audit import AuditResult, MetricCheck, support_margin, WalkSpec
from hexapod_planner import footholds
from hexapod_planner.geometry import Geometry
from hexapod_terrain import clearance
from hexapod_terrain.generators import generate
from hexapod_terrain.grid import CellClass, Mine, Pose2D, Terrain


def test_the_audit_geometry_measures_squares_discs_and_the_edge():
    terrain = Terrain(0.02, Pose2D(0.0, 0.0, 0.0), np.zeros((50, 50), np.uint8),
                      np.zeros((50, 50), np.float32), mines=(Mine(0.7, 0.5, 0.03),))
    terrain.classes[25, 10] = CellClass.HOLE  # the square [0.20, 0.22] x [0.50, 0.52]
    check = MetricCheck(terrain, Geometry())
    # 0.05 m left of the hole's left side, 0.01 m above its bottom: 0.05 - pad 0.02.
    assert check.gap(0.15, 0.51) == pytest.approx(0.03)
    # Diagonal to the hole's corner (0.22, 0.52).
    assert check.gap(0.25, 0.56) == pytest.approx(0.05 - 0.02)
    # 0.07 m from the mine's centre: 0.07 - r 0.03 - pad 0.02 (its cells are not marked).
    assert check.gap(0.7, 0.57) == pytest.approx(0.02)
    # 0.03 m from the map's bottom edge.
    assert check.gap(0.5, 0.03) == pytest.approx(0.01)


def test_the_audit_support_margin_is_the_distance_to_the_nearest_edge():
    square = [(0.0, 0.0), (1.0, 0.0), (1.0, 1.0), (0.0, 1.0), (0.5, 0.5)]
    assert support_margin(square, (0.5, 0.5)) == pytest.approx(0.5)
    assert support_margin(square, (0.9, 0.5)) == pytest.approx(0.1)
    assert support_margin(square, (1.5, 0.5)) == pytest.approx(-0.5)
    assert support_margin([(0, 0), (1, 1)], (0.5, 0.5)) == -math.inf


def test_a_start_across_the_map_walks_along_its_middle():
    terrain = generate('flat:width=3.0')
    for heading in (0.3, -0.3, 2.0):
        start, goal = safety_audit.start_for(terrain, heading)
        width, height = terrain.size_m
        assert start.yaw == heading
        inset = safety_audit.START_INSET - 1e-9
        assert inset <= start.x <= width - inset and inset <= start.y <= height - inset
        # The goal line lies ahead along the heading.
        assert (goal - start.x) * math.cos(heading) > 0


def test_a_small_sample_of_the_sweep_finds_no_violation():
    # Seeds 52 and 31: a minefield at 0.04 m and rough ground at 0.025 m.
    result = safety_audit.run_sweep(safety_audit.Sweep(seeds=[52, 31], steps=10**6, max_steps=8))
    assert result.steps >= 200 and not result.violations
    assert result.min_gap >= Geometry().safety_margin - 1e-9 and result.min_gap < 0.1
    assert result.min_margin >= Geometry().stability_margin - 1e-9
    assert len(result.policies) >= 5 and len(result.resolutions) == 2
    text = safety_audit.format_result(result)
    assert 'violations: 0' in text and 'smallest pad-to-forbidden gap' in text


def test_a_margin_one_cell_short_is_found_with_a_reproduction_line(monkeypatch):
    def short(terrain, *, foot_radius, safety_margin, **kwargs):
        return clearance.Clearance(terrain, foot_radius=foot_radius,
                                   safety_margin=max(0.0, safety_margin - terrain.resolution),
                                   **kwargs)

    monkeypatch.setattr(footholds, 'Clearance', short)
    spec = 'minefield:density=12,radius=0.02,seed=5,length=2.5,resolution=0.01'
    terrain = generate(spec)
    result = AuditResult()
    walk = WalkSpec(spec, terrain.start_pose(), terrain.goal_line_x(), 'heuristic', 0)
    # The grid pre-filter weakened by one cell too (it alone would hide the defect).
    safety_audit.audit_walk(terrain, walk, result, geometry=Geometry(safety_margin_cells=0))
    assert result.violations and result.violations[0].kind == 'clearance'
    line = result.violations[0].line()
    assert f"--terrain '{spec}'" in line and '--policy heuristic' in line
    assert '--start 0.455,0.605,0.0' in line and '--max-steps' in line


def test_the_tool_writes_json_and_exits_zero(tmp_path, capsys):
    path = tmp_path / 'audit.json'
    code = safety_audit.main(['--steps', '60', '--seeds', '43', '--max-steps', '15',
                              '--policies', 'heuristic,random', '--json', str(path), '--quiet'])
    assert code == 0
    data = json.loads(path.read_text())
    assert data['steps'] >= 60 and data['violations'] == []
    assert data['min_gap_m'] >= 0.02 - 1e-9
    assert 'violations: 0' in capsys.readouterr().out


@pytest.mark.parametrize('argv', [['--seeds', '5-1'], ['--steps', '0'], ['--policies', 'x'],
                                  ['--json', '/no/such/folder/a.json']])
def test_bad_arguments_exit_with_2(argv, capsys):
    with pytest.raises(SystemExit) as exit_info:
        safety_audit.main(argv)
    assert exit_info.value.code == 2
    assert 'hexapod_safety_audit' in capsys.readouterr().err


def test_an_interrupted_audit_still_prints_and_writes_its_figures(tmp_path, monkeypatch, capsys):
    def interrupted(sweep, *, progress=None, result=None, checkpoint=None):
        result.steps, result.min_gap = 7, 0.025
        raise KeyboardInterrupt

    monkeypatch.setattr(safety_audit, 'run_sweep', interrupted)
    path = tmp_path / 'audit.json'
    assert safety_audit.main(['--json', str(path), '--quiet']) == 130
    data = json.loads(path.read_text())
    assert data['steps'] == 7 and data['finished'] is False
    captured = capsys.readouterr()
    assert 'steps checked: 7' in captured.out and 'interrupted' in captured.err


def test_a_route_walk_checks_every_turn_step():
    spec = 'dense_minefield:length=4,seed=5'  # 4 m: its route turns once
    terrain = generate(spec)
    result = AuditResult()
    walk = WalkSpec(spec, terrain.start_pose(), terrain.goal_line_x(), 'heuristic', 0,
                    route=True)
    safety_audit.audit_route(terrain, walk, result, max_steps=60)
    assert result.route_walks == 1 and result.turns >= 1 and result.turn_steps >= result.turns
    assert not result.violations and not result.skipped
    assert result.turn_min_gap >= Geometry().safety_margin - 1e-9
    assert result.steps > result.turn_steps
    assert '--route' in walk.repro(3)


def test_a_chunked_audit_resumes_where_it_stopped(tmp_path):
    path = tmp_path / 'audit.json'
    argv = ['--steps', '100000', '--seeds', '43,52', '--max-steps', '6', '--policies',
            'heuristic,random', '--no-routes', '--json', str(path), '--quiet']
    assert safety_audit.main([*argv, '--chunk-steps', '1']) == 0
    first = json.loads(path.read_text())
    assert first['seeds_done'] == 1 and first['finished'] is False and first['steps'] > 0
    assert first['measured']['command'].startswith('hexapod_safety_audit --steps 100000')
    assert safety_audit.main([*argv, '--resume']) == 0
    second = json.loads(path.read_text())
    assert second['seeds_done'] == 2 and second['finished'] is True
    assert second['terrains'] == 2 and second['steps'] > first['steps']
    assert len(second['measured']['chunks']) == 2
    # The same two terrains in one go give the same figures.
    whole = tmp_path / 'whole.json'
    assert safety_audit.main([*argv[:-3], '--json', str(whole), '--quiet']) == 0
    assert json.loads(whole.read_text())['steps'] == second['steps']


def test_a_broken_checkpoint_is_refused_with_exit_2(tmp_path, capsys):
    path = tmp_path / 'audit.json'
    path.write_text('{"steps": "many"}')
    with pytest.raises(SystemExit) as exit_info:
        safety_audit.main(['--json', str(path), '--resume', '--quiet'])
    assert exit_info.value.code == 2
    assert 'not a checkpoint' in capsys.readouterr().err
