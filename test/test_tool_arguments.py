"""Bad arguments of every tool: one clear line, a nonzero exit, no traceback, no work done.

The tools' ``main`` functions run in-process (each case is refused before any ROS or
training work starts); one subprocess per console script checks the same through the
installed entry point.
"""

import argparse
import doctest
import subprocess

import numpy as np
import pytest

from hexapod_msgs_py import arguments
from hexapod_planner.model import WalkingModel
from hexapod_terrain.generators import generate
from hexapod_terrain.grid import Pose2D, Terrain, TerrainError
from hexapod_terrain.walk_bounds import check_walk
from rosenv import VENV_BIN

TERRAIN = 'flat:length=2'


def _run_main(main, argv, capsys):
    """Return (exit code, stderr) of a tool's main; any other exception fails the test."""
    try:
        code = main(argv)
    except SystemExit as stop:
        code = stop.code
    return code, capsys.readouterr().err


def _one_error_line(stderr):
    lines = [line for line in stderr.splitlines()
             if line and not line.startswith(('usage:', ' '))]
    assert len(lines) == 1, stderr
    return lines[0]


def _evaluate():
    from hexapod_learner.tools.evaluate import main
    return main


def _train():
    from hexapod_learner.tools.train import main
    return main


def _launch(monkeypatch):
    import hexapod_sim.bringup.launcher as launcher
    # The launcher's own signal handlers would replace pytest's.
    monkeypatch.setattr(launcher, 'catch_stop_signals', lambda: None)
    return launcher.main


EVALUATE = [
    (['--json', '/no/such/folder/x.json'], 'the folder /no/such/folder does not exist'),
    (['--log', '/no/such/folder/x.jsonl'], 'the folder /no/such/folder does not exist'),
    (['--seeds', '5-1'], "the range '5-1' is empty"),
    (['--seeds', 'a-b'], 'expected N, A-B'),
    (['--max-steps', '0'], 'argument --max-steps: expected an integer >= 1'),
    (['--max-steps', '-5'], 'argument --max-steps: expected an integer >= 1'),
    (['--horizon', '0'], 'argument --horizon: expected an integer >= 1'),
    (['--goal-x', 'nan'], 'argument --goal-x: expected a finite number'),
    (['--goal-x', 'inf'], 'argument --goal-x: expected a finite number'),
    (['--start', 'nan,0.6,0'], 'argument --start'),
    (['--start', '9,9,0'], 'lies outside the map'),
    (['--terrain', 'minefield:density=4', '--start', '1.0,0.6,2.0'],
     'lies behind or beside the start'),
    (['--terrain', 'flat:resolution=1e-5'], 'outside the accepted'),
    (['--terrain', 'minefield:density=1e7'], 'mines asked for'),
    (['--goal-x', '0.1'], 'lies behind or beside the start'),
    # Issue 17 section 3.
    (['--seeds', '1-99999999999'], 'seeds must be <= 2147483647'),
    (['--seeds', '1-200000'], 'names more than 100,000 seeds'),
    (['--seed', '-1'], 'argument --seed: expected a seed in 0..2147483647'),
    (['--terrain', 'minefield:density=2,,,'], 'an empty item between commas'),
]


@pytest.mark.parametrize('argv,problem', EVALUATE, ids=[' '.join(c[0]) for c in EVALUATE])
def test_evaluate_refuses_bad_arguments(capsys, argv, problem):
    if '--terrain' not in argv:
        argv = ['--terrain', TERRAIN, *argv]
    code, stderr = _run_main(_evaluate(), ['--policies', 'heuristic', *argv], capsys)
    assert code == 2
    assert problem in _one_error_line(stderr)


