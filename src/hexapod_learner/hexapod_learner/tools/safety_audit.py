"""``hexapod_safety_audit``: walk every policy over many seeded terrains and re-check every step.

The demining promise is metric: no foot's pad ever comes closer than the safety margin, in
metres, to a forbidden cell (as a square), a known mine (as a disc) or the map's edge, and
the body never loses the minimal static stability margin.  The audit walks every policy
(heuristic, T-map, Q-learning Alg. 2 and Alg. 3, composed, random, the cyclic tripod and a
short-horizon oracle), learning online from fresh tables, over seeded terrains of every
generator at map resolutions from 0.01 to 0.05 m and at several headings (0 from the
generator's start, 0.3, -0.3 and 2.0 rad, and four random headings per terrain; the three
slow policies, :data:`SLOW_POLICIES`, from the generator's start only), and checks
every stance it walks on with its own plain geometry (:class:`MetricCheck`,
:func:`support_margin`), independent of the walking model's foothold code.

Every terrain's planned route (:func:`hexapod_planner.route.plan_route`: straight segments
and the turns in place between them) is walked too, by all but the slow policies, and every
turn step is checked like a stance (``--no-routes`` leaves them out).  The sweep is in
:mod:`.audit_sweep`, its text and JSON in :mod:`.audit_report`; the measured feet of the
PyBullet backend are audited by ``hexapod_safety_audit_pybullet`` (hexapod_sim: the learner
cannot import the simulator).

It prints the steps checked, the smallest pad-to-forbidden gap in metres, the smallest
stability margin and every violation with a line that reproduces it.  Exit codes: 0 no
violation, 1 violations found, 2 bad arguments, 130 interrupted (Ctrl-C or SIGTERM: the
figures so far are still printed and written).  With ``--json`` the figures are
checkpointed after every terrain; ``--resume`` continues such a file where it stopped and
``--chunk-steps N`` stops after N more steps, so that 10^6 steps run in pieces;
``--merge`` adds up the figures of audits that walked disjoint ``--seeds`` (several processes
side by side, :mod:`.audit_merge`).

Examples::

    hexapod_safety_audit --steps 1000000
    hexapod_safety_audit --steps 1000000 --chunk-steps 100000 --json audit.json --resume
    hexapod_safety_audit --seeds 0-99 --json audit.json
    hexapod_safety_audit --merge a.json b.json --json audit.json
    hexapod_safety_audit --terrain 'minefield:seed=3,resolution=0.01,width=3.0'
        --start 1.2,1.5,2.0 --goal-x 0.4 --policy heuristic --learner-seed 3 --max-steps 40
(one command line)
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path
import shlex
import signal
import sys
import time
from typing import Any, Sequence

from hexapod_msgs_py.arguments import finite_float, positive_float, positive_int, seed_list
from hexapod_terrain.generators import generate, GENERATORS
from hexapod_terrain.walk_bounds import check_walk
from .audit_merge import merge_figures, read_parts
from .audit_report import figures, format_result, progress_printer, write_json
from .audit_sweep import (  # noqa: F401 (the audit's names, importable from the tool)
    AUDIT_POLICIES, audit_route, audit_walk, audit_walks, AuditResult, MAX_STEPS,
    MetricCheck, run_sweep, SLOW_POLICIES, start_for, START_INSET, support_margin, Sweep,
    terrain_spec, Violation, walks_of_terrain, WalkSpec)
from ..factory import canonical_name


def build_parser() -> argparse.ArgumentParser:
    """Return the command-line parser."""
    from hexapod_terrain.generators import pose_argument

    parser = argparse.ArgumentParser(
        prog='hexapod_safety_audit',
        description='Walk every policy over seeded terrains (every generator, resolutions '
                    '0.01-0.05 m, several headings, planned routes with turns) and re-check '
                    "every foothold in metres and every step's stability margin with "
                    'independent geometry.')
    parser.add_argument('--steps', type=positive_int, default=10_000,
                        help='steps to check in all (default 10000)')
    parser.add_argument('--seeds', type=seed_list, default=None, metavar='A-B',
                        help='terrain seeds (default 0, 1, 2, ... until --steps)')
    parser.add_argument('--policies', default=','.join(AUDIT_POLICIES),
                        help='comma list of policies (default: all)')
    parser.add_argument('--generators', default=None,
                        help=f'comma list of generators (default: all, {", ".join(GENERATORS)})')
    parser.add_argument('--max-steps', type=positive_int, default=MAX_STEPS,
                        help=f'step budget of one walk (default {MAX_STEPS})')
    parser.add_argument('--no-routes', action='store_true',
                        help="leave out the walks along each terrain's planned route (turns)")
    parser.add_argument('--json', default=None, metavar='FILE',
                        help="write the figures as JSON to FILE ('-': stdout); a file is "
                             'also the checkpoint, rewritten after every terrain')
    parser.add_argument('--resume', action='store_true',
                        help='continue the audit of the --json file where it stopped')
    parser.add_argument('--chunk-steps', type=positive_int, default=None, metavar='N',
                        help='stop after N more steps (at the end of a terrain); resume later')
    parser.add_argument('--merge', nargs='+', default=None, metavar='FILE',
                        help='add up the --json figures of audits over disjoint --seeds into '
                             'the --json file (refused if their seeds overlap)')
    parser.add_argument('--quiet', action='store_true', help='no progress lines')
    parser.add_argument('--progress-every', type=positive_float, default=5.0, metavar='SECONDS',
                        help='seconds between progress lines (default 5)')
    one = parser.add_argument_group('one walk (the reproduction of a violation)')
    one.add_argument('--terrain', default=None, metavar='SPEC', help='generator spec')
    one.add_argument('--start', type=pose_argument, default=None, metavar='X,Y,YAW')
    one.add_argument('--goal-x', type=finite_float, default=None, metavar='X')
    one.add_argument('--policy', default='heuristic')
    one.add_argument('--learner-seed', type=int, default=0)
    one.add_argument('--route', action='store_true',
                     help='walk the planned route (with turns) instead of the straight line')
    return parser


def _resumed(args: argparse.Namespace) -> tuple[AuditResult, list[str]]:
    """Return the result to continue and the earlier chunks' commands (empty when new)."""
    if not args.resume:
        return AuditResult(), []
    if args.json in (None, '-'):
        raise ValueError('--resume: needs --json FILE (the checkpoint to continue)')
    path = Path(args.json)
    if not path.exists():
        return AuditResult(), []
    try:
        data = json.loads(path.read_text())
    except (OSError, ValueError) as error:
        raise ValueError(f'--resume: cannot read {path}: {error}') from None
    if not isinstance(data, dict):
        raise ValueError(f'--resume: {path} is not a checkpoint of hexapod_safety_audit')
    if data.get('resumable') is False:
        raise ValueError(f'--resume: {path} stops inside a terrain (interrupted before the '
                         'first checkpoint); start it again without --resume')
    try:
        result = AuditResult.from_json(data)
    except ValueError as error:
        raise ValueError(f'--resume: {path}: {error}') from None
    chunks = (data.get('measured') or {}).get('chunks') or []
    return result, [str(c) for c in chunks]


