"""``hexapod_graph_bench``: the node graph's decision round trip and step rate, beside a baseline.

Three measurements, each with its nodes started as separate processes (as the launcher does)
in one ROS domain with localhost discovery:

* **baseline** -- a plain rclpy echo node republishes what it receives; the bench's own node
  publishes a leg-state-sized ``DiagnosticArray`` on the step-loop QoS and times the echo.
  This is what the DDS transport and rclpy cost on this machine for one hop there and back,
  so the figures below can be read against it on another machine;
* **decision round trip** -- the learner node alone (no planner): the bench's node publishes
  the terrain and then, one at a time, the leg state of each stance of a walk over it (the
  next stance is the model's result of the learner's decision), and times each from the
  leg state's publication to the reception of the decision that answers it (median, 99th
  percentile).  Target: median under 5 ms;
* **graph steps per second** -- the four nodes with the kinematic backend on a long generated
  minefield; the bench switches the learner's ``auto_decide`` on (as the launcher does) and
  times the executed step outcomes it receives.  Target: at least 50 steps/s.

Prints figures; asserts nothing.  The domain is ``--domain-id``, else ``ROS_DOMAIN_ID``, else
one free id of 1..101 held with the same lock files as the workspace's tests.  ``--json FILE``
also writes the figures, each round trip beside the echo baseline of the same run as a
ratio (issue 20's targets: the heuristic's round trip at most 1.5 x the echo, the kinematic
graph at least 100 steps/s with the heuristic), with a ``measured`` record (date, machine,
command) and the renderer of the docs block (:func:`render_figures`)::

    hexapod_graph_bench --json docs/figures/graph_bench.json
"""

from __future__ import annotations

import argparse
from dataclasses import dataclass
import datetime
import json
import math
import os
from pathlib import Path
import shlex
import statistics
import sys
import threading
import time
from typing import Any, Callable, Sequence

from hexapod_msgs_py.arguments import output_file
from hexapod_msgs_py.node_tools import claim_domain_id, default_discovery_environment
from ..bringup.launcher import default_params_file, NODES
from ..bringup.processes import die_with_parent, NodeProcess, stop_all

#: Topics of the baseline echo (not part of the workspace's wire table).
PING_TOPIC = '/graph_bench/ping'
PONG_TOPIC = '/graph_bench/pong'

DEFAULT_DECISION_TERRAIN = 'minefield:length=4.0,density=4'
DEFAULT_STEPS_TERRAIN = 'minefield:length=12.0,density=4'


@dataclass(frozen=True)
class RoundTrips:
    """Round-trip times of one measurement, seconds."""

    samples: tuple[float, ...]
    #: Sent but never answered within the timeout.
    lost: int = 0

    @property
    def median(self) -> float:
        """The median round trip."""
        return statistics.median(self.samples) if self.samples else math.nan

    def percentile(self, q: float) -> float:
        """Return the percentile ``q`` (0..100) of the samples, nearest rank."""
        if not self.samples:
            return math.nan
        ordered = sorted(self.samples)
        rank = max(1, math.ceil(q / 100.0 * len(ordered)))
        return ordered[rank - 1]


@dataclass(frozen=True)
class StepRate:
    """Executed steps of a walk and the time they took."""

    steps: int
    #: From the first executed outcome received to the last one, seconds.
    seconds: float
    #: From switching auto_decide on to the last executed outcome, seconds.
    seconds_from_start: float
    ended: str
    #: Body advance summed over the executed steps, metres.
    distance: float = math.nan

    @property
    def per_second(self) -> float:
        """Steps per second between the first and the last executed outcome."""
        return (self.steps - 1) / self.seconds if self.steps > 1 and self.seconds > 0 else math.nan


# -- the bench's own node ---------------------------------------------------------------------

