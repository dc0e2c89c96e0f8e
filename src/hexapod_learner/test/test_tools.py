"""Smoke tests of hexapod_train, hexapod_evaluate, hexapod_bench and hexapod_eval_suite.

The tools' ``main`` functions run in-process on tiny budgets, with the pure-Python model and
no Ray (the ``pure`` fixture), as their subprocesses did: the console scripts' processes are
started by ``test/test_console_scripts.py`` and ``test/test_tool_arguments.py``, the suite's
on Ray by ``test_sweep.py``, and one bench process here.
"""

import csv
import json
import subprocess
import sys

import pytest

from hexapod_learner.tools import bench, evaluate, suite, train

TERRAIN = 'minefield:length=2.5,density=2'


def run(main, *args, capsys):
    """Run a tool's main in-process; return its (stdout, stderr); it must exit 0."""
    # One worker: the sweeps run in this process (test_sweep.py runs one sweep on Ray).
    sweeps = main in (train.main, evaluate.main, suite.main)
    code = main([*args, *(['--workers', '1'] if sweeps else [])])
    captured = capsys.readouterr()
    assert code == 0, captured.err[-3000:]
    return captured


def refused(main, *args, capsys):
    """Run a tool's main in-process; return its stderr; it must exit 2."""
    try:
        code = main(list(args))
    except SystemExit as stop:
        code = stop.code
    captured = capsys.readouterr()
    assert code == 2, captured.err
    return captured.err


@pytest.mark.parametrize('method', ['q3', 'q', 'tmap'])
def test_train_writes_table_csv_and_curve(tmp_path, method, pure, capsys):
    out = tmp_path / 'out'
    # Two passes: the CSV has one row per pass, the curve one point per pass.
    result = run(train.main, '--method', method, '--passes', '2', '--terrain', TERRAIN,
                 '--seed', '1', '--out', str(out), '--set', 'stochastic.depth=3', capsys=capsys)
    files = sorted(p.name for p in out.iterdir())
    assert len(files) == 3 and any(f.endswith('.table') for f in files)
    rows = list(csv.DictReader(open(next(out.glob('*.csv')))))
    assert len(rows) == 2 and float(rows[0]['oracle_distance']) > 0
    png = next(out.glob('*.png')).read_bytes()
    assert png.startswith(b'\x89PNG')
    assert 'first pass at >= 95%' in result.out
    # Resume from the table just written.
    run(train.main, '--method', method, '--passes', '1', '--terrain', TERRAIN, '--seed', '1',
        '--out', str(out), '--resume', '--quiet', '--no-oracle', capsys=capsys)


def test_train_refuses_a_foreign_table(tmp_path, pure, capsys):
    bad = tmp_path / 'bad.table'
    bad.write_text('hello\n')
    stderr = refused(train.main, '--passes', '1', '--terrain', TERRAIN, '--table', str(bad),
                     '--resume', '--quiet', '--out', str(tmp_path), capsys=capsys)
    assert 'bad.table' in stderr
    assert bad.read_text() == 'hello\n'


def test_evaluate_prints_json_and_log(tmp_path, pure, capsys):
    out = tmp_path / 'results.json'
    log = tmp_path / 'steps.jsonl'
    table = tmp_path / 'q3.table'
    run(train.main, '--passes', '2', '--terrain', TERRAIN, '--out', str(tmp_path),
        '--table', str(table), '--quiet', '--set', 'stochastic.depth=2', capsys=capsys)
    result = run(evaluate.main, '--policies', 'heuristic,tmap,q,composed,tripod,random,oracle',
                 '--terrain', TERRAIN, '--terrain', 'flat:length=2', '--json', str(out),
                 '--log', str(log), '--table', str(table), '--max-steps', '30', '--cycles',
                 '--set', 'stochastic.depth=2', '--set', 'oracle.horizon=4', '--horizon', '4',
                 capsys=capsys)
    assert 'ratio' in result.out
    document = json.loads(out.read_text())
    rows = document['results']
    assert len(rows) == 14
    for row in rows:
        assert row['forbidden_footholds'] == 0
        assert row['oracle_distance'] > 0 and 'decision_time_mean' in row
        if row['policy'] == 'oracle':
            assert row['ratio_to_oracle'] == pytest.approx(1.0)
    lines = [json.loads(line) for line in log.read_text().splitlines()]
    assert lines and {'policy', 'terrain', 'targets', 'feet', 'method', 'margin',
                      'body_after', 'levels', 'reward'} <= set(lines[0])


