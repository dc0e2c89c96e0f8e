"""The sweep runner: results independent of workers and order, resumable, Ray off the graph."""

import json
import subprocess
import sys

import pytest

from hexapod_learner.tools import sweep
from hexapod_learner.tools.sweep import (read_results, run_sweep, sweep_exit, SweepError,
                                         SweepOptions, Unit, unit_seed, without_timings)
from tool_env import pure_env

CALLS: list[str] = []


def square_unit(*, name: str, value: int) -> dict:
    CALLS.append(name)
    if value < 0:
        raise ValueError('negative')
    if value == 99:
        raise KeyboardInterrupt
    return {'square': value * value, 'seed': unit_seed(name), 'seconds': 0.1 * value}


def shared_unit(shared: dict, *, value: int) -> int:
    return shared['offset'] + value


def units(values):
    return [Unit(f'u{k}', {'name': f'u{k}', 'value': v}) for k, v in enumerate(values)]


QUIET = SweepOptions(progress=False)


def test_results_come_back_in_the_units_order_and_are_recorded(tmp_path):
    path = tmp_path / 'units.jsonl'
    found = run_sweep(square_unit, units([3, 1, 2]), path=path, options=QUIET)
    assert list(found) == ['u0', 'u1', 'u2']
    assert [found[k]['square'] for k in found] == [9, 1, 4]
    assert read_results(path) == found
    assert run_sweep(shared_unit, [Unit('a', {'value': 2})], path=None, options=QUIET,
                     shared={'offset': 40}) == {'a': 42}


def test_an_interrupted_sweep_resumes_without_running_a_finished_unit_again(tmp_path):
    path = tmp_path / 'units.jsonl'
    CALLS.clear()
    with pytest.raises(KeyboardInterrupt):
        run_sweep(square_unit, units([1, 2, 99, 4]), path=path, options=QUIET)
    assert set(read_results(path)) == {'u0', 'u1'}
    # A kill in the middle of a write leaves a torn last line: it is dropped, not an error.
    with open(path, 'a') as stream:
        stream.write('{"key": "u3", "resu')
    CALLS.clear()
    found = run_sweep(square_unit, units([1, 2, 3, 4]),
                      path=path, options=SweepOptions(resume=True, progress=False))
    assert CALLS == ['u2', 'u3']
    assert [found[k]['square'] for k in found] == [1, 4, 9, 16]
    assert all(json.loads(line) for line in path.read_text().splitlines())
    # Without --resume the file starts anew.
    CALLS.clear()
    run_sweep(square_unit, units([5]), path=path, options=QUIET)
    assert CALLS == ['u0'] and set(read_results(path)) == {'u0'}


def test_a_failing_unit_is_named_and_the_finished_ones_stay(tmp_path):
    path = tmp_path / 'units.jsonl'
    with pytest.raises(SweepError, match='unit u1 failed: ValueError: negative'):
        run_sweep(square_unit, units([2, -1, 3]), path=path, options=QUIET)
    assert set(read_results(path)) == {'u0'}
    path.write_text('not json\n{"key": "u0", "result": 1}\n')
    with pytest.raises(SweepError, match='not a sweep record'):
        run_sweep(square_unit, units([2]), path=path,
                  options=SweepOptions(resume=True, progress=False))
    with pytest.raises(SweepError, match='not unique'):
        run_sweep(square_unit, [Unit('a', {}), Unit('a', {})], path=None, options=QUIET)


def test_seeds_come_from_coordinates_and_timings_can_be_left_out():
    assert unit_seed('ditches', 5200) == unit_seed('ditches', 5200)
    assert unit_seed('ditches', 5200) != unit_seed('ditches', 5201)
    assert without_timings({'a': [{'seconds': 1.0, 'steps': 3}], 'time_median': 2}) == {
        'a': [{'steps': 3}]}


def test_one_worker_never_imports_ray(tmp_path):
    code = ('import sys; sys.modules["ray"] = None\n'
            'from hexapod_learner.tools.sweep import run_sweep, SweepOptions, Unit\n'
            'from hexapod_learner.tools.suite import walk\n'
            f'run_sweep(dict, [Unit("a", {{"x": 1}}), Unit("b", {{"y": 2}})],\n'
            f'          path={str(tmp_path / "u")!r},\n'
            '          options=SweepOptions(workers=1, progress=False))\n')
    subprocess.run([sys.executable, '-c', code], check=True, timeout=60)


def test_the_nodes_and_the_launcher_import_without_ray_or_optuna():
    code = ('import sys\n'
            'sys.modules["ray"] = None; sys.modules["optuna"] = None\n'
            'import hexapod_terrain.terrain_node, hexapod_planner.planner_node\n'
            'import hexapod_learner.learner_node, hexapod_sim.sim_node\n'
            'import hexapod_sim.recording.recorder_node, hexapod_sim.bringup.launcher\n')
    subprocess.run([sys.executable, '-c', code], check=True, timeout=120)


def test_worker_count_and_address_options(monkeypatch):
    parser = __import__('argparse').ArgumentParser()
    sweep.add_sweep_arguments(parser)
    monkeypatch.delenv('RAY_ADDRESS', raising=False)
    options = SweepOptions.from_args(parser.parse_args(['--workers', '1']))
    assert not options.uses_ray and options.address is None
    monkeypatch.setenv('RAY_ADDRESS', '127.0.0.1:6379')
    options = SweepOptions.from_args(parser.parse_args(['--workers', '1']))
    assert options.uses_ray and options.address == '127.0.0.1:6379'
    assert parser.parse_args([]).workers == sweep.default_workers() >= 1


SUITE = ['--families', 'flat:length=2', '--train-seeds', '1', '--basic-test-seeds', '5-6',
         '--learners', 'tmap,q3', '--modes', 'frozen,online,fresh', '--formulations', 'source',
         '--timing-map', '', '--quiet', '--cycle-policies', 'heuristic',
         '--set', 'stochastic.depth=2', '--horizon', '3']


def _suite_json(out):
    document = json.loads((out / 'suite.json').read_text())
    return json.dumps(without_timings(document), sort_keys=True)


@pytest.mark.slow
def test_a_sweep_on_one_and_on_two_ray_workers_writes_the_same_json(tmp_path, pure):
    # One worker in this process (no Ray: what the tool does with --workers 1), two on a
    # Ray instance the tool's process starts. Two test seeds: each sweep has at least one
    # unit per worker (training and oracle walks 4, walks 2), finishing in either order.
    from hexapod_learner.tools.suite import main

    assert main([*SUITE, '--workers', '1', '--out', str(tmp_path / 'one')]) == 0
    subprocess.run([sys.executable, '-m', 'hexapod_learner.tools.suite', *SUITE,
                    '--workers', '2', '--out', str(tmp_path / 'two')],
                   check=True, timeout=300, env=pure_env(RAY_ADDRESS=''), capture_output=True)
    one = _suite_json(tmp_path / 'one')
    assert one == _suite_json(tmp_path / 'two')
    assert '"policy": "stochastic"' in one


def test_a_failed_or_interrupted_sweep_says_why_and_exits_1_or_130(capsys):
    assert sweep_exit('tool', SweepError('unit x failed'), 'hint') == 1
    assert capsys.readouterr().err == 'tool: unit x failed\n'
    assert sweep_exit('tool', KeyboardInterrupt(), 'run again with --resume') == 130
    assert capsys.readouterr().err == 'tool: interrupted; run again with --resume\n'
