"""The soaks of the walk epochs: plain starts that reach the goal, resets that never stall.

``python -m hexapod_sim.benchmarks.soak`` runs, with the four nodes as separate processes
started like ``ros2 run`` with the shared ``--params-file hexapod.yaml`` (kinematic backend,
default course) in one ROS domain with localhost discovery:

* **starts** -- ``--starts`` times (default 20): start the four nodes, wait for the walk to
  end, stop them; a start counts when the walk ends with ``goal reached``;
* **resets** -- one graph, ``--resets`` times (default 60): call ``/hexapod/reset_episode``
  while the walk runs (a random moment within the first ``--reset-window`` seconds of each
  walk) and wait for the restarted walk's next executed step; a reset that is not followed
  by a step of its walk epoch within ``--stall-timeout`` seconds is a stall.

Writes the figures to ``--out`` (default docs/figures/soak.json, with the ``measured`` block
of the docs tool), prints them, and shows progress on stderr.  Asserts nothing.
"""

from __future__ import annotations

import argparse
from datetime import datetime, timezone
import json
import os
from pathlib import Path
import random
import sys
import threading
import time
from typing import Any, Callable, Sequence

from hexapod_msgs_py.node_tools import claim_domain_id, default_discovery_environment
from hexapod_terrain.files import machine_description
from .graph_bench import Probe, wait_until
from ..bringup.launcher import default_params_file, NODES
from ..bringup.processes import NodeProcess, stop_all

#: The docs tool's renderer of this file's figures.
RENDERER = 'hexapod_sim.benchmarks.soak:render'


class OutcomeWatch:
    """The step outcomes the probe hears: executed steps by walk epoch, and ended walks."""

    def __init__(self, probe: Probe) -> None:
        """Subscribe the probe to the step outcomes."""
        from diagnostic_msgs.msg import DiagnosticArray

        from hexapod_msgs_py import names
        from hexapod_msgs_py.qos import qos_for_topic

        self.lock = threading.Lock()
        self.steps: dict[str, int] = {}
        self.ended: dict[str, str] = {}
        probe.node.create_subscription(DiagnosticArray, names.STEP_OUTCOME_TOPIC, self._on,
                                       qos_for_topic(names.STEP_OUTCOME_TOPIC))

    def _on(self, msg: Any) -> None:
        from hexapod_msgs_py.conversions import step_outcome_from_msg
        try:
            outcome = step_outcome_from_msg(msg)
        except ValueError:
            return
        epoch = outcome.extras.get('walk_epoch_ns', '')
        with self.lock:
            if outcome.executed:
                self.steps[epoch] = max(self.steps.get(epoch, 0), outcome.step + 1)
            if outcome.extras.get('walk_ended'):
                self.ended[epoch] = outcome.extras['walk_ended']

    def any_ended(self) -> str:
        """Return the end reason of some walk, or ''."""
        with self.lock:
            return next(iter(self.ended.values()), '')


def start_graph(env: dict[str, str], params_file: Path) -> list[NodeProcess]:
    """Start the four nodes as ``ros2 run`` would, with the shared parameter file."""
    processes = [NodeProcess(name, module, env=env, output=lambda line: None,
                             ros_args=['--params-file', str(params_file),
                                       *(['-p', 'backend:=kinematic'] if name == 'sim' else [])])
                 for name, module in NODES]
    for proc in processes:
        proc.start()
    return processes


def soak_starts(domain_id: int, env: dict[str, str], params_file: Path, *, starts: int,
                timeout: float, progress: Callable[[str], None]) -> dict[str, Any]:
    """Start the graph ``starts`` times; count the walks that reach the goal."""
    reasons: list[str] = []
    for index in range(starts):
        probe = Probe(domain_id)
        watch = OutcomeWatch(probe)
        processes = start_graph(env, params_file)
        try:
            wait_until(lambda: bool(watch.any_ended()), timeout)
            reasons.append(watch.any_ended() or f'no end within {timeout:g} s')
        finally:
            stop_all(processes)
            probe.close()
        progress(f'start {index + 1}/{starts}: {reasons[-1]}')
    return {'starts': starts, 'goal_reached': sum(r == 'goal reached' for r in reasons),
            'end_reasons': sorted(set(reasons))}


def soak_resets(domain_id: int, env: dict[str, str], params_file: Path, *, resets: int,
                window: float, stall_timeout: float, seed: int,
                progress: Callable[[str], None]) -> dict[str, Any]:
    """Reset one running walk ``resets`` times; count the resets its walk did not follow."""
    from std_srvs.srv import Trigger

    from hexapod_msgs_py import names

    rng = random.Random(seed)
    probe = Probe(domain_id)
    watch = OutcomeWatch(probe)
    processes = start_graph(env, params_file)
    stalls, refused, waits = 0, 0, []
    try:
        client = probe.node.create_client(Trigger, names.RESET_EPISODE_SERVICE)
        if not client.wait_for_service(timeout_sec=60.0) or not wait_until(
                lambda: bool(watch.steps), 60.0):
            return {'resets': 0, 'stalls': 0, 'error': 'the graph did not come up'}
        for index in range(resets):
            time.sleep(rng.uniform(0.0, window))
            before = set(watch.steps)
            future = client.call_async(Trigger.Request())
            if not wait_until(future.done, 30.0) or not future.result().success:
                refused += 1
                progress(f'reset {index + 1}/{resets}: refused or unanswered')
                time.sleep(1.0)
                continue
            begun = time.monotonic()
            restarted = wait_until(lambda: bool(set(watch.steps) - before), stall_timeout)
            waits.append(time.monotonic() - begun)
            stalls += not restarted
            progress(f'reset {index + 1}/{resets}: '
                     + (f'first step after {waits[-1]:.2f} s' if restarted else 'STALL'))
    finally:
        stop_all(processes)
        probe.close()
    return {'resets': resets - refused, 'refused': refused, 'stalls': stalls,
            'stall_timeout_s': stall_timeout,
            'slowest_first_step_s': round(max(waits), 3) if waits else None}


