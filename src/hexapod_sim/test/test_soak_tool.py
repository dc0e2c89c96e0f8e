"""The soak tool's arguments and its renderer (the soak itself runs outside the suite)."""

from __future__ import annotations

import pytest

from hexapod_sim.benchmarks import soak


def test_bad_arguments_stop_before_any_work_with_exit_2(tmp_path, capsys):
    for argv in (['--out', str(tmp_path / 'missing' / 'soak.json')], ['--starts', '-1'],
                 ['--stall-timeout', '0']):
        with pytest.raises(SystemExit) as stop:
            soak.main(argv)
        assert stop.value.code == 2
        assert 'error:' in capsys.readouterr().err


def test_the_renderers_show_both_soaks():
    data = {'starts': {'starts': 20, 'goal_reached': 19, 'end_reasons': ['goal reached']},
            'resets': {'resets': 60, 'refused': 0, 'stalls': 1, 'slowest_first_step_s': 4.2},
            'measured': {'date': '2026-12-19T21:00:00+00:00', 'machine': 'Linux, 2 cores',
                         'command': 'python -m hexapod_sim.benchmarks.soak'}}
    text = soak.render(data)
    assert '| 20 | 19/20 reached the goal |' in text
    assert '| 60 | 1 stalls (slowest first step after a reset 4.2 s) |' in text
    # The docs tool adds the line saying when, where and by what command, once.
    assert 'Measured' not in text
    line = soak.render_summary(data)
    assert '**19/20 plain starts reached the goal**' in line
    assert '**1 stalls in 60 resets**' in line and '\n' not in line.rstrip('\n')