class Probe:
    """The bench's node on its own Context, spun by a background thread."""

    def __init__(self, domain_id: int) -> None:
        """Create the node and start spinning it."""
        import rclpy
        from rclpy.context import Context
        from rclpy.executors import SingleThreadedExecutor

        self.context = Context()
        rclpy.init(context=self.context, domain_id=domain_id)
        self.node = rclpy.create_node('graph_bench', context=self.context,
                                      start_parameter_services=False)
        self.executor = SingleThreadedExecutor(context=self.context)
        self.executor.add_node(self.node)
        self._spinner = threading.Thread(target=self._spin, daemon=True)
        self._spinner.start()

    def _spin(self) -> None:
        while self.context.ok():
            try:
                self.executor.spin_once(timeout_sec=0.05)
            except Exception:  # noqa: BLE001 - the context went down while spinning
                if not self.context.ok():
                    break
                raise

    def close(self) -> None:
        """Stop spinning and destroy the node."""
        self.context.try_shutdown()
        self._spinner.join(timeout=2.0)
        self.executor.shutdown()
        self.node.destroy_node()


def wait_until(predicate: Callable[[], bool], timeout: float) -> bool:
    """Sleep-poll ``predicate`` (the probe spins in its thread); return whether it held."""
    end = time.monotonic() + timeout
    while not predicate():
        if time.monotonic() > end:
            return False
        time.sleep(0.001)
    return True


class Waiter:
    """Thread-safe ``key -> arrival time`` with a wait for one key."""

    def __init__(self) -> None:
        """Start empty."""
        self.arrived: dict[Any, float] = {}
        self.condition = threading.Condition()

    def put(self, key: Any) -> None:
        """Record the arrival of ``key`` now."""
        now = time.perf_counter()
        with self.condition:
            self.arrived.setdefault(key, now)
            self.condition.notify_all()

    def wait(self, key: Any, timeout: float) -> float | None:
        """Return the arrival time of ``key``, waiting up to ``timeout`` seconds for it."""
        with self.condition:
            self.condition.wait_for(lambda: key in self.arrived, timeout)
            return self.arrived.get(key)


def time_round_trips(send: Callable[[int], Any], waiter: Waiter, *, samples: int,
                     warmup: int, timeout: float = 2.0,
                     after: Callable[[int], None] | None = None) -> RoundTrips:
    """Send ``warmup + samples`` messages one at a time; time each until its answer is back.

    ``send(index)`` publishes message ``index`` and returns the key its answer arrives under;
    ``after(index)`` runs once the answer is in (or lost), outside the timed span.
    """
    times, lost = [], 0
    for index in range(warmup + samples):
        begin = time.perf_counter()
        arrived = waiter.wait(send(index), timeout)
        if arrived is None:
            lost += index >= warmup
        elif index >= warmup:
            times.append(arrived - begin)
        if after is not None:
            after(index)
    return RoundTrips(tuple(times), lost)


# -- the measurements -------------------------------------------------------------------------

def leg_state_message(model: Any, state: Any, *, step: int, stamp_ns: int) -> Any:
    """Return the leg state message the planner would publish for a model stance."""
    from hexapod_msgs_py.conversions import leg_state_to_msg
    from hexapod_msgs_py.domain import LegState
    p, r = model.leg_state(state)
    pose = model.body_pose(state)
    return leg_state_to_msg(LegState(step=step, stamp_ns=stamp_ns, p=p, r=r,
                                     feet=model.feet_points(state),
                                     body=(pose.x, pose.y, pose.yaw)))


def bench_echo(probe: Probe, env: dict[str, str], message: Any, *, samples: int,
               warmup: int) -> RoundTrips:
    """Time a plain rclpy echo node's round trip with ``message`` (the baseline)."""
    from diagnostic_msgs.msg import DiagnosticArray

    from hexapod_msgs_py.qos import step_qos
    waiter = Waiter()
    probe.node.create_subscription(DiagnosticArray, PONG_TOPIC,
                                   lambda msg: waiter.put(msg.header.stamp.nanosec),
                                   step_qos())
    publisher = probe.node.create_publisher(DiagnosticArray, PING_TOPIC, step_qos())
    echo = NodeProcess('echo', 'hexapod_sim.benchmarks.graph_bench', env=env,
                       output=lambda line: None)
    _start_with_args(echo, ['--echo-node'])
    try:
        if not wait_until(lambda: publisher.get_subscription_count() > 0
                          and probe.node.count_publishers(PONG_TOPIC) > 0, 30.0):
            return RoundTrips((), samples)

        def send(index: int) -> int:
            message.header.stamp.sec, message.header.stamp.nanosec = 1, index
            publisher.publish(message)
            return index
        return time_round_trips(send, waiter, samples=samples, warmup=warmup)
    finally:
        stop_all([echo])