TRAIN = [
    (['--passes', '0'], 'argument --passes: expected an integer >= 1'),
    (['--horizon', '0'], 'argument --horizon: expected an integer >= 1'),
    (['--family', '0'], 'argument --family: expected an integer >= 1'),
    (['--goal-x', 'nan'], 'argument --goal-x: expected a finite number'),
    (['--out', '/proc/x'], '/proc/x: cannot create the folder'),
    # Issue 17 section 3: outputs into missing folders are refused, never created silently.
    (['--out', '/no/such/parent/out'], 'the folder /no/such/parent does not exist'),
    (['--csv', '/no/such/folder/x.csv'], 'the folder /no/such/folder does not exist'),
    (['--plot', '/no/such/folder/x.png'], 'the folder /no/such/folder does not exist'),
    (['--terrain', 'minefield:density=2,,,'], 'an empty item between commas'),
    (['--terrain', 'flat:length=1e6'], 'more than the 4,000,000'),
    (['--start', '0.5,0.6,3.0'], 'lies behind or beside the start'),
]


@pytest.mark.parametrize('argv,problem', TRAIN, ids=[' '.join(c[0]) for c in TRAIN])
def test_train_refuses_bad_arguments(capsys, argv, problem):
    if '--terrain' not in argv:
        argv = ['--terrain', TERRAIN, *argv]
    code, stderr = _run_main(_train(), ['--quiet', *argv], capsys)
    assert code == 2
    assert problem in _one_error_line(stderr)


def test_a_malformed_learner_config_is_one_line(capsys, tmp_path):
    config = tmp_path / 'learner.yaml'
    config.write_text('learner_node:\n  ros__parameters: [\n')
    for main in (_train(), _evaluate()):
        code, stderr = _run_main(main, ['--terrain', TERRAIN, '--config', str(config)], capsys)
        assert code == 2
        assert 'learner.yaml: not valid YAML at line 3' in _one_error_line(stderr)


def test_train_refuses_a_table_that_is_a_folder_or_not_a_table(capsys, tmp_path):
    notes = tmp_path / 'corrupt.table'
    notes.write_text('my notes\n')
    for table, problem in ((tmp_path, 'is a folder'),
                           (notes, 'not a hexapod_learner table file')):
        code, stderr = _run_main(_train(), [
            '--quiet', '--passes', '1', '--terrain', TERRAIN, '--out', str(tmp_path / 'out'),
            '--table', str(table)], capsys)
        assert code == 2
        line = _one_error_line(stderr)
        assert problem in line and str(table) in line
    # Refused without --resume too, and never written over.
    assert notes.read_text() == 'my notes\n'
    assert not (tmp_path / 'out' / 'stochastic_passes.csv').exists()


def test_launcher_refuses_bad_arguments(capsys, monkeypatch, tmp_path):
    main = _launch(monkeypatch)
    existing = tmp_path / 'a_file'
    existing.write_text('x')
    broken = tmp_path / 'broken.yaml'
    broken.write_text('learner_node: [\n')
    no_learner = tmp_path / 'no_learner.yaml'
    no_learner.write_text('terrain_node:\n  ros__parameters: {}\n')
    cases = [
        (['--report', str(existing)], 'exists and is not a folder'),
        (['--report', '/proc/x'], 'cannot create the folder'),
        (['--params', str(broken)], 'not valid YAML at line 2'),
        (['--params', str(no_learner)], 'no learner_node: ros__parameters'),
        (['--params', str(tmp_path / 'gone.yaml')], 'does not exist'),
        (['--goal-x', 'nan'], 'argument --goal-x: expected a finite number'),
        (['--max-steps', '0'], 'argument --max-steps'),
        (['--pretrain-passes', '-1'], 'argument --pretrain-passes: expected an integer >= 0'),
        (['--timeout', '-1'], 'argument --timeout: expected a number > 0'),
        (['--startup-timeout', '0'], 'argument --startup-timeout'),
        (['--hold', '-2'], 'argument --hold'),
        (['--start', '1.0,0.6,2.0', '--terrain', 'minefield:density=4'], 'behind or beside'),
        (['--start', '9,9'], 'lies outside the map'),
        # Issue 17 section 3: found before any node starts.
        (['--params', str(broken), '--method', 'heuristic'], 'not valid YAML at line 2'),
        (['--params', str(broken), '--pretrain-passes', '0'], 'not valid YAML at line 2'),
        (['--max-steps', '99999999999999999999'], 'expected at most 1,000,000 steps'),
        (['--seed', '-1'], 'argument --seed: expected a seed in 0..2147483647'),
        (['--report', str(tmp_path / 'missing' / 'report')], 'does not exist'),
        (['--terrain', 'minefield:density=2,,,'], 'one key=value between each two commas'),
    ]
    for argv, problem in cases:
        report = [] if '--report' in argv else ['--report', str(tmp_path / 'report')]
        code, stderr = _run_main(main, ['--backend', 'kinematic', '--terrain', TERRAIN,
                                        *report, *argv], capsys)
        assert code == 2, argv
        assert problem in _one_error_line(stderr), argv
    assert existing.read_text() == 'x'
    assert not (tmp_path / 'missing').exists()


