"""``hexapod_launch``: start the whole graph, walk, report, and shut everything down cleanly.

The plain-Python launcher for machines without ``ros2 launch`` (the pip-installed ROS): it
starts the terrain, planner, learner and sim nodes as separate processes with one parameter
file, prefixes their output, waits for the graph to come up, follows the walk (steps,
distance, method, margin), and at the goal, at a deadlock, after ``--max-steps`` or on
Ctrl-C stops every node.  It then writes the report folder: the step log (JSON lines), a
summary, a top-down picture of the walk, the learning curve and an animated GIF.

By default the robot walks a planned route (straight segments, turns in place between
them; the planner node latches it on /hexapod/route and the sim node follows it); the
launcher plans it first itself and stops before the walk when there is no route.
``--straight`` walks one straight line from the start pose instead.

Exit codes: 0 goal reached; 1 walk ended without reaching the goal (deadlock, step budget,
refused decisions); 2 bad arguments; 3 a node failed or the graph did not come up;
130 interrupted by SIGINT (Ctrl-C), 143 by SIGTERM, 129 by SIGHUP: each stops the nodes
and writes the report (during the pretraining it just stops).
"""

from __future__ import annotations

import argparse
import json
import math
import os
from pathlib import Path
import sys
import threading
import time
from typing import Any, Sequence

from hexapod_msgs_py.arguments import (finite_float, non_negative_float, non_negative_int,
                                       output_folder_problem, positive_float, seed,
                                       step_budget, terrain_argument)
from hexapod_msgs_py.node_tools import default_discovery_environment
from .processes import catch_stop_signals, hold_stop_signals, Interrupted, NodeProcess, stop_all
from .walk_log import StepLog

NODES = (
    ('terrain', 'hexapod_terrain.terrain_node'),
    ('planner', 'hexapod_planner.planner_node'),
    ('learner', 'hexapod_learner.learner_node'),
    ('sim', 'hexapod_sim.sim_node'),
)

#: Methods whose Q-table the launcher trains before the walk.
PRETRAINED = ('composed', 'q', 'q3')

EXIT_GOAL, EXIT_NOT_REACHED, EXIT_USAGE, EXIT_NODE_FAILED, EXIT_INTERRUPTED = 0, 1, 2, 3, 130


def default_params_file() -> Path:
    """Return the graph's parameter file: installed share/ (colcon) or the source tree (pip)."""
    try:
        from ament_index_python.packages import get_package_share_directory
        installed = Path(get_package_share_directory('hexapod_sim')) / 'config' / 'hexapod.yaml'
        if installed.exists():
            return installed
    except (ImportError, LookupError, ValueError, OSError):
        pass  # not installed by colcon (the pip environment): use the source tree's
    return Path(__file__).resolve().parents[2] / 'config' / 'hexapod.yaml'