def render(data: dict[str, Any]) -> str:
    """Return the soak figures as a markdown table."""
    starts, resets = data['starts'], data['resets']
    return '\n'.join([
        '| soak | runs | result |', '| --- | --- | --- |',
        f'| plain starts of the four nodes (kinematic, default course) | {starts["starts"]} | '
        f'{starts["goal_reached"]}/{starts["starts"]} reached the goal |',
        f'| resets of a running walk | {resets["resets"]} | {resets["stalls"]} stalls '
        f'(slowest first step after a reset {resets.get("slowest_first_step_s")} s) |'])


def render_summary(data: dict[str, Any]) -> str:
    """Return the soak figures as one line (the README's ``view=``)."""
    starts, resets = data['starts'], data['resets']
    return (f'Soak of the graph (four `ros2 run`-style processes, kinematic, default course): '
            f'**{starts["goal_reached"]}/{starts["starts"]} plain starts reached the goal**, '
            f'**{resets["stalls"]} stalls in {resets["resets"]} resets** of a running walk.\n')


def build_parser() -> argparse.ArgumentParser:
    """Return the command-line parser."""
    parser = argparse.ArgumentParser(prog='python -m hexapod_sim.benchmarks.soak',
                                     description=__doc__.split('\n\n')[0])
    parser.add_argument('--starts', type=int, default=20, help='plain starts (default 20)')
    parser.add_argument('--resets', type=int, default=60, help='resets (default 60)')
    parser.add_argument('--reset-window', type=float, default=3.0,
                        help='longest wait (s) before each reset (default 3)')
    parser.add_argument('--stall-timeout', type=float, default=20.0,
                        help='seconds after a reset before it counts as a stall (default 20)')
    parser.add_argument('--walk-timeout', type=float, default=180.0,
                        help='seconds a started walk may take (default 180)')
    parser.add_argument('--seed', type=int, default=1, help='seed of the reset moments')
    parser.add_argument('--out', type=Path, default=Path('docs/figures/soak.json'),
                        help='figures file (its folder must exist; default '
                             'docs/figures/soak.json)')
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Run both soaks; write and print the figures."""
    parser = build_parser()
    args = parser.parse_args(argv)
    if min(args.starts, args.resets) < 0 or min(args.reset_window, args.stall_timeout,
                                                args.walk_timeout) <= 0:
        parser.error('counts must be >= 0 and times > 0')
    if not args.out.parent.is_dir():
        parser.error(f'--out: folder {args.out.parent} does not exist')
    lease = None
    if os.environ.get('ROS_DOMAIN_ID'):
        domain_id = int(os.environ['ROS_DOMAIN_ID'])
    else:
        lease = claim_domain_id(os.getpid() * 7)
        domain_id = lease.domain_id
    env = default_discovery_environment(dict(os.environ))
    env.update(ROS_DOMAIN_ID=str(domain_id), PYTHONUNBUFFERED='1')
    os.environ.update(ROS_DOMAIN_ID=str(domain_id),
                      ROS_AUTOMATIC_DISCOVERY_RANGE=env['ROS_AUTOMATIC_DISCOVERY_RANGE'])

    def progress(line: str) -> None:
        print(f'soak: {line}', file=sys.stderr, flush=True)

    params_file = default_params_file()
    try:
        starts = soak_starts(domain_id, env, params_file, starts=args.starts,
                             timeout=args.walk_timeout, progress=progress)
        resets = soak_resets(domain_id, env, params_file, resets=args.resets,
                             window=args.reset_window, stall_timeout=args.stall_timeout,
                             seed=args.seed, progress=progress)
    finally:
        if lease is not None:
            lease.release()
    data = {'starts': starts, 'resets': resets, 'renderer': RENDERER, 'measured': {
        'date': datetime.now(timezone.utc).isoformat(timespec='seconds'),
        'machine': machine_description(),
        'command': ' '.join(['python -m hexapod_sim.benchmarks.soak',
                             *(argv if argv is not None else sys.argv[1:])])}}
    from hexapod_terrain.files import atomic_write
    text = (json.dumps(data, indent=2) + '\n').encode('utf-8')
    atomic_write(args.out, lambda stream: stream.write(text))
    print(render(data))
    return 0


if __name__ == '__main__':
    raise SystemExit(main())