def _start_with_args(proc: NodeProcess, args: Sequence[str]) -> None:
    """Start ``python -m module ARGS`` (no ``--ros-args``) for the baseline echo node."""
    import subprocess
    proc.process = subprocess.Popen(
        [sys.executable, '-u', '-m', proc.module, *args], stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL, stdin=subprocess.DEVNULL, env=proc.env,
        start_new_session=True, preexec_fn=die_with_parent())


def bench_decisions(probe: Probe, env: dict[str, str], *, terrain_spec: str, seed: int,
                    method: str, samples: int, warmup: int, params_file: Path,
                    printer: Callable[[str], None]) -> RoundTrips:
    """Time leg state -> decision through a running learner node fed by the bench."""
    from diagnostic_msgs.msg import DiagnosticArray

    from hexapod_msgs_py import names
    from hexapod_msgs_py.conversions import gait_decision_from_msg
    from hexapod_msgs_py.legs import action_to_index
    from hexapod_msgs_py.qos import qos_for_topic
    from hexapod_planner.model import WalkingModel
    from hexapod_terrain.generators import generate
    from hexapod_terrain.messages import publish_terrain

    terrain = generate(terrain_spec, seed=seed)
    model = WalkingModel(terrain)
    waiter = Waiter()
    decisions: dict[int, Any] = {}

    def on_decision(msg: Any) -> None:
        decision = gait_decision_from_msg(msg)
        decisions[decision.stamp_ns] = decision
        waiter.put(decision.stamp_ns)
    probe.node.create_subscription(DiagnosticArray, names.GAIT_DECISION_TOPIC, on_decision,
                                   qos_for_topic(names.GAIT_DECISION_TOPIC))
    latched = publish_terrain(probe.node, terrain, stamp_ns=1)  # noqa: F841 (kept alive)
    states = probe.node.create_publisher(DiagnosticArray, names.LEG_STATE_TOPIC,
                                         qos_for_topic(names.LEG_STATE_TOPIC))
    learner = NodeProcess('learner', 'hexapod_learner.learner_node', env=env,
                          ros_args=['--params-file', str(params_file), '-p', f'method:={method}'],
                          output=lambda line: None)
    learner.start()
    walk = {'state': model.initial_state(), 'walks': 1}

    def send(index: int) -> int:
        # Stamps grow with the index, so that the learner takes every state as a new stance.
        stamp_ns = 1_000_001 + index
        states.publish(leg_state_message(model, walk['state'], step=index + 1,
                                         stamp_ns=stamp_ns))
        return stamp_ns

    def advance(index: int) -> None:
        decision = decisions.get(1_000_001 + index)
        state = walk['state']
        if decision is not None:
            transition = model.step(state, action_to_index(decision.lift))
            state = transition.next_state
        if decision is None or model.is_goal(state) or model.is_deadlock(state):
            state, walk['walks'] = model.initial_state(), walk['walks'] + 1
        walk['state'] = state

    try:
        if not wait_until(lambda: states.get_subscription_count() > 0
                          and probe.node.count_publishers(names.GAIT_DECISION_TOPIC) > 0, 30.0):
            return RoundTrips((), samples)
        # The first decision (step 0) also waits for the learner to take in the terrain.
        waiter.wait(send(-1), 30.0)
        trips = time_round_trips(send, waiter, samples=samples, warmup=warmup, after=advance)
        printer(f'  ({samples} stances of {walk["walks"]} walk(s) over {terrain.name}, '
                f'method {method})')
        return trips
    finally:
        stop_all([learner])