def build_parser() -> argparse.ArgumentParser:
    """Return the command line of the launcher."""
    parser = argparse.ArgumentParser(
        prog='hexapod_launch', description=__doc__.split('\n\n')[1].replace('\n', ' '),
        epilog=__doc__.split('\n\n')[2].replace('\n', ' '),
        formatter_class=argparse.ArgumentDefaultsHelpFormatter)
    parser.add_argument('--terrain', type=terrain_argument, default='',
                        help='map_server YAML file or generator spec; '
                             "'' = the embedded mixed course")
    parser.add_argument('--seed', type=seed, default=7, help='seed of a generated terrain')
    parser.add_argument('--start', default='', help="start pose override 'X,Y,YAW'")
    parser.add_argument('--goal-x', type=finite_float, default=None,
                        help='goal line override (m)')
    parser.add_argument('--backend', choices=('pybullet', 'kinematic'), default='pybullet')
    parser.add_argument('--method', choices=('composed', 'heuristic', 'tmap', 'q', 'q3'),
                        default='composed', help='gait decision method of the learner')
    parser.add_argument('--max-steps', type=step_budget, default=200,
                        help='step budget of the walk')
    parser.add_argument('--gui', action='store_true', help='open the PyBullet GUI window')
    parser.add_argument('--report', default='report',
                        help='report folder ("" for none); created if missing, only in a '
                             'folder that exists')
    parser.add_argument('--params', default=None, help='parameter file of the four nodes')
    parser.add_argument('--pretrain-passes', type=non_negative_int, default=150,
                        help='Q-learning passes on the terrain model before the walk (0: none)')
    parser.add_argument('--no-gif', action='store_true', help='skip the animated GIF')
    parser.add_argument('--no-record', action='store_true',
                        help='do not record the topics into <report>/walk.mcap')
    parser.add_argument('--timeout', type=positive_float, default=900.0,
                        help='wall-clock limit (s)')
    parser.add_argument('--hold', type=non_negative_float, default=0.0,
                        help='keep the nodes up this long after the walk ends (s), e.g. to '
                             'inspect the latched topics with hexapod_echo')
    parser.add_argument('--straight', action='store_true',
                        help='walk one straight line from the start pose (default: walk the '
                             'planned route, turning in place where its segments meet)')
    parser.add_argument('--startup-timeout', type=positive_float, default=60.0,
                        help='how long the graph may take to come up (s)')
    return parser


class WalkMonitor:
    """The launcher's own node: follows the step loop and feeds the step log."""

    def __init__(self, log: StepLog, printer: Any, context: Any) -> None:
        """Subscribe to leg state, decisions and outcomes, in the launcher's own context."""
        from diagnostic_msgs.msg import DiagnosticArray
        from rclpy.node import Node

        from hexapod_msgs_py import names
        from hexapod_msgs_py.qos import qos_for_topic

        self.node = Node('hexapod_launch_monitor', context=context)
        self.log = log
        self.printer = printer
        self.lock = threading.Lock()
        self.last_event = time.monotonic()
        self.ended = threading.Event()
        self.started = threading.Event()
        self.start_client = None
        self.end_reason = ''
        for topic, callback in ((names.LEG_STATE_TOPIC, self._on_state),
                                (names.GAIT_DECISION_TOPIC, self._on_decision),
                                (names.STEP_OUTCOME_TOPIC, self._on_outcome)):
            # The publishers keep only the latest stance; the monitor logs every one, so its
            # own queue must hold what arrives between two spins.
            qos = qos_for_topic(topic)
            qos.depth = max(qos.depth, 100)
            self.node.create_subscription(DiagnosticArray, topic, callback, qos)

    def _convert(self, fn: Any, msg: Any) -> Any:
        try:
            return fn(msg)
        except ValueError as error:
            self.node.get_logger().warning(f'monitor dropped a message: {error}')
            return None

    def _on_state(self, msg: Any) -> None:
        from hexapod_msgs_py.conversions import leg_state_from_msg
        state = self._convert(leg_state_from_msg, msg)
        if state is not None:
            with self.lock:
                self._show(self.log.add_state(state))
            self.started.set()

    def _on_decision(self, msg: Any) -> None:
        from hexapod_msgs_py.conversions import gait_decision_from_msg
        decision = self._convert(gait_decision_from_msg, msg)
        if decision is not None:
            with self.lock:
                self._show(self.log.add_decision(decision))

    def _on_outcome(self, msg: Any) -> None:
        from hexapod_msgs_py.conversions import step_outcome_from_msg
        outcome = self._convert(step_outcome_from_msg, msg)
        if outcome is None:
            return
        with self.lock:
            self._show(self.log.add_outcome(outcome))
            self.last_event = time.monotonic()
        if outcome.reached_goal or outcome.deadlock or outcome.extras.get('walk_ended'):
            self.end_reason = outcome.extras.get('walk_ended', '')
            self.ended.set()

    def _show(self, records: list[dict[str, Any]]) -> None:
        for record in records:
            d, o = record['decision'], record['outcome']
            body = (record['state'] or {}).get('body') or (math.nan,)
            status = 'ok' if o['executed'] else f'REFUSED ({o["reason"]})'
            self.printer(f'step {record["step"]:4d}  x {body[0]:5.2f} m  {d["action"]:<10s} '
                         f'by {d["method"]:<9s}  advance {o["body_advance"]:5.3f} m  '
                         f'margin {o["margin"]:6.3f} m  {status}')