def test_each_console_script_gives_one_line_and_exit_2():
    for script, argv in (('hexapod_evaluate', ['--seeds', '5-1']),
                         ('hexapod_train', ['--passes', '-1']),
                         ('hexapod_launch', ['--timeout', '-1']),
                         ('hexapod_terrain_gen', ['flat', '-o', 'x.yaml', '--goal-x', 'inf'])):
        done = subprocess.run([str(VENV_BIN / script), *argv], capture_output=True, text=True,
                              timeout=60)
        assert done.returncode == 2, (script, done.stderr)
        assert 'Traceback' not in done.stderr
        _one_error_line(done.stderr)


def _terrain_gen():
    from hexapod_terrain.tools.terrain_gen import main
    return main


def _safety_audit():
    from hexapod_learner.tools.safety_audit import main
    return main


def _echo():
    from hexapod_msgs_py.echo import main
    return main


def test_terrain_gen_never_creates_a_missing_folder(capsys, tmp_path):
    for argv, problem in (
            (['flat', '-o', str(tmp_path / 'no' / 'x.yaml')], 'does not exist'),
            (['flat', '-o', str(tmp_path / 'x.yaml'), '--png', str(tmp_path / 'no' / 'x.png')],
             'does not exist'),
            (['minefield:density=2,,,', '-o', str(tmp_path / 'x.yaml')], 'empty item'),
            (['flat', '-o', str(tmp_path / 'x.yaml'), '--seed', '-1'], 'expected a seed')):
        code, stderr = _run_main(_terrain_gen(), argv, capsys)
        assert code == 2, argv
        assert problem in _one_error_line(stderr), argv
    assert list(tmp_path.iterdir()) == []


def test_safety_audit_refuses_a_start_without_its_terrain(capsys):
    for argv, problem in ((['--start', '1,1'], '--start: only with --terrain'),
                          (['--goal-x', '3'], '--goal-x: only with --terrain'),
                          (['--terrain', TERRAIN, '--start', '9,9,0'], 'lies outside the map'),
                          (['--seeds', '0-99999999999'], 'seeds must be <=')):
        code, stderr = _run_main(_safety_audit(), ['--steps', '1', *argv], capsys)
        assert code == 2, argv
        assert problem in _one_error_line(stderr), argv


def test_echo_refuses_a_bad_topic_name_and_a_bad_bag_with_exit_2(capsys, tmp_path):
    not_a_bag = tmp_path / 'notes.mcap'
    not_a_bag.write_text('my notes\n')
    for argv, problem in (
            (['/bad topic//'], 'is not a valid ROS topic name'),
            (['/hexapod//leg_state'], 'is not a valid ROS topic name'),
            (['/hexapod/leg_state/'], 'is not a valid ROS topic name'),
            (['/9lives'], 'is not a valid ROS topic name'),
            (['--bag', str(tmp_path / 'gone.mcap'), '/hexapod/leg_state'], 'gone.mcap'),
            (['--bag', str(not_a_bag), '/hexapod/leg_state'], 'notes.mcap')):
        code, stderr = _run_main(_echo(), argv, capsys)
        assert code == 2, argv
        assert problem in _one_error_line(stderr), argv
    assert arguments.topic_name('hexapod/leg_state') == '/hexapod/leg_state'