def bench_steps(probe: Probe, env: dict[str, str], *, terrain_spec: str, seed: int,
                method: str, max_steps: int, params_file: Path,
                timeout: float = 120.0) -> StepRate:
    """Walk the whole graph with the kinematic backend; time the executed steps."""
    from diagnostic_msgs.msg import DiagnosticArray
    from rcl_interfaces.srv import SetParameters
    from rclpy.parameter import Parameter

    from hexapod_msgs_py import names
    from hexapod_msgs_py.conversions import step_outcome_from_msg
    from hexapod_msgs_py.qos import qos_for_topic

    arrivals: dict[int, float] = {}
    advances: dict[int, float] = {}
    state_seen = threading.Event()
    ended: list[str] = []

    def on_outcome(msg: Any) -> None:
        now = time.perf_counter()
        outcome = step_outcome_from_msg(msg)
        if outcome.executed:
            arrivals.setdefault(outcome.step, now)
            advances[outcome.step] = outcome.body_advance
        if outcome.extras.get('walk_ended'):
            ended.append(outcome.extras['walk_ended'])
    probe.node.create_subscription(DiagnosticArray, names.STEP_OUTCOME_TOPIC, on_outcome,
                                   qos_for_topic(names.STEP_OUTCOME_TOPIC))
    probe.node.create_subscription(DiagnosticArray, names.LEG_STATE_TOPIC,
                                   lambda msg: state_seen.set(),
                                   qos_for_topic(names.LEG_STATE_TOPIC))
    overrides = {
        'terrain': [f'terrain:={terrain_spec}', f'seed:={seed}'],
        'planner': [],
        'learner': [f'method:={method}', 'auto_decide:=false'],
        'sim': ['backend:=kinematic', f'max_steps:={max_steps}'],
    }
    processes = [NodeProcess(name, module, env=env, output=lambda line: None,
                             ros_args=['--params-file', str(params_file),
                                       *sum((['-p', o] for o in overrides[name]), [])])
                 for name, module in NODES]
    for proc in processes:
        proc.start()
    try:
        client = probe.node.create_client(SetParameters, '/learner_node/set_parameters')
        if not (state_seen.wait(60.0) and client.wait_for_service(timeout_sec=30.0)):
            return StepRate(0, math.nan, math.nan, 'the graph did not come up')
        started = time.perf_counter()
        client.call_async(SetParameters.Request(
            parameters=[Parameter('auto_decide', value=True).to_parameter_msg()]))
        wait_until(lambda: bool(ended), timeout)
        time.sleep(0.2)
    finally:
        stop_all(processes)
    if not arrivals:
        return StepRate(0, math.nan, math.nan, ended[0] if ended else 'no step executed')
    first, last = min(arrivals.values()), max(arrivals.values())
    return StepRate(len(arrivals), last - first, last - started,
                    ended[0] if ended else 'timed out', sum(advances.values()))


# -- the baseline echo node -------------------------------------------------------------------

def run_echo_node() -> int:
    """Run the baseline echo: republish every ping on the pong topic, nothing else."""
    import rclpy
    from diagnostic_msgs.msg import DiagnosticArray
    from rclpy.executors import ExternalShutdownException

    from hexapod_msgs_py.qos import step_qos
    default_discovery_environment()
    rclpy.init()
    node = rclpy.create_node('graph_bench_echo')
    publisher = node.create_publisher(DiagnosticArray, PONG_TOPIC, step_qos())
    node.create_subscription(DiagnosticArray, PING_TOPIC, publisher.publish, step_qos())
    try:
        rclpy.spin(node)
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    finally:
        node.destroy_node()
        rclpy.try_shutdown()
    return 0


# -- command line -----------------------------------------------------------------------------