def test_evaluate_refuses_an_unknown_policy(pure, capsys):
    assert 'unknown policy' in refused(evaluate.main, '--policies', 'sarsa', capsys=capsys)


def test_bench_prints_figures(pure, capsys):
    result = run(bench.main, '--terrain', 'flat:length=2', '--states', '30', '--repeats', '1',
                 '--passes', '2', capsys=capsys)
    assert 'T-map hit' in result.out and 'transitions' in result.out


@pytest.mark.slow
def test_bench_times_decisions_with_every_stance_evaluation(tmp_path, monkeypatch, capsys):
    # The compiled path too (no ``pure`` fixture), as users run it.
    figures = tmp_path / 'decision_bench.json'
    argv = ['--decisions', 'minefield:length=2,density=2', '--seeds', '3', '--passes', '1',
            '--figures', str(figures)]
    # The figure's stamp reads the command line, as ``python -m`` would set it.
    monkeypatch.setattr(sys, 'argv', [bench.__file__, *argv])
    result = run(bench.main, *argv, capsys=capsys)
    assert 'reference ms' in result.out and '1 of 1' in result.out  # same decisions
    data = json.loads(figures.read_text())
    assert data['measured']['command'].startswith('bench.py --decisions')
    assert bench.render_decisions(data) in result.out
    row = data['terrains'][0]
    assert row['reference_steps'] == row['fast_steps'] and row['same_decisions']
    from hexapod_planner import jit
    if jit.enabled():
        assert data['paths'] == ['reference', 'fast', 'compiled']
        assert row['compiled_steps'] == row['reference_steps'] and 'compiled ms' in result.out


def test_bench_refuses_bad_seeds():
    # The one process of hexapod_bench here: a refusal, which loads no model.
    result = subprocess.run([sys.executable, '-m', 'hexapod_learner.tools.bench', '--decisions',
                             'flat', '--seeds', 'x'], capture_output=True, text=True, timeout=60)
    assert result.returncode == 2 and '--seeds' in result.stderr.splitlines()[-1]


def test_train_family_takes_terrain_files(tmp_path, pure, capsys):
    from hexapod_terrain.tools import terrain_gen

    files = []
    for seed in (1, 2):
        path = tmp_path / f'mf{seed}.yaml'
        assert terrain_gen.main([TERRAIN, '--seed', str(seed), '-o', str(path)]) == 0
        files += ['--family', str(path)]
    out = tmp_path / 'out'
    run(train.main, '--method', 'tmap', '--passes', '4', *files, '--out', str(out), '--quiet',
        capsys=capsys)
    rows = list(csv.DictReader(open(out / 'tmap_passes.csv')))
    assert [row['terrain'] for row in rows[:2]] != [rows[0]['terrain']] * 2  # both terrains
    assert len({row['terrain'] for row in rows}) == 2


def test_eval_suite_writes_json_markdown_and_picture(tmp_path, pure, capsys):
    out = tmp_path / 'suite'
    result = run(suite.main, '--families', 'flat:length=2',
                 '--train-seeds', '1', '--basic-test-seeds', '5', '--learners', 'tmap,q3',
                 '--modes', 'frozen,fresh',
                 '--formulations', 'source,rich', '--timing-map', '', '--quiet',
                 '--cycle-policies', 'heuristic,q3', '--set', 'stochastic.depth=2',
                 '--set', 'oracle.horizon=3', '--horizon', '3', '--out', str(out),
                 capsys=capsys)
    document = json.loads((out / 'suite.json').read_text())
    lines = document['summary']
    assert {(r['policy'], r['mode']) for r in lines} == {
        ('heuristic', '-'), ('horizon_oracle', '-'), ('tmap', 'frozen'), ('tmap', 'fresh'),
        ('stochastic', 'frozen'), ('stochastic', 'fresh')}
    assert {r['formulation'] for r in lines} == {'source', 'rich'}
    for line in lines:
        assert line['goals'] == line['terrains'] == 1
        assert line['beats'] + line['ties'] + line['loses'] == pytest.approx(1.0)
        assert line['forbidden_footholds'] == 0
    assert '| flat:length=2 | source | tmap | frozen |' in result.out
    assert (out / 'suite.png').read_bytes().startswith(b'\x89PNG')
    combined = tmp_path / 'combined'
    run(suite.main, '--combine', str(out / 'suite.json'), '--out', str(combined), capsys=capsys)
    assert json.loads((combined / 'suite.json').read_text())['summary'] == lines


