"""The sensing figures tool: summaries, renderers and the generated blocks of a page."""

from __future__ import annotations

import json

from hexapod_learner.tools.sensing_figures import (render_walks, rewrite_blocks,
                                                   summarise_walks)


def row(family, seed, known_goal, sensed_goal, near=0):
    truth = {'landings': 10, 'feet_within_margin': near, 'min_true_gap': 0.05,
             'detections': 4, 'false_alarms': 1, 'missed_mines': 0}
    return {'family': family, 'seed': seed,
            'known': {'reached_goal': known_goal, 'steps': 20},
            'sensed': {'reached_goal': sensed_goal, 'all_steps': 30, 'waits': 3,
                       'unswept_landings': 0, 'end_reason': 'goal' if sensed_goal else
                       'no safe route: x', 'truth': truth}}


def test_walk_summary_counts_goals_overhead_and_feet_near_mines():
    rows = [row('a', 1, True, True), row('a', 2, True, False, near=1), row('b', 1, False, True)]
    summary = {s['family']: s for s in summarise_walks(rows)}
    assert summary['a']['known_goals'] == 2 and summary['a']['sensed_goals'] == 1
    assert summary['a']['steps_ratio_mean'] == 1.5
    assert summary['a']['feet_within_margin'] == 1 and summary['a']['no_safe_route'] == 1
    assert summary['b']['steps_ratio_mean'] is None


def test_blocks_are_rewritten_from_their_figure_files(tmp_path, monkeypatch):
    figure = {'renderer': 'hexapod_learner.tools.sensing_figures:render_walks',
              'policy': 'heuristic', 'complete': True, 'planned_walks': 1,
              'rows': [row('a', 1, True, True)]}
    figure['summary'] = summarise_walks(figure['rows'])
    (tmp_path / 'walks.json').write_text(json.dumps(figure))
    page = tmp_path / 'page.md'
    page.write_text('intro\n<!-- generated: walks.json -->\n<!-- end -->\nmiddle\n'
                    '<!-- generated: walks.json -->\nstale\n<!-- end -->\nend\n')
    monkeypatch.chdir(tmp_path)
    assert rewrite_blocks(str(page))
    text = page.read_text()
    assert text.count(render_walks(figure)) == 2 and 'stale' not in text
    assert 'middle' in text and text.endswith('end\n')
    assert not rewrite_blocks(str(page))


def test_bad_arguments_are_one_line_and_exit_2(capsys):
    import pytest

    from hexapod_learner.tools.sensing_figures import main

    for argv, problem in ((['walks', '--out', '/no/such/folder/x.json'], 'does not exist'),
                          (['walks', '--out', 'x.json', '--jobs', '0'], 'integer >= 1'),
                          (['walks', '--out', 'x.json', '--policy', 'nope'], 'unknown policy'),
                          (['picture', '--out', 'x.png', '--terrain', 'nope:x=1'], 'nope')):
        with pytest.raises(SystemExit) as stop:
            main(argv)
        assert stop.value.code == 2
        err = capsys.readouterr().err.strip().splitlines()
        assert problem in err[-1] and 'Traceback' not in '\n'.join(err)


def test_risk_sweep_with_radius_noise_allows_no_foothold_near_a_true_mine():
    """The sweep's invariant on mixed radii at the harshest radius noise (0.02 m), Pd 0.90."""
    from hexapod_planner.geometry import Geometry
    from hexapod_learner.tools.sensing_figures import sweep_setting

    row = sweep_setting(0.9, 0.01, [1], Geometry(), radius_sigma=0.02,
                        field='dense_minefield:length=2.4,width=1.2,clear=1.0,block_length=0.2')
    assert row['footholds'] > 500 and row['violations'] == 0
    assert row['min_true_gap'] >= 0.02