@pytest.mark.slow
def test_echo_says_that_it_waits_for_a_publisher(ros_domain):
    proc = subprocess.Popen([str(VENV_BIN / 'hexapod_echo'), '/notatopic'],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        line = proc.stderr.readline()
    finally:
        proc.terminate()
        rest = proc.communicate(timeout=20)[1]
    assert 'waiting for a publisher of /notatopic' in line and '--timeout' in line
    assert proc.returncode == 0, rest


# -- the shared argument types and the walk check ----------------------------------------------
def test_argument_types_accept_good_and_refuse_bad_values(tmp_path):
    assert arguments.positive_int('4') == 4
    assert arguments.non_negative_int('0') == 0
    assert arguments.positive_float('0.5') == 0.5
    assert arguments.non_negative_float('0') == 0.0
    assert arguments.seed_list('1,4-6') == [1, 4, 5, 6]
    assert arguments.output_file(str(tmp_path / 'x.json')) == tmp_path / 'x.json'
    for parse, text in ((arguments.positive_int, '0'), (arguments.positive_int, '1.5'),
                        (arguments.non_negative_int, '-1'), (arguments.finite_float, 'inf'),
                        (arguments.finite_float, 'x'), (arguments.positive_float, '0'),
                        (arguments.non_negative_float, '-0.1'), (arguments.seed_list, '-3'),
                        (arguments.seed_list, '9-2'), (arguments.output_file, str(tmp_path)),
                        (arguments.step_budget, '1000001'), (arguments.seed, '2147483648'),
                        (arguments.topic_name, 'a b'), (arguments.terrain_argument, 'x:a=1,'),
                        (arguments.output_folder, str(tmp_path / 'a' / 'b'))):
        with pytest.raises(argparse.ArgumentTypeError):
            parse(text)
    assert doctest.testmod(arguments).failed == 0


@pytest.mark.parametrize('start,goal,problem', [
    (Pose2D(9.0, 9.0, 0.0), None, 'lies outside the map'),
    (Pose2D(-0.5, 0.6, 0.0), None, 'lies outside the map'),
    (Pose2D(1.0, 0.6, 2.0), None, 'behind or beside'),
    (Pose2D(1.0, 0.6, -1.6), None, 'behind or beside'),
    (Pose2D(1.0, 0.6, 0.0), 0.5, 'behind or beside'),
    (Pose2D(1.0, 0.6, 0.0), float('inf'), 'not a finite x'),
    (Pose2D(float('nan'), 0.6, 0.0), None, 'not finite'),
])
def test_check_walk_refuses_a_walk_that_cannot_reach_the_goal(start, goal, problem):
    terrain = generate(TERRAIN).with_overrides(start=start, goal_x=goal)
    with pytest.raises(TerrainError, match=problem):
        check_walk(terrain)


def test_check_walk_accepts_the_generated_terrains():
    for spec in ('flat', 'minefield', 'mixed', 'stones'):
        check_walk(generate(spec))


@pytest.mark.parametrize('cells', [1, 2, 5, 10])
def test_a_map_smaller_than_the_robot_is_a_terrain_error_not_an_index_error(cells):
    terrain = Terrain(0.02, Pose2D(0.0, 0.0, 0.0), np.zeros((cells, cells)),
                      np.zeros((cells, cells)))
    with pytest.raises(TerrainError, match='no foothold'):
        WalkingModel(terrain).initial_state()


@pytest.mark.parametrize('start,goal', [
    (Pose2D(float('nan'), 0.6, 0.0), None), (Pose2D(1.0, float('nan'), 0.0), None),
    (Pose2D(1.0, 0.6, float('inf')), None), (None, float('inf')), (None, float('nan'))])
def test_a_non_finite_start_or_goal_is_a_terrain_error(start, goal):
    with pytest.raises(TerrainError, match='must be finite'):
        WalkingModel(generate(TERRAIN), start=start, goal_x=goal)


def test_a_start_off_the_map_is_a_terrain_error():
    with pytest.raises(TerrainError):
        WalkingModel(generate(TERRAIN), start=Pose2D(9.0, 9.0, 0.0)).initial_state()