def run(args: argparse.Namespace) -> int:
    """Run the graph for one walk; return the exit code."""
    import rclpy
    from rclpy.executors import SingleThreadedExecutor

    env = default_discovery_environment(dict(os.environ))
    report = Path(args.report) if args.report else None
    problem = output_folder_problem(report) if report is not None else ''
    if problem:
        print(f'hexapod_launch: --report {problem}', file=sys.stderr)
        return EXIT_USAGE
    params_file = Path(args.params) if args.params else default_params_file()
    if not params_file.is_file():
        print(f'hexapod_launch: parameter file {params_file} does not exist', file=sys.stderr)
        return EXIT_USAGE
    try:
        read_params_file(params_file)
    except ValueError as error:
        print(f'hexapod_launch: {error}', file=sys.stderr)
        return EXIT_USAGE
    from hexapod_terrain.generators import default_terrain_path, load_terrain_arg
    from hexapod_terrain.grid import Pose2D
    from hexapod_learner.factory import canonical_name
    from hexapod_terrain.walk_bounds import check_walk
    try:
        if report is not None and args.pretrain_passes > 0 and args.method in PRETRAINED:
            pretrain_config(params_file)
        start = Pose2D.parse(args.start) if args.start else None
        terrain = load_terrain_arg(args.terrain or str(default_terrain_path()), start=start,
                                   goal_x=args.goal_x, seed=args.seed)
        check_walk(terrain)
    except (ValueError, OSError) as error:
        print(f'hexapod_launch: {error}', file=sys.stderr)
        return EXIT_USAGE

    overrides: dict[str, list[str]] = {
        'terrain': ([f'terrain:={json.dumps(args.terrain)}', f'seed:={args.seed}',
                     f'start:={json.dumps(args.start)}']
                    + ([f'goal_x:={args.goal_x}'] if args.goal_x is not None else [])),
        'planner': [],
        # The learner waits (auto_decide false) until the monitor listens, see _follow.
        'learner': [f'method:={canonical_name(args.method)}', 'auto_decide:=false'],
        'sim': [f'backend:={args.backend}', f'max_steps:={args.max_steps}',
                f'gui:={"true" if args.gui else "false"}',
                f'follow_route:={"false" if args.straight else "true"}'],
    }
    route = None
    if not args.straight:
        route = plan_walk_route(terrain, params_file, _printer())
        if route is None:
            return EXIT_NOT_REACHED
    if report is not None and args.pretrain_passes > 0 and args.method in PRETRAINED:
        table = pretrain(terrain, args, report, params_file, _printer())
        overrides['learner'].append(f'table:={json.dumps(str(table))}')
    if report is not None and args.backend == 'pybullet' and not args.no_gif:
        frames = report / 'frames'
        frames.mkdir(exist_ok=True)
        overrides['sim'].append(f'frames_dir:={json.dumps(str(frames))}')

    printer = _printer()
    processes = [NodeProcess(name, module,
                             ros_args=['--params-file', str(params_file),
                                       *sum((['-p', o] for o in overrides[name]), [])],
                             env=env, output=printer)
                 for name, module in NODES]
    log_stream = open(report / 'steps.jsonl', 'w') if report is not None else None
    log = StepLog(log_stream)
    context = rclpy.context.Context()
    os.environ.update({k: v for k, v in env.items() if k.startswith('ROS_')})
    rclpy.init(context=context)
    code = EXIT_NOT_REACHED
    started_at = time.monotonic()
    monitor = recorder = None
    walked = False
    try:
        monitor = WalkMonitor(log, printer, context)
        executor = SingleThreadedExecutor(context=context)
        executor.add_node(monitor.node)
        if report is not None and not args.no_record:
            from ..recording.recorder_node import attach_recorder
            recorder = attach_recorder(executor, context, str(report / 'walk.mcap'))
        spinner = threading.Thread(target=_spin, args=(executor, context), daemon=True)
        spinner.start()
        for proc in processes:
            proc.start()
        printer(f'hexapod_launch: terrain {terrain.name!r}, backend {args.backend}, '
                f'method {args.method}, goal x = {terrain.goal_line_x():.2f} m, '
                f'max {args.max_steps} steps; parameters {params_file}')
        code = _follow(monitor, processes, args, started_at, printer, recorder)
        walked = True
        if args.hold > 0:
            printer(f'hexapod_launch: holding the graph up for {args.hold:.0f} s')
            time.sleep(args.hold)
    except KeyboardInterrupt as stop:
        hold_stop_signals()  # at once: a second signal must not cut the shutdown short
        signal_name = getattr(stop, 'signal_name', 'SIGINT')
        if walked:
            # Only the --hold was cut short: the walk's own result stands.
            printer(f'hexapod_launch: {signal_name} during --hold, stopping the nodes')
        else:
            code = getattr(stop, 'code', EXIT_INTERRUPTED)
            printer(f'hexapod_launch: interrupted ({signal_name}), stopping the nodes')
    finally:
        hold_stop_signals()
        exits = stop_all(processes)
        if recorder is not None:
            printer(f'hexapod_launch: {recorder.close()}')
        if monitor is not None:
            with monitor.lock:
                monitor._show(log.close())
            monitor.node.destroy_node()
        rclpy.try_shutdown(context=context)
        if log_stream is not None:
            log_stream.close()
    summary = log.summary.as_dict()
    summary.update({'terrain': terrain.name, 'backend': args.backend, 'method': args.method,
                    'goal_x': terrain.goal_line_x(), 'exit_code': code, 'node_exit_codes': exits,
                    'wall_time_s': round(time.monotonic() - started_at, 2)})
    if route is not None:
        summary['route'] = [[s.start.x, s.start.y, s.heading, s.length] for s in route.segments]
        summary['route_length'] = route.length
    summary['heuristic_only_steps'] = _heuristic_only_steps(terrain, args.max_steps, route)
    if report is not None:
        write_report(report, terrain, log, summary, gif=not args.no_gif, printer=printer)
    print_summary(summary, report, printer)
    return code


