"""Subprocess smoke tests of hexapod_train, hexapod_evaluate and hexapod_bench on tiny budgets."""

import csv
import json
import os
import subprocess
import sys

import pytest

from tool_env import pure_env

TERRAIN = 'minefield:length=2.5,density=2'
PURE = pure_env()


def run(*args, timeout=120, env=PURE):
    # In-process sweeps: Ray's start-up would cost seconds per tool run (test_sweep.py runs
    # one sweep on Ray).
    sweeps = args[0].rsplit('.', 1)[-1] in ('train', 'evaluate', 'suite')
    result = subprocess.run([sys.executable, '-m', *args, *(['--workers', '1'] if sweeps else [])],
                            capture_output=True, text=True, timeout=timeout, env=env)
    assert result.returncode == 0, result.stderr[-3000:]
    return result


@pytest.mark.parametrize('method', ['q3', 'q', 'tmap'])
def test_train_writes_table_csv_and_curve(tmp_path, method):
    out = tmp_path / 'out'
    result = run('hexapod_learner.tools.train', '--method', method, '--passes', '4', '--terrain',
                 TERRAIN, '--seed', '1', '--out', str(out), '--set', 'stochastic.depth=3')
    files = sorted(p.name for p in out.iterdir())
    assert len(files) == 3 and any(f.endswith('.table') for f in files)
    rows = list(csv.DictReader(open(next(out.glob('*.csv')))))
    assert len(rows) == 4 and float(rows[0]['oracle_distance']) > 0
    png = next(out.glob('*.png')).read_bytes()
    assert png.startswith(b'\x89PNG')
    assert 'first pass at >= 95%' in result.stdout
    # Resume from the table just written.
    run('hexapod_learner.tools.train', '--method', method, '--passes', '1', '--terrain', TERRAIN,
        '--seed', '1', '--out', str(out), '--resume', '--quiet', '--no-oracle')


def test_train_refuses_a_foreign_table(tmp_path):
    bad = tmp_path / 'bad.table'
    bad.write_text('hello\n')
    result = subprocess.run([sys.executable, '-m', 'hexapod_learner.tools.train', '--passes', '1',
                             '--terrain', TERRAIN, '--table', str(bad), '--resume', '--quiet',
                             '--out', str(tmp_path)], capture_output=True, text=True,
                            timeout=120)
    assert result.returncode == 2 and 'bad.table' in result.stderr
    assert bad.read_text() == 'hello\n'


def test_evaluate_prints_json_and_log(tmp_path):
    out = tmp_path / 'results.json'
    log = tmp_path / 'steps.jsonl'
    table = tmp_path / 'q3.table'
    run('hexapod_learner.tools.train', '--passes', '2', '--terrain', TERRAIN,
        '--out', str(tmp_path), '--table', str(table), '--quiet', '--set', 'stochastic.depth=2')
    result = run('hexapod_learner.tools.evaluate', '--policies',
                 'heuristic,tmap,q,composed,tripod,random,oracle', '--terrain', TERRAIN,
                 '--terrain', 'flat:length=2', '--json', str(out), '--log', str(log),
                 '--table', str(table), '--max-steps', '30', '--cycles',
                 '--set', 'stochastic.depth=2', '--set', 'oracle.horizon=4', '--horizon', '4')
    assert 'ratio' in result.stdout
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


def test_evaluate_refuses_an_unknown_policy():
    result = subprocess.run([sys.executable, '-m', 'hexapod_learner.tools.evaluate', '--policies',
                             'sarsa'], capture_output=True, text=True, timeout=60)
    assert result.returncode == 2 and 'unknown policy' in result.stderr


def test_bench_prints_figures():
    result = run('hexapod_learner.tools.bench', '--terrain', 'flat:length=2', '--states', '30',
                 '--repeats', '1', '--passes', '2')
    assert 'T-map hit' in result.stdout and 'transitions' in result.stdout