def main(argv: Sequence[str] | None = None) -> int:
    """Run the audit; exit 0 with no violation, 1 with violations, 2 on bad arguments."""
    parser = build_parser()
    args = parser.parse_args(argv)
    command = shlex.join(['hexapod_safety_audit', *(sys.argv[1:] if argv is None else argv)])
    if args.merge:
        return _merge(parser, args, command)
    try:
        policies = [canonical_name(p) for p in args.policies.split(',') if p.strip()]
        generators = None
        if args.generators:
            generators = [g.strip() for g in args.generators.split(',') if g.strip()]
            unknown = [g for g in generators if g not in GENERATORS]
            if unknown:
                raise ValueError(f'--generators: unknown {", ".join(unknown)}; known: '
                                 f'{", ".join(GENERATORS)}')
        if args.json not in (None, '-') and not Path(args.json).parent.is_dir():
            raise ValueError(f'--json: folder {Path(args.json).parent} does not exist')
        single = args.terrain is not None
        alone = [option for option, value in (('--start', args.start), ('--goal-x', args.goal_x))
                 if value is not None]
        if alone and not single:
            raise ValueError(f'{" and ".join(alone)}: only with --terrain (one walk); the '
                             'sweep walks each terrain from its own start')
        if single:
            policy = canonical_name(args.policy)
            terrain = generate(args.terrain)
            check_walk(terrain.with_overrides(start=args.start, goal_x=args.goal_x))
        result, chunks = _resumed(args)
    except ValueError as error:
        parser.error(str(error))
    progress = progress_printer(None if args.quiet else sys.stderr, args.progress_every)

    saved: list[dict] = []

    def checkpoint(done: AuditResult) -> None:
        if args.json not in (None, '-'):
            saved[:] = [figures(done, command, chunks)]
            write_json(args.json, saved[0])

    interrupted = False
    # SIGTERM stops the audit like Ctrl-C: the figures so far are printed and written.
    previous = signal.signal(signal.SIGTERM, _raise_interrupt)
    try:
        if single:
            start = args.start or terrain.start_pose()
            goal = terrain.goal_line_x() if args.goal_x is None else args.goal_x
            result.terrains = 1
            result.generators.add(args.terrain.split(':')[0].strip().lower())
            result.resolutions.add(terrain.resolution)
            began = time.perf_counter()
            walk = WalkSpec(args.terrain, start, goal, policy, args.learner_seed,
                            route=args.route)
            if args.route:
                audit_route(terrain, walk, result, max_steps=args.max_steps)
            else:
                audit_walk(terrain, walk, result, max_steps=args.max_steps)
            result.seconds = time.perf_counter() - began
            result.finished = True
        else:
            sweep = Sweep(seeds=args.seeds, steps=args.steps, policies=policies,
                          generators=generators, max_steps=args.max_steps,
                          routes=not args.no_routes, chunk_steps=args.chunk_steps)
            run_sweep(sweep, progress=progress, result=result, checkpoint=checkpoint)
            seeds_left = args.seeds is None or result.seeds_done < len(args.seeds)
            result.finished = result.steps >= args.steps or not seeds_left
    except KeyboardInterrupt:
        interrupted = True
    finally:
        signal.signal(signal.SIGTERM, previous)
    print(format_result(result))
    if interrupted:
        print('interrupted: the figures cover the steps checked so far', file=sys.stderr)
    elif not result.finished:
        print(f'chunk done: {result.steps} of {args.steps} steps; run the same command with '
              '--resume to continue', file=sys.stderr)
    if args.json is not None:
        if interrupted and saved:
            # The last whole terrain's checkpoint: --resume continues from there.
            write_json(args.json, saved[0])
        else:
            write_json(args.json, figures(result, command, chunks, resumable=not interrupted))
    if result.violation_count:
        return 1
    return 130 if interrupted else 0


def _merge(parser: argparse.ArgumentParser, args: argparse.Namespace, command: str) -> int:
    """Write the merged figures of ``--merge`` files; exit as the audit would."""
    if args.json is None:
        parser.error('--merge: needs --json FILE (or - for stdout)')
    try:
        merged = merge_figures(read_parts(args.merge), command, parser.parse_args)
    except ValueError as error:
        parser.error(str(error))
    write_json(args.json, merged)
    print(f'merged {len(args.merge)} audits: {merged["steps"]} steps on {merged["terrains"]} '
          f'terrains, {len(merged["violations"])} violations', file=sys.stderr)
    return 1 if merged['violations'] else 0


def _raise_interrupt(signum: int, frame: Any) -> None:
    raise KeyboardInterrupt


if __name__ == '__main__':
    sys.exit(main())