def plan_walk_route(terrain: Any, params_file: Path, printer: Any) -> Any:
    """Plan the walk's route with the graph's geometry; print it, or why there is none."""
    from hexapod_planner.geometry import load_geometry
    from hexapod_planner.route import NoRouteError, plan_route

    section = read_params_file(params_file).get('planner_node') or {}
    geometry = load_geometry((section.get('ros__parameters') or {}).get('geometry_file', ''))
    try:
        route = plan_route(terrain, geometry)
    except NoRouteError as error:
        printer(f'hexapod_launch: {error}; the walk does not start')
        return None
    straight = terrain.goal_line_x() - terrain.start_pose().x
    turns = ', '.join(f'{math.degrees(t):+.0f} deg at ({s.start.x:.2f}, {s.start.y:.2f})'
                      for t, s in zip(route.turns, route.segments[1:]))
    printer(f'hexapod_launch: route of {len(route.segments)} segment(s), {route.length:.2f} m '
            f'({route.length / straight:.2f} x the straight line), planned in '
            f'{route.info.get("seconds", 0.0):.2f} s; turns: {turns or "none"}')
    return route


def _spin(executor: Any, context: Any) -> None:
    while context.ok():
        try:
            executor.spin_once(timeout_sec=0.1)
        except Exception:  # noqa: BLE001 - the context went down under us: stop spinning
            if not context.ok():
                break
            raise