def build_parser() -> argparse.ArgumentParser:
    """Return the command line of the bench."""
    parser = argparse.ArgumentParser(
        prog='hexapod_graph_bench', description=__doc__.split('\n\n')[0],
        formatter_class=argparse.ArgumentDefaultsHelpFormatter)
    parser.add_argument('--samples', type=int, default=400, help='timed round trips each')
    parser.add_argument('--warmup', type=int, default=30, help='untimed round trips first')
    parser.add_argument('--methods', nargs='+', default=['heuristic', 'composed'],
                        help='learner methods of the decision round trip')
    parser.add_argument('--decision-terrain', default=DEFAULT_DECISION_TERRAIN,
                        help='generator spec of the terrain the decisions are made on')
    parser.add_argument('--steps-terrain', default=DEFAULT_STEPS_TERRAIN,
                        help='generator spec of the terrain the graph walks')
    parser.add_argument('--steps-methods', nargs='+', default=['composed', 'heuristic'],
                        help='learner methods of the graph walk')
    parser.add_argument('--max-steps', type=int, default=200, help='step budget of the walk')
    parser.add_argument('--walks', type=int, default=3,
                        help='walks per method; the median rate is printed')
    parser.add_argument('--seed', type=int, default=7, help='seed of the generated terrains')
    parser.add_argument('--params', default=None, help='parameter file of the four nodes')
    parser.add_argument('--domain-id', type=int, default=None, help='ROS domain to run in')
    parser.add_argument('--json', type=output_file, default=None, metavar='FILE',
                        help='also write the figures as JSON (docs/figures/graph_bench.json)')
    parser.add_argument('--echo-node', action='store_true', help=argparse.SUPPRESS)
    return parser


def _ms(seconds: float) -> str:
    return f'{seconds * 1000:8.2f} ms'


def _print_trips(printer: Callable[[str], None], label: str, trips: RoundTrips) -> None:
    lost = f', {trips.lost} lost' if trips.lost else ''
    printer(f'{label:<38} median {_ms(trips.median)}   p99 {_ms(trips.percentile(99))}   '
            f'max {_ms(max(trips.samples) if trips.samples else math.nan)}   '
            f'(n={len(trips.samples)}{lost})')


#: Issue 20's targets: round trip against the echo (heuristic), graph steps/s (heuristic).
TARGET_ECHO_RATIO, TARGET_STEPS_PER_SECOND = 1.5, 100.0


def _trip_figures(trips: RoundTrips, baseline: RoundTrips | None = None) -> dict[str, Any]:
    figures = {'median_ms': round(trips.median * 1000, 3),
               'p99_ms': round(trips.percentile(99) * 1000, 3), 'samples': len(trips.samples),
               'lost': trips.lost}
    if baseline is not None and baseline.median > 0:
        figures['ratio_to_echo'] = round(trips.median / baseline.median, 3)
    return figures


def render_figures(data: dict) -> str:
    """Return the markdown of a graph_bench.json: the round trips and the step rates."""
    lines = ['| measurement | median | p99 | x echo |', '| --- | --- | --- | --- |']
    for label, figures in data['round_trips'].items():
        ratio = figures.get('ratio_to_echo', 1.0)
        lines.append(f'| {label} | {figures["median_ms"]:.2f} ms | {figures["p99_ms"]:.2f} ms '
                     f'| {ratio:.2f} |')
    lines += ['', '| graph walk (kinematic) | steps/s (median) | walks |', '| --- | --- | --- |']
    for method, figures in data['steps_per_second'].items():
        walks = ', '.join(f'{rate:.1f}' for rate in figures['walks'])
        lines.append(f'| {method} | {figures["median"]:.1f} | {walks} |')
    measured, targets = data['measured'], data['targets']
    lines += ['', f"Targets: the heuristic's round trip at most {targets['echo_ratio']} x the "
              f"echo, at least {targets['steps_per_second']:.0f} steps/s with the heuristic. "
              f"Measured {measured['date']} on {measured['machine']} with "
              f"`{measured['command']}`."]
    return '\n'.join(lines)