@pytest.mark.slow
def test_bench_times_decisions_with_every_stance_evaluation(tmp_path):
    figures = tmp_path / 'decision_bench.json'
    result = run('hexapod_learner.tools.bench', '--decisions', 'minefield:length=2,density=2',
                 '--seeds', '3', '--passes', '1', '--figures', str(figures),
                 env=dict(os.environ))  # the compiled path too, as users run it
    assert 'reference ms' in result.stdout and '1 of 1' in result.stdout  # same decisions
    data = json.loads(figures.read_text())
    assert data['measured']['command'].startswith('bench.py --decisions')
    from hexapod_learner.tools.bench import render_decisions
    assert render_decisions(data) in result.stdout
    row = data['terrains'][0]
    assert row['reference_steps'] == row['fast_steps'] and row['same_decisions']
    from hexapod_planner import jit
    if jit.enabled():
        assert data['paths'] == ['reference', 'fast', 'compiled']
        assert row['compiled_steps'] == row['reference_steps'] and 'compiled ms' in result.stdout


def test_bench_refuses_bad_seeds():
    result = subprocess.run([sys.executable, '-m', 'hexapod_learner.tools.bench', '--decisions',
                             'flat', '--seeds', 'x'], capture_output=True, text=True, timeout=60)
    assert result.returncode == 2 and '--seeds' in result.stderr.splitlines()[-1]


def test_train_family_takes_terrain_files(tmp_path):
    files = []
    for seed in (1, 2):
        path = tmp_path / f'mf{seed}.yaml'
        run('hexapod_terrain.tools.terrain_gen', TERRAIN, '--seed', str(seed), '-o', str(path))
        files += ['--family', str(path)]
    out = tmp_path / 'out'
    run('hexapod_learner.tools.train', '--method', 'tmap', '--passes', '4', *files, '--out',
        str(out), '--quiet')
    rows = list(csv.DictReader(open(out / 'tmap_passes.csv')))
    assert [row['terrain'] for row in rows[:2]] != [rows[0]['terrain']] * 2  # both terrains
    assert len({row['terrain'] for row in rows}) == 2


def test_eval_suite_writes_json_markdown_and_picture(tmp_path):
    out = tmp_path / 'suite'
    result = run('hexapod_learner.tools.suite', '--families', 'flat:length=2',
                 '--train-seeds', '1', '--basic-test-seeds', '5', '--learners', 'tmap,q3',
                 '--modes', 'frozen,fresh',
                 '--formulations', 'source,rich', '--timing-map', '', '--quiet',
                 '--cycle-policies', 'heuristic,q3', '--set', 'stochastic.depth=2',
                 '--set', 'oracle.horizon=3', '--horizon', '3', '--out', str(out))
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
    assert '| flat:length=2 | source | tmap | frozen |' in result.stdout
    assert (out / 'suite.png').read_bytes().startswith(b'\x89PNG')
    combined = tmp_path / 'combined'
    run('hexapod_learner.tools.suite', '--combine', str(out / 'suite.json'),
        '--out', str(combined))
    assert json.loads((combined / 'suite.json').read_text())['summary'] == lines


def test_eval_suite_headroom_and_the_free_formulation(tmp_path):
    out = tmp_path / 'headroom'
    result = run('hexapod_learner.tools.suite', '--headroom', '--families', 'flat:length=2',
                 '--basic-test-seeds', '50', '--beam', '50', '--quiet', '--out', str(out))
    table = json.loads((out / 'references.json').read_text())
    entry = table['flat:length=2/50']
    steps = [entry[name] for name in ('rh11', 'rh15', 'block11', 'block15', 'beam')]
    assert None not in steps and entry['best'] == min(steps)
    # Every reference is a walk, so none can take fewer steps than the proven bound.
    assert 1 <= entry['lower_bound'] <= entry['best']
    assert '| flat:length=2 | 1 |' in result.stdout
    # A second run reads every reference from the cache (references.jsonl) and runs nothing.
    cached = (out / 'references.jsonl').read_text()
    again = run('hexapod_learner.tools.suite', '--headroom', '--families', 'flat:length=2',
                '--basic-test-seeds', '50', '--beam', '50', '--out', str(out))
    assert (out / 'references.jsonl').read_text() == cached
    assert '5/5 units already done' in again.stderr
    suite = tmp_path / 'free'
    run('hexapod_learner.tools.suite', '--families', 'flat:length=2', '--train-seeds', '1',
        '--basic-test-seeds', '5', '--learners', 'composed', '--modes', 'fresh',
        '--formulations', 'free', '--timing-map', '', '--quiet', '--cycle-policies', '',
        '--set', 'oracle.horizon=3', '--horizon', '3', '--out', str(suite))
    lines = json.loads((suite / 'suite.json').read_text())['summary']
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