def _start_walk(monitor: WalkMonitor, recorder: Any = None) -> bool:
    """Switch the learner's auto_decide on once the monitor (and recorder) hear the step loop."""
    from rcl_interfaces.srv import SetParameters
    from rclpy.parameter import Parameter

    from hexapod_msgs_py import names
    node = monitor.node
    topics = (names.LEG_STATE_TOPIC, names.GAIT_DECISION_TOPIC, names.STEP_OUTCOME_TOPIC)
    if not monitor.started.is_set() or any(node.count_publishers(t) == 0 for t in topics):
        return False
    # The recording starts with the walk: a fast walk would otherwise be half over before the
    # recorder has found the state topics, which replay only their latest message.
    recorded = topics + (names.FOOTHOLDS_TOPIC, names.ADMISSIBLE_ACTIONS_TOPIC)
    if recorder is not None and not all(recorder.records(t) for t in recorded):
        return False
    if monitor.start_client is None:
        monitor.start_client = node.create_client(SetParameters, '/learner_node/set_parameters')
    if not monitor.start_client.service_is_ready():
        return False
    monitor.start_client.call_async(SetParameters.Request(
        parameters=[Parameter('auto_decide', value=True).to_parameter_msg()]))
    return True


def _follow(monitor: WalkMonitor, processes: Sequence[NodeProcess], args: argparse.Namespace,
            started_at: float, printer: Any, recorder: Any = None) -> int:
    """Start the walk once the graph is up, wait for it to end; return the exit code."""
    walking = False
    while True:
        time.sleep(0.1)
        if not walking and _start_walk(monitor, recorder):
            walking = True
            printer('hexapod_launch: graph up, walking')
        dead = [p for p in processes if not p.running]
        if dead:
            printer(f'hexapod_launch: node {dead[0].name} exited with code {dead[0].returncode}')
            return EXIT_NODE_FAILED
        now = time.monotonic()
        if not monitor.started.is_set() and now - started_at > args.startup_timeout:
            printer(f'hexapod_launch: the graph did not come up within '
                    f'{args.startup_timeout:.0f} s')
            return EXIT_NODE_FAILED
        with monitor.lock:
            summary = monitor.log.summary
            steps, refused = summary.steps, summary.refused
        if summary.reached_goal:
            printer('hexapod_launch: goal reached')
            return EXIT_GOAL
        if summary.deadlock or (monitor.ended.is_set() and not monitor.end_reason):
            printer('hexapod_launch: deadlock, no admissible step moves the robot')
            return EXIT_NOT_REACHED
        if monitor.ended.is_set() and steps < args.max_steps:
            printer(f'hexapod_launch: the walk ended: {monitor.end_reason}')
            return EXIT_NOT_REACHED
        if steps >= args.max_steps:
            printer(f'hexapod_launch: step budget of {args.max_steps} steps used up')
            return EXIT_NOT_REACHED
        if refused >= 20:
            printer('hexapod_launch: 20 decisions refused by the interlock, stopping')
            return EXIT_NOT_REACHED
        if now - started_at > args.timeout:
            printer(f'hexapod_launch: wall-clock limit of {args.timeout:.0f} s reached')
            return EXIT_NOT_REACHED


def read_params_file(params_file: Path) -> dict:
    """Return the parameter file as a mapping of node sections (ValueError: why not)."""
    import yaml

    from hexapod_terrain.files import yaml_error_place

    try:
        document = yaml.safe_load(params_file.read_text(encoding='utf-8'))
    except (OSError, UnicodeDecodeError) as error:
        raise ValueError(f'parameter file {params_file}: cannot read it: {error}') from None
    except yaml.YAMLError as error:
        raise ValueError(f'parameter file {params_file}: not valid YAML'
                         f'{yaml_error_place(error)}') from None
    if not isinstance(document, dict) or not all(
            isinstance(section, dict) for section in document.values()):
        raise ValueError(f'parameter file {params_file}: expected node sections '
                         '(NODE: ros__parameters: ...), as ros2 run --params-file reads')
    return document


