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

The preparation before the nodes start (the parameter file, the route, the pretraining)
is in :mod:`.pretraining`; the report and the printed summary in :mod:`.summary`.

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
from .pretraining import (graph_geometry, plan_walk_route, pretrain, pretrain_config, PRETRAINED,
                          read_params_file)
from .processes import catch_stop_signals, hold_stop_signals, Interrupted, NodeProcess, stop_all
from .summary import heuristic_only_steps, make_printer, print_summary, write_report
from .walk_log import StepLog
from ..execution.landing import backend_placement_tolerance

NODES = (
    ('terrain', 'hexapod_terrain.terrain_node'),
    ('planner', 'hexapod_planner.planner_node'),
    ('learner', 'hexapod_learner.learner_node'),
    ('sim', 'hexapod_sim.sim_node'),
)
#: The fifth node of a sensed walk (``--map sensed``): the map built from the sim's sensors.
MAPPING_NODE = ('mapping', 'hexapod_terrain.mapping_node')

#: Names of the split modules that callers used to import from here.
__all__ = ['build_parser', 'default_params_file', 'main', 'NODES', 'plan_walk_route',
           'pretrain', 'pretrain_config', 'PRETRAINED', 'print_summary', 'read_params_file',
           'run', 'WalkMonitor', 'write_report']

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
    parser.add_argument('--placement-tolerance', type=non_negative_float, default=None,
                        metavar='METRES',
                        help='kept beyond the safety margin for where the feet really land, '
                             'given to planner, learner and sim alike (default: the '
                             "backend's measured figure, docs/safety.md)")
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
    parser.add_argument('--no-picture', action='store_true',
                        help='skip the top-down picture of the walk (<report>/walk.png)')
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
    parser.add_argument('--map', choices=('known', 'sensed'), default='known',
                        help="'known': every node walks on the truth (full knowledge); "
                             "'sensed': the mapping node builds the map from the sim's mine "
                             'detector and depth sensor as the robot walks, and no controller '
                             'node reads the truth (a straight walk, no pretraining on the '
                             'truth: docs/sensing.md)')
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

    # The walking model must be the same in planner, learner and sim: one tolerance for all.
    tolerance = (backend_placement_tolerance(args.backend) if args.placement_tolerance is None
                 else args.placement_tolerance)
    sensed = args.map == 'sensed'
    mode = [f'map:={args.map}'] if sensed else []
    shared = [f'placement_tolerance:={tolerance}', *mode]
    if sensed and not args.straight:
        # The route planner would plan on the truth here, and the nodes on a partial map.
        make_printer()('hexapod_launch: --map sensed walks straight from the start pose '
                       '(routes on a sensed map are not in the graph yet)')
        args.straight = True
    overrides: dict[str, list[str]] = {
        'terrain': ([f'terrain:={json.dumps(args.terrain)}', f'seed:={args.seed}',
                     f'start:={json.dumps(args.start)}', *mode]
                    + ([f'goal_x:={args.goal_x}'] if args.goal_x is not None else [])),
        'mapping': [],
        'planner': shared,
        # The learner waits (auto_decide false) until the monitor listens, see _follow.
        'learner': [f'method:={canonical_name(args.method)}', 'auto_decide:=false', *shared],
        'sim': [f'backend:={args.backend}', f'max_steps:={args.max_steps}',
                f'gui:={"true" if args.gui else "false"}',
                f'follow_route:={"false" if args.straight else "true"}', *shared],
    }
    route = None
    if not args.straight:
        route = plan_walk_route(terrain, params_file, make_printer(),
                                placement_tolerance=tolerance)
        if route is None:
            return EXIT_NOT_REACHED
    if sensed and args.pretrain_passes > 0 and args.method in PRETRAINED:
        make_printer()('hexapod_launch: --map sensed: no pretraining (it would learn on the '
                       'truth); the learner starts with empty tables')
    elif report is not None and args.pretrain_passes > 0 and args.method in PRETRAINED:
        table = pretrain(terrain, args, report, params_file, make_printer(),
                         placement_tolerance=tolerance)
        overrides['learner'].append(f'table:={json.dumps(str(table))}')
    if report is not None and args.backend == 'pybullet' and not args.no_gif:
        frames = report / 'frames'
        frames.mkdir(exist_ok=True)
        overrides['sim'].append(f'frames_dir:={json.dumps(str(frames))}')

    printer = make_printer()
    processes = [NodeProcess(name, module,
                             ros_args=['--params-file', str(params_file),
                                       *sum((['-p', o] for o in overrides[name]), [])],
                             env=env, output=printer)
                 for name, module in (*NODES, *([MAPPING_NODE] if sensed else []))]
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
        printer(f'hexapod_launch: terrain {terrain.name!r}, {args.map} map, '
                f'backend {args.backend}, method {args.method}, '
                f'goal x = {terrain.goal_line_x():.2f} m, '
                f'max {args.max_steps} steps, placement tolerance {tolerance * 1000:g} mm; '
                f'parameters {params_file}')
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
    summary.update({'terrain': terrain.name, 'map': args.map, 'backend': args.backend,
                    'method': args.method,
                    'placement_tolerance': tolerance,
                    'goal_x': terrain.goal_line_x(), 'exit_code': code, 'node_exit_codes': exits,
                    'wall_time_s': round(time.monotonic() - started_at, 2)})
    if route is not None:
        summary['route'] = [[s.start.x, s.start.y, s.heading, s.length] for s in route.segments]
        summary['route_length'] = route.length
    summary['heuristic_only_steps'] = heuristic_only_steps(
        terrain, args.max_steps, route, graph_geometry(params_file, 'planner_node', tolerance))
    if report is not None:
        write_report(report, terrain, log, summary, gif=not args.no_gif,
                     picture=not args.no_picture, printer=printer)
    print_summary(summary, report, printer)
    return code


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
