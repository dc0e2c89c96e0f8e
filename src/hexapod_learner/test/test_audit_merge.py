"""Merging safety audits over disjoint seeds: counts add up, minima are kept, no overlap."""

from __future__ import annotations

import json

import pytest

from hexapod_learner.tools.audit_merge import merge_figures, read_parts
from hexapod_learner.tools.audit_report import figures
from hexapod_learner.tools.audit_sweep import AuditResult
from hexapod_learner.tools.safety_audit import build_parser, main

PARSE = build_parser().parse_args


def _part(command: str, seeds_done: int, steps: int, gap: float, **extra) -> dict:
    values = {'steps': steps, 'feet_checked': 6 * steps, 'walks': 3, 'terrains': seeds_done,
              'min_gap': gap, 'min_gap_at': f'at {gap}', 'min_margin': 0.04,
              'min_margin_at': 'm', 'policy_steps': {'heuristic': steps},
              'generators': {'flat'}, 'resolutions': {0.02}, 'seeds_done': seeds_done}
    result = AuditResult(**{**values, **extra})
    return figures(result, command)


def test_counts_add_up_and_the_smallest_gap_is_kept_with_where_it_was_met():
    a = _part('hexapod_safety_audit --steps 1000 --json a.json', 4, 1000, 0.021)
    b = _part('hexapod_safety_audit --seeds 100-199 --steps 500 --json b.json', 2, 500, 0.0203,
              generators={'flat', 'rough'})
    merged = merge_figures([('a.json', a), ('b.json', b)], 'merge', PARSE)
    assert merged['steps'] == 1500 and merged['feet_checked'] == 9000
    assert merged['terrains'] == 6 and merged['seeds_done'] == 6
    assert merged['min_gap_m'] == 0.0203 and merged['min_gap_at'] == 'at 0.0203'
    assert merged['policy_steps'] == {'heuristic': 1500}
    assert merged['generators'] == ['flat', 'rough'] and merged['violations'] == []
    assert [p['file'] for p in merged['measured']['parts']] == ['a.json', 'b.json']


def test_parts_whose_seeds_overlap_are_refused():
    a = _part('hexapod_safety_audit --steps 1000 --json a.json', 4, 1000, 0.021)
    b = _part('hexapod_safety_audit --seeds 3-9 --steps 500 --json b.json', 2, 500, 0.021)
    with pytest.raises(ValueError, match='seed 3 was walked by a.json too'):
        merge_figures([('a.json', a), ('b.json', b)], 'merge', PARSE)
    with pytest.raises(ValueError, match='at least two'):
        merge_figures([('a.json', a)], 'merge', PARSE)


def test_the_tool_merges_files_and_says_why_it_refuses(tmp_path, capsys):
    a = _part('hexapod_safety_audit --seeds 0-9 --json a.json', 2, 100, 0.021)
    b = _part('hexapod_safety_audit --seeds 10-19 --json b.json', 2, 100, 0.022)
    for name, data in (('a.json', a), ('b.json', b)):
        (tmp_path / name).write_text(json.dumps(data))
    out = tmp_path / 'out.json'
    assert main(['--merge', str(tmp_path / 'a.json'), str(tmp_path / 'b.json'),
                 '--json', str(out)]) == 0
    assert json.loads(out.read_text())['steps'] == 200
    (tmp_path / 'bad.json').write_text('{not json')
    with pytest.raises(SystemExit) as stop:
        main(['--merge', str(tmp_path / 'a.json'), str(tmp_path / 'bad.json'),
              '--json', str(out)])
    assert stop.value.code == 2 and 'cannot read' in capsys.readouterr().err
    with pytest.raises(ValueError, match='cannot read'):
        read_parts([str(tmp_path / 'missing.json')])