def pretrain_config(params_file: Path) -> Any:
    """Return the LearnerConfig of the file's ``learner_node`` section (ValueError: why not)."""
    from hexapod_learner.learner_core import learner_config

    document = read_params_file(params_file)
    section = document.get('learner_node') if isinstance(document, dict) else None
    values = section.get('ros__parameters') if isinstance(section, dict) else None
    if not isinstance(values, dict):
        raise ValueError(f'parameter file {params_file}: no learner_node: ros__parameters: '
                         'mapping (the pretraining reads the learner configuration there)')
    try:
        return learner_config(values)
    except (TypeError, ValueError) as error:
        raise ValueError(f'parameter file {params_file}: learner_node: {error}') from None


def pretrain(terrain: Any, args: argparse.Namespace, report: Path, params_file: Path,
             printer: Any) -> Path | None:
    """Train Q on the terrain model before the walk; write the curve; return the table.

    Each learner's table is trained by the learner that will use it: Alg. 3 (model
    explorations eleven steps deep) and Alg. 2 by themselves, the composed controller by its
    own Alg. 3 learner, with its exploration settings (a table trained with eleven-step
    explorations misled its four-step ones: 40 straight steps against 38 without
    pretraining on the walking model of the default course).  The passes start from stances spread
    along the course (the table key, ``(p, r)``, does not depend on where the robot is), so
    the Q-table has seen the complex stretches too.
    """
    from hexapod_learner.factory import make_policy, save_policy_tables
    from hexapod_learner.tools.train import plot_learning_curve, train, write_csv
    from hexapod_planner.model import WalkingModel
    from hexapod_terrain.grid import Pose2D, TerrainError

    config = pretrain_config(params_file)
    if args.method == 'composed':
        policy = make_policy('composed', config, seed=args.seed, learning=True).learner
    else:
        policy = make_policy('qlearning' if args.method == 'q' else 'stochastic', config,
                             seed=args.seed)
    start = terrain.start_pose()
    length = terrain.goal_line_x() - start.x
    models = []
    for fraction in (0.0, 0.2, 0.4, 0.55, 0.7, 0.85):
        pose = Pose2D(start.x + fraction * length, start.y, start.yaw)
        try:
            model = WalkingModel(terrain, start=pose)
            model.initial_state()
        except TerrainError:
            continue  # no stable stance there: skip that start
        models.append((f'x={pose.x:.1f}', model))
    printer(f'hexapod_launch: pretraining {policy.name} for {args.pretrain_passes} passes from '
            f'{len(models)} stances along the course')
    last = {'t': 0.0}

    def show(result: Any) -> None:
        if time.monotonic() - last['t'] > 2.0 or result.index == args.pretrain_passes:
            last['t'] = time.monotonic()
            printer(f'  pass {result.index:4d}/{args.pretrain_passes}  {result.terrain:>7s}  '
                    f'greedy {result.greedy_distance:5.2f} m  '
                    f'oracle {result.oracle_distance:5.2f} m')
    results = train(policy, models, passes=args.pretrain_passes, on_pass=show)
    write_csv(report / 'learning_curve.csv', results)
    plot_learning_curve(report / 'learning_curve.png', results,
                        title=f'{policy.name} (pretraining for {args.method}) on {terrain.name}')
    table = report / 'tables.hexq'
    save_policy_tables(table, policy, models[0][1], meta={'pretrain_passes': args.pretrain_passes})
    return table