def test_eval_suite_headroom_and_the_free_formulation(tmp_path, pure, capsys):
    out = tmp_path / 'headroom'
    result = run(suite.main, '--headroom', '--families', 'flat:length=2',
                 '--basic-test-seeds', '50', '--beam', '50', '--quiet', '--out', str(out),
                 capsys=capsys)
    table = json.loads((out / 'references.json').read_text())
    entry = table['flat:length=2/50']
    steps = [entry[name] for name in ('rh11', 'rh15', 'block11', 'block15', 'beam')]
    assert None not in steps and entry['best'] == min(steps)
    # Every reference is a walk, so none can take fewer steps than the proven bound.
    assert 1 <= entry['lower_bound'] <= entry['best']
    assert '| flat:length=2 | 1 |' in result.out
    # A second run reads every reference from the cache (references.jsonl) and runs nothing.
    cached = (out / 'references.jsonl').read_text()
    again = run(suite.main, '--headroom', '--families', 'flat:length=2',
                '--basic-test-seeds', '50', '--beam', '50', '--out', str(out), capsys=capsys)
    assert (out / 'references.jsonl').read_text() == cached
    assert '5/5 units already done' in again.err
    free = tmp_path / 'free'
    run(suite.main, '--families', 'flat:length=2', '--train-seeds', '1',
        '--basic-test-seeds', '5', '--learners', 'composed', '--modes', 'fresh',
        '--formulations', 'free', '--timing-map', '', '--quiet', '--cycle-policies', '',
        '--set', 'oracle.horizon=3', '--horizon', '3', '--out', str(free), capsys=capsys)
    lines = json.loads((free / 'suite.json').read_text())['summary']
    assert {r['formulation'] for r in lines} == {'free'}
    assert all(r['forbidden_footholds'] == 0 and r['goals'] == 1 for r in lines)


def test_eval_suite_curve_retrains_one_curve_and_keeps_the_others(tmp_path, monkeypatch):
    from hexapod_learner.tools import suite

    monkeypatch.setattr(suite, 'CURVES', (
        ('alg3_flat', 'stochastic', 'flat:length=2', 0, 2, 'suite'),
        ('alg2_flat', 'qlearning', 'flat:length=2', 0, 3, 'source')))
    monkeypatch.setattr(suite, 'LEARNER_SETTINGS',
                        {**suite.LEARNER_SETTINGS, 'stochastic.depth': 2})
    both = suite.curves(tmp_path, horizon=3, quiet=True)
    assert [entry['curve'] for entry in both] == ['alg3_flat', 'alg2_flat']
    stored = json.loads((tmp_path / 'curves.json').read_text())
    stored[1]['best_ratio'] = -1.0  # marks the entry that must survive the next run
    (tmp_path / 'curves.json').write_text(json.dumps(stored))
    (tmp_path / 'alg3_flat.csv').unlink()
    again = suite.curves(tmp_path, horizon=3, quiet=True, only=['alg3_flat'])
    assert [entry['curve'] for entry in again] == ['alg3_flat']
    assert (tmp_path / 'alg3_flat.csv').exists()
    merged = json.loads((tmp_path / 'curves.json').read_text())
    assert [entry['curve'] for entry in merged] == ['alg3_flat', 'alg2_flat']
    assert merged[1]['best_ratio'] == -1.0 and merged[0]['passes'] == 2


def test_safe_bench_compares_the_switch_off_and_on_in_one_run():
    from hexapod_learner.tools.safe_bench import render, safe_bench

    data = safe_bench(['holes:length=1.5'], [0, 1], ['rich'])
    assert [r['seed'] for r in data['terrains']] == [0, 1]
    line = data['summary'][0]
    assert line['terrains'] == 2 and line['on']['goal'] == 2
    # The switch's promise, on the walking model: no walk with it loses to the heuristic.
    assert line['on']['loses'] == 0 and line['on']['worst'] <= 0
    assert line['on']['rollout_stances'] > 0 and line['off']['rollout_stances'] == 0
    assert '| holes:length=1.5 | rich |' in render(data)