def main(argv: Sequence[str] | None = None) -> int:
    """Run the three measurements and print the figures."""
    args = build_parser().parse_args(argv)
    command = ' '.join(['hexapod_graph_bench',
                        *map(shlex.quote, sys.argv[1:] if argv is None else argv)])
    if args.echo_node:
        return run_echo_node()
    lock = None
    if args.domain_id is not None:
        domain_id = args.domain_id
    elif os.environ.get('ROS_DOMAIN_ID'):
        domain_id = int(os.environ['ROS_DOMAIN_ID'])
    else:
        lock = claim_domain_id(os.getpid() * 7)
        domain_id = lock.domain_id
    env = default_discovery_environment(dict(os.environ))
    env.update(ROS_DOMAIN_ID=str(domain_id), PYTHONUNBUFFERED='1')
    os.environ.update(ROS_DOMAIN_ID=str(domain_id),
                      ROS_AUTOMATIC_DISCOVERY_RANGE=env['ROS_AUTOMATIC_DISCOVERY_RANGE'])
    params_file = Path(args.params) if args.params else default_params_file()

    def printer(line: str) -> None:
        print(line, flush=True)
    printer(f'hexapod_graph_bench: ROS domain {domain_id}, {os.cpu_count()} cores, nodes as '
            f'separate processes; targets: heuristic decision <= {TARGET_ECHO_RATIO} x the echo, '
            f'>= {TARGET_STEPS_PER_SECOND:.0f} steps/s with the heuristic')

    def measure(bench: Callable[..., Any], **kwargs: Any) -> Any:
        # A fresh node per measurement: no subscription or latched publisher of an earlier
        # one (a leg state history, say) reaches the next measurement's nodes.
        probe = Probe(domain_id)
        try:
            return bench(probe, env, **kwargs)
        finally:
            probe.close()

    try:
        from hexapod_planner.model import WalkingModel
        from hexapod_terrain.generators import generate
        model = WalkingModel(generate(args.decision_terrain, seed=args.seed))
        message = leg_state_message(model, model.initial_state(), step=0, stamp_ns=1)
        printer(f'round trips (one at a time, {args.samples} timed after {args.warmup} warm-up):')
        baseline = measure(bench_echo, message=message, samples=args.samples,
                           warmup=args.warmup)
        _print_trips(printer, 'baseline: plain rclpy echo node', baseline)
        figures: dict[str, Any] = {
            'round_trips': {'plain rclpy echo': _trip_figures(baseline)},
            'steps_per_second': {},
            'targets': {'echo_ratio': TARGET_ECHO_RATIO,
                        'steps_per_second': TARGET_STEPS_PER_SECOND}}
        for method in args.methods:
            trips = measure(bench_decisions, terrain_spec=args.decision_terrain,
                            seed=args.seed, method=method, samples=args.samples,
                            warmup=args.warmup, params_file=params_file, printer=printer)
            figures['round_trips'][f'leg state -> decision ({method})'] = _trip_figures(
                trips, baseline)
            ratio = trips.median / baseline.median if baseline.median > 0 else math.nan
            _print_trips(printer, f'leg state -> decision ({method})', trips)
            printer(f'{"":38} {ratio:.2f} x the echo (target <= {TARGET_ECHO_RATIO})')
        printer('graph walk, kinematic backend (terrain, planner, learner, sim):')
        for method in args.steps_methods:
            rates = [measure(bench_steps, terrain_spec=args.steps_terrain, seed=args.seed,
                             method=method, max_steps=args.max_steps, params_file=params_file)
                     for _ in range(max(1, args.walks))]
            rate = sorted(rates, key=lambda r: (math.isnan(r.per_second), r.per_second))[
                (len(rates) - 1) // 2]
            spread = ', '.join(f'{r.per_second:.1f}' for r in rates)
            figures['steps_per_second'][method] = {
                'median': round(rate.per_second, 2),
                'walks': [round(r.per_second, 2) for r in rates], 'steps': rate.steps}
            printer(f'  {method:<10} {rate.per_second:8.1f} steps/s   median of {len(rates)} '
                    f'walks ({spread}); {rate.steps} steps in {rate.seconds:.2f} s, '
                    f'{rate.seconds_from_start:.2f} s from the start signal, '
                    f'{rate.distance:.2f} m walked, {rate.ended}')
        if args.json is not None:
            from hexapod_terrain.files import machine_description, write_text_atomic
            measured = {'date': datetime.datetime.now(datetime.timezone.utc).isoformat(
                timespec='seconds'), 'machine': machine_description(), 'command': command}
            figures = {'measured': measured,
                       'renderer': 'hexapod_sim.benchmarks.graph_bench:render_figures',
                       **figures}
            write_text_atomic(args.json, json.dumps(figures, indent=2) + '\n')
            printer(f'hexapod_graph_bench: figures written to {args.json}')
    finally:
        if lock is not None:
            lock.release()
    return 0


if __name__ == '__main__':
    sys.exit(main())