def write_report(report: Path, terrain: Any, log: StepLog, summary: dict, *, gif: bool,
                 printer: Any) -> None:
    """Write the summary, the top-down walk picture and the GIF into the report folder."""
    from ..physics.camera import write_gif, write_topdown
    (report / 'summary.json').write_text(json.dumps(summary, indent=2, default=str) + '\n')
    footholds, trail = [], []
    for record in log.records:
        state = record['state']
        if state is not None and state['body'] is not None:
            trail.append(state['body'][:2])
        if record['outcome']['executed']:
            for leg, point in enumerate(record['outcome']['actual_footholds'].values()):
                if record['decision']['lift'][list(record['decision']['lift'])[leg]]:
                    footholds.append((point[0], point[1], leg))
    try:
        turns = (f', {summary["turns"]} turns in {summary["turn_steps"]} steps'
                 if summary.get('turns') else '')
        write_topdown(terrain, report / 'walk.png', footholds=footholds, trail=trail,
                      title=f'{terrain.name}: {summary["steps"]} steps{turns}, '
                            f'{summary["forbidden_footholds"]} forbidden footholds',
                      route=summary.get('route'))
    except Exception as error:  # noqa: BLE001 - a picture must not hide the walk's result
        printer(f'hexapod_launch: could not draw the walk: {error}')
    frames = sorted((report / 'frames').glob('*.png')) if (report / 'frames').is_dir() else []
    if gif and frames:
        import imageio.v3 as iio
        step = max(1, len(frames) // 300)
        write_gif([iio.imread(f) for f in frames[::step]], report / 'walk.gif', fps=8)


def _heuristic_only_steps(terrain: Any, max_steps: int, route: Any = None) -> int | None:
    """Return the straight steps of a heuristic-only walk of the course (the walking model)."""
    from hexapod_learner.episode import heuristic_steps
    try:
        if route is not None and len(route.segments) > 1:
            from hexapod_learner.policies.heuristic import HeuristicPolicy
            from hexapod_learner.route_episode import run_route_episode
            walked = run_route_episode(route, HeuristicPolicy(), terrain=terrain,
                                       max_steps=max_steps)
            return walked.steps if walked.reached_goal else None
        return heuristic_steps(terrain, max_steps=max_steps)
    except ValueError:  # a start the model cannot stand on: nothing to compare with
        return None


def print_summary(summary: dict, report: Path | None, printer: Any) -> None:
    """Print the short summary of the walk."""
    outcome = ('reached the goal' if summary['reached_goal'] else
               'deadlocked' if summary['deadlock'] else 'did not reach the goal')
    margin = summary['min_margin']
    printer(f'summary: {outcome} in {summary["steps"]} steps, {summary["distance"]:.2f} m walked, '
            f'{summary["forbidden_footholds"]} forbidden footholds, {summary["refused"]} refused '
            f'decisions, minimum margin {margin if margin is None else round(margin, 3)} m, '
            f'methods {summary["methods"]}')
    if summary.get('heuristic_only_steps') is not None:
        printer(f'steps: this walk {summary["steps"]}, a heuristic-only walk of the same course '
                f'{summary["heuristic_only_steps"]} (walking model)')
    if report is not None:
        made = [name for name in ('steps.jsonl', 'summary.json', 'walk.png', 'learning_curve.png',
                                  'walk.gif', 'tables.hexq', 'walk.mcap')
                if (report / name).exists()]
        printer(f'report: {report}/ ({", ".join(made)})')


def _printer() -> Any:
    lock = threading.Lock()

    def emit(line: str) -> None:
        with lock:
            print(line, flush=True)
    return emit


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of ``hexapod_launch``."""
    args = build_parser().parse_args(argv)
    catch_stop_signals()
    try:
        return run(args)
    except Interrupted as stop:
        # Before the nodes started (the pretraining): nothing to stop, no walk to report.
        print(f'hexapod_launch: interrupted ({stop.signal_name}) before the walk started',
              file=sys.stderr)
        return stop.code


if __name__ == '__main__':
    raise SystemExit(main())
