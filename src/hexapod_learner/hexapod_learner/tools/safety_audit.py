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

It prints the steps checked, the smallest pad-to-forbidden gap in metres, the smallest
stability margin and every violation with a line that reproduces it.  Exit codes: 0 no
violation, 1 violations found, 2 bad arguments, 130 interrupted (Ctrl-C or SIGTERM: the
figures so far are still printed and written; with ``--json`` they are also checkpointed
at every progress line).

Examples::

    hexapod_safety_audit --steps 1000000
    hexapod_safety_audit --seeds 0-99 --json audit.json
    hexapod_safety_audit --terrain 'minefield:seed=3,resolution=0.01,width=3.0'
        --start 1.2,1.5,2.0 --goal-x 0.4 --policy heuristic --learner-seed 3 --max-steps 40
(one command line)
"""

from __future__ import annotations

import argparse
from dataclasses import asdict, dataclass, field
import json
import math
from pathlib import Path
import signal
import sys
import time
from typing import Any, Callable, Sequence, TextIO

import numpy as np

from hexapod_msgs_py.arguments import finite_float, positive_float, positive_int, seed_list
from hexapod_msgs_py.legs import LEG_NAMES, NUM_LEGS, swing_legs
from hexapod_planner.geometry import Geometry
from hexapod_planner.model import Transition, WalkingModel, WalkState
from hexapod_terrain.files import write_text_atomic
from hexapod_terrain.generators import generate, generator_parameters, GENERATORS
from hexapod_terrain.grid import Pose2D, Terrain, TerrainError
from hexapod_terrain.walk_bounds import check_walk
from ..episode import run_episode
from ..factory import canonical_name, LEARNERS, make_policy
from ..policies.oracle import OracleConfig, OraclePolicy

#: Policies walked, canonical names (the oracle with a short horizon, to stay cheap).
AUDIT_POLICIES = ('heuristic', 'tmap', 'qlearning', 'stochastic', 'composed', 'random',
                  'tripod', 'oracle')
#: Policies that cost tens of milliseconds a step (exploring rollouts, look-ahead search, a
#: complexity map per body pose off the +x heading): walked from the generator's start only.
SLOW_POLICIES = ('stochastic', 'composed', 'oracle')
#: Look-ahead of the audit's oracle, steps.
ORACLE_HORIZON = 3
#: Map resolutions of the generated terrains, metres.
RESOLUTIONS = (0.01, 0.015, 0.02, 0.025, 0.03, 0.04, 0.05)
#: Headings walked besides 0 from the generator's start (one per terrain, in turn), radians.
HEADINGS = (0.3, -0.3, 2.0)
#: Random headings walked per terrain, besides the fixed ones.
RANDOM_HEADINGS = 4
#: Width of the generated terrains, metres (room to walk at any heading).
WIDTH = 3.0
#: Distance the robot keeps from the map's edge at a start pose off the generator's start.
START_INSET = 0.55
#: Step budget of one walk.
MAX_STEPS = 300
#: Slack of the checks, metres (float rounding only).
SLACK = 1e-9


# -- the independent geometry ----------------------------------------------------------------
class MetricCheck:
    """Pad-edge gaps on one terrain, by plain geometry (no distance transform, no masks)."""

    def __init__(self, terrain: Terrain, geometry: Geometry) -> None:
        """Keep the forbidden cells, mines and grid frame; gaps are cached by point."""
        self.resolution = float(terrain.resolution)
        self.cos, self.sin = math.cos(terrain.origin.yaw), math.sin(terrain.origin.yaw)
        self.ox, self.oy = float(terrain.origin.x), float(terrain.origin.y)
        self.forbidden = np.asarray(terrain.classes) != 0
        self.rows, self.cols = self.forbidden.shape
        self.foot_radius = float(geometry.foot_radius)
        # Cells searched around a point: anything farther is beyond every gap that matters.
        self.window = int(math.ceil((geometry.foot_radius + geometry.safety_margin)
                                    / self.resolution)) + 2
        self.mines = np.array([(m.x, m.y, m.radius) for m in terrain.mines],
                              dtype=float).reshape(-1, 3)
        self._cache: dict[tuple[float, float], float] = {}

    def gap(self, x: float, y: float) -> float:
        """Return the gap from a pad centred at (x, y) to the nearest forbidden geometry, m.

        Exact up to ``(window - 1)`` cells beyond the pad; farther gaps are reported as that
        bound, which no safety margin of the geometry reaches.
        """
        key = (x, y)
        cached = self._cache.get(key)
        if cached is not None:
            return cached
        res = self.resolution
        dx, dy = x - self.ox, y - self.oy
        u, v = self.cos * dx + self.sin * dy, -self.sin * dx + self.cos * dy
        width, height = self.cols * res, self.rows * res
        nearest = max(0.0, min(u, width - u, v, height - v))
        col, row = math.floor(u / res), math.floor(v / res)
        w = self.window
        r0, r1 = max(row - w, 0), min(row + w + 1, self.rows)
        c0, c1 = max(col - w, 0), min(col + w + 1, self.cols)
        nearest = min(nearest, (w - 1) * res)
        if r0 < r1 and c0 < c1:
            rows, cols = np.nonzero(self.forbidden[r0:r1, c0:c1])
            if rows.size:
                left, bottom = (cols + c0) * res, (rows + r0) * res
                ex = np.maximum(np.maximum(left - u, u - (left + res)), 0.0)
                ey = np.maximum(np.maximum(bottom - v, v - (bottom + res)), 0.0)
                nearest = min(nearest, float(np.min(np.hypot(ex, ey))))
        if len(self.mines):
            discs = np.hypot(self.mines[:, 0] - x, self.mines[:, 1] - y) - self.mines[:, 2]
            nearest = min(nearest, max(0.0, float(discs.min())))
        gap = nearest - self.foot_radius
        self._cache[key] = gap
        return gap


def support_margin(points: Sequence[tuple[float, float]], com: tuple[float, float]) -> float:
    """Return the distance of ``com`` inside the convex hull of ``points`` (negative outside)."""
    pts = sorted({(float(x), float(y)) for x, y in points})
    if len(pts) < 3:
        return -math.inf

    def cross(o: tuple[float, float], a: tuple[float, float], b: tuple[float, float]) -> float:
        return (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0])

    # Andrew's monotone chain: the hull counter-clockwise.
    lower: list[tuple[float, float]] = []
    for p in pts:
        while len(lower) >= 2 and cross(lower[-2], lower[-1], p) <= 0:
            lower.pop()
        lower.append(p)
    upper: list[tuple[float, float]] = []
    for p in reversed(pts):
        while len(upper) >= 2 and cross(upper[-2], upper[-1], p) <= 0:
            upper.pop()
        upper.append(p)
    hull = lower[:-1] + upper[:-1]
    if len(hull) < 3:
        return -math.inf
    margin = math.inf
    for a, b in zip(hull, hull[1:] + hull[:1]):
        length = math.hypot(b[0] - a[0], b[1] - a[1])
        # Left of a counter-clockwise edge is inside.
        margin = min(margin, cross(a, b, com) / length)
    return margin


# -- one walk ------------------------------------------------------------------------------
@dataclass(frozen=True)
class WalkSpec:
    """Everything that reproduces one audited walk."""

    terrain: str
    start: Pose2D
    goal_x: float
    policy: str
    learner_seed: int

    def repro(self, step: int | None = None) -> str:
        """Return the command line that walks this again (up to ``step``, from 0)."""
        s = self.start
        steps = f' --max-steps {step + 1}' if step is not None else ''
        return (f"hexapod_safety_audit --terrain '{self.terrain}' "
                f'--start {s.x!r},{s.y!r},{s.yaw!r} --goal-x {self.goal_x!r} '
                f'--policy {self.policy} --learner-seed {self.learner_seed}{steps}')


@dataclass
class Violation:
    """A broken promise: a foot within the margin, or the body losing stability."""

    kind: str
    walk: WalkSpec
    #: Step of the walk (from 0) after which it was found; -1 for the start stance.
    step: int
    what: str
    value: float
    limit: float

    def line(self) -> str:
        """Return the violation and its reproduction, on one line."""
        return (f'VIOLATION {self.kind}: {self.what}: {self.value:.5f} m < {self.limit:.5f} m '
                f'at step {self.step}; reproduce: {self.walk.repro(max(self.step, 0))}')


@dataclass
class AuditResult:
    """The audit's figures."""

    steps: int = 0
    feet_checked: int = 0
    walks: int = 0
    terrains: int = 0
    #: Walks or terrains that could not start (no stable start stance, bad spec), with why.
    skipped: list[str] = field(default_factory=list)
    min_gap: float = math.inf
    min_gap_at: str = ''
    min_margin: float = math.inf
    min_margin_at: str = ''
    violations: list[Violation] = field(default_factory=list)
    resolutions: set = field(default_factory=set)
    generators: set = field(default_factory=set)
    policies: set = field(default_factory=set)
    #: Steps checked per policy.
    policy_steps: dict = field(default_factory=dict)
    seconds: float = 0.0
    #: False while running and after an interruption (the figures cover what was checked).
    finished: bool = False

    def to_json(self) -> dict[str, Any]:
        """Return the figures as plain JSON values."""
        return {
            'steps': self.steps, 'feet_checked': self.feet_checked, 'walks': self.walks,
            'terrains': self.terrains, 'skipped': len(self.skipped),
            'min_gap_m': None if math.isinf(self.min_gap) else self.min_gap,
            'min_gap_at': self.min_gap_at,
            'min_margin_m': None if math.isinf(self.min_margin) else self.min_margin,
            'min_margin_at': self.min_margin_at,
            'violations': [{**asdict(v), 'walk': v.walk.repro(max(v.step, 0)),
                            'line': v.line()} for v in self.violations],
            'resolutions': sorted(self.resolutions), 'generators': sorted(self.generators),
            'policies': sorted(self.policies), 'policy_steps': dict(self.policy_steps),
            'seconds': self.seconds, 'finished': self.finished,
        }


def _policy(name: str, seed: int) -> Any:
    """Return a fresh policy as the audit walks it (learners learn online)."""
    key = canonical_name(name)
    if key == 'oracle':
        return OraclePolicy(OracleConfig(horizon=ORACLE_HORIZON))
    return make_policy(key, seed=seed, learning=True if key in LEARNERS else None)


def audit_walks(terrain: Terrain, specs: Sequence[WalkSpec], result: AuditResult, *,
                max_steps: int = MAX_STEPS, geometry: Geometry | None = None,
                check: MetricCheck | None = None) -> None:
    """Walk each policy of ``specs`` (one start pose) and check every stance it stands on.

    The walks share one walking model (and so its transition cache): they start from the
    same pose on the same terrain.
    """
    if not specs:
        return
    geometry = geometry or Geometry()
    check = check or MetricCheck(terrain, geometry)
    first = specs[0]
    try:
        model = WalkingModel(terrain, geometry, start=first.start, goal_x=first.goal_x)
        start = model.initial_state()
    except TerrainError as error:
        result.skipped.append(f'{first.repro()}: {error}')
        return
    for spec in specs:
        _walk(model, start, spec, result, max_steps=max_steps, check=check)


def audit_walk(terrain: Terrain, spec: WalkSpec, result: AuditResult, *,
               max_steps: int = MAX_STEPS, geometry: Geometry | None = None,
               check: MetricCheck | None = None) -> None:
    """Walk one policy on one terrain and check every stance it stands on (into ``result``)."""
    audit_walks(terrain, [spec], result, max_steps=max_steps, geometry=geometry, check=check)


def _walk(model: WalkingModel, start: WalkState, spec: WalkSpec, result: AuditResult, *,
          max_steps: int, check: MetricCheck) -> None:
    """Walk one policy from ``start`` and check every stance (see :func:`audit_walks`)."""
    geometry = model.geometry
    margin_limit = geometry.stability_margin
    gap_limit = geometry.safety_margin

    def check_feet(state: WalkState, step: int) -> None:
        for leg, (x, y, _) in enumerate(model.feet_points(state)):
            gap = check.gap(x, y)
            result.feet_checked += 1
            if gap < result.min_gap:
                result.min_gap = gap
                result.min_gap_at = (f'{LEG_NAMES[leg]} at ({x:.4f}, {y:.4f}), step {step}, '
                                     f'{spec.repro(max(step, 0))}')
            if gap < gap_limit - SLACK:
                result.violations.append(Violation(
                    'clearance', spec, step, f'{LEG_NAMES[leg]} at ({x:.4f}, {y:.4f}) pad gap',
                    gap, gap_limit))

    steps = [0]

    def execute(transition: Transition) -> WalkState:
        step = steps[0]
        steps[0] += 1
        state, after = transition.state, transition.next_state
        lifted = set(swing_legs(model.move_rules(transition.action)[0]))
        feet = model.feet_points(state)
        support = [feet[leg][:2] for leg in range(NUM_LEGS) if leg not in lifted]
        for body in (model.body_pose(state), model.body_pose(after)):
            margin = support_margin(support, (body.x, body.y))
            if margin < result.min_margin:
                result.min_margin = margin
                result.min_margin_at = f'step {step}, {spec.repro(step)}'
            if margin < margin_limit - SLACK:
                result.violations.append(Violation(
                    'stability', spec, step, f'margin at body ({body.x:.4f}, {body.y:.4f})',
                    margin, margin_limit))
        check_feet(after, step)
        result.steps += 1
        name = canonical_name(spec.policy)
        result.policy_steps[name] = result.policy_steps.get(name, 0) + 1
        return after

    check_feet(start, -1)
    policy = _policy(spec.policy, spec.learner_seed)
    run_episode(model, policy, max_steps=max_steps, start=start, learn=True, record=False,
                check_footholds=False, execute=execute, terrain_name=spec.terrain)
    result.walks += 1
    result.policies.add(canonical_name(spec.policy))


# -- the sweep -----------------------------------------------------------------------------
def terrain_spec(seed: int, generators: Sequence[str] | None = None) -> tuple[str, float]:
    """Return the spec of the audit's terrain for ``seed`` and its resolution.

    Generators in turn, and the resolution changing every full turn, so that every pair
    comes up within ``len(generators) * len(RESOLUTIONS)`` seeds.
    """
    names = list(generators or GENERATORS)
    name = names[seed % len(names)]
    resolution = RESOLUTIONS[(seed // len(names)) % len(RESOLUTIONS)]
    accepted = generator_parameters(name)
    params = {'seed': seed, 'resolution': resolution, 'width': WIDTH}
    text = ','.join(f'{key}={value}' for key, value in params.items() if key in accepted)
    return f'{name}:{text}', resolution


def start_for(terrain: Terrain, heading: float) -> tuple[Pose2D, float]:
    """Return a start pose walking at ``heading`` across the map's middle, and its goal x.

    The start lies on the line through the map's centre, as far back as the inset allows; the
    goal line is where the same line leaves the inset rectangle ahead.
    """
    width, height = terrain.size_m
    cx, cy = terrain.cell_center(terrain.rows // 2, terrain.cols // 2)
    cos, sin = math.cos(heading), math.sin(heading)
    # Distance from the centre to the inset rectangle's boundary, along +-heading (grid frame).
    yaw = heading - terrain.origin.yaw
    gc, gs = math.cos(yaw), math.sin(yaw)
    limits = []
    for d, half in ((gc, width / 2 - START_INSET), (gs, height / 2 - START_INSET)):
        if abs(d) > 1e-12:
            limits.append(max(half, 0.0) / abs(d))
    reach = min(limits) if limits else 0.0
    start = Pose2D(cx - cos * reach, cy - sin * reach, heading)
    goal_x = cx + cos * reach
    return start, goal_x


@dataclass
class Sweep:
    """What to audit: seeds, policies, budget."""

    seeds: Sequence[int] | None = None
    steps: int = 10_000
    policies: Sequence[str] = AUDIT_POLICIES
    generators: Sequence[str] | None = None
    max_steps: int = MAX_STEPS


def walks_of_terrain(terrain: Terrain, spec: str, seed: int,
                     policies: Sequence[str]) -> list[list[WalkSpec]]:
    """Return the audited walks of one terrain, grouped by start pose.

    Heading 0 from the generator's start (every policy), then the fixed headings (0.3, -0.3
    and 2.0 rad) and four random ones across the map's middle (all but the slow policies).
    """
    default = terrain.start_pose()
    poses = [(default, terrain.goal_line_x())]
    rng = np.random.default_rng(seed)
    for heading in (*HEADINGS, *rng.uniform(-math.pi, math.pi, size=RANDOM_HEADINGS)):
        poses.append(start_for(terrain, float(heading)))
    names = [canonical_name(name) for name in policies]
    return [[WalkSpec(spec, pose, float(goal), name, seed)
             for name in names if index == 0 or name not in SLOW_POLICIES]
            for index, (pose, goal) in enumerate(poses)]


def run_sweep(sweep: Sweep, *, progress: Callable[[AuditResult, int], None] | None = None,
              result: AuditResult | None = None) -> AuditResult:
    """Audit seeded terrains until ``steps`` steps are checked (or the seeds run out).

    The figures gather in ``result`` (a new one by default), so that a caller interrupted
    part way still has what was checked.
    """
    result = result if result is not None else AuditResult()
    began = time.perf_counter() - result.seconds
    seeds = iter(sweep.seeds) if sweep.seeds is not None else _count()
    geometry = Geometry()
    for seed in seeds:
        if result.steps >= sweep.steps:
            break
        spec, resolution = terrain_spec(seed, sweep.generators)
        try:
            terrain = generate(spec)
        except ValueError as error:
            result.skipped.append(f'{spec}: {error}')
            continue
        result.terrains += 1
        result.resolutions.add(resolution)
        result.generators.add(spec.split(':')[0])
        check = MetricCheck(terrain, geometry)
        for walks in walks_of_terrain(terrain, spec, seed, sweep.policies):
            audit_walks(terrain, walks, result, max_steps=sweep.max_steps, geometry=geometry,
                        check=check)
            result.seconds = time.perf_counter() - began
            if progress is not None:
                progress(result, sweep.steps)
            if result.steps >= sweep.steps:
                break
    result.seconds = time.perf_counter() - began
    return result


def _count() -> Any:
    seed = 0
    while True:
        yield seed
        seed += 1


# -- the tool ------------------------------------------------------------------------------
def format_result(result: AuditResult) -> str:
    """Return the audit's figures as text, violations last."""
    gap = '-' if math.isinf(result.min_gap) else f'{result.min_gap:.4f} m'
    margin = '-' if math.isinf(result.min_margin) else f'{result.min_margin:.4f} m'
    lines = [
        f'steps checked: {result.steps} ({result.feet_checked} feet) in {result.walks} walks '
        f'on {result.terrains} terrains, {result.seconds:.0f} s',
        'steps per policy: ' + ', '.join(f'{name} {count}' for name, count
                                         in sorted(result.policy_steps.items())),
        f'generators: {", ".join(sorted(result.generators))}; resolutions (m): '
        f'{", ".join(f"{r:g}" for r in sorted(result.resolutions))}',
        f'smallest pad-to-forbidden gap: {gap} ({result.min_gap_at})',
        f'smallest stability margin: {margin} ({result.min_margin_at})',
        f'skipped (no stable start stance or bad spec): {len(result.skipped)}',
        f'violations: {len(result.violations)}',
    ]
    lines += [v.line() for v in result.violations]
    return '\n'.join(lines)


def _write_json(path: str, data: dict[str, Any]) -> None:
    """Write JSON to a file atomically, or to stdout for '-'."""
    text = json.dumps(data, indent=2) + '\n'
    if path == '-':
        sys.stdout.write(text)
        return
    write_text_atomic(path, text, mode=None)


def _progress_printer(stream: TextIO | None, every: float,
                      json_path: str | None = None) -> Callable[[AuditResult, int], None]:
    """Return a progress callback: a line on ``stream`` and a JSON checkpoint every ``every`` s."""
    last = [time.perf_counter()]
    began = last[0]

    def show(result: AuditResult, target: int) -> None:
        now = time.perf_counter()
        if now - last[0] < every:
            return
        last[0] = now
        if json_path not in (None, '-'):
            _write_json(json_path, result.to_json())
        if stream is None:
            return
        rate = result.steps / max(now - began, 1e-9)
        gap = '-' if math.isinf(result.min_gap) else f'{result.min_gap:.4f}'
        stream.write(f'{result.steps}/{target} steps ({100 * result.steps / target:.0f} %), '
                     f'{result.walks} walks, {result.terrains} terrains, smallest gap {gap} m, '
                     f'violations {len(result.violations)}, {rate:.0f} steps/s\n')
        stream.flush()
    return show


def build_parser() -> argparse.ArgumentParser:
    """Return the command-line parser."""
    from hexapod_terrain.generators import pose_argument

    parser = argparse.ArgumentParser(
        prog='hexapod_safety_audit',
        description='Walk every policy over seeded terrains (every generator, resolutions '
                    '0.01-0.05 m, several headings) and re-check every foothold in metres '
                    "and every step's stability margin with independent geometry.")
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
    parser.add_argument('--json', default=None, metavar='FILE',
                        help="write the figures as JSON to FILE ('-': stdout)")
    parser.add_argument('--quiet', action='store_true', help='no progress lines')
    parser.add_argument('--progress-every', type=positive_float, default=5.0, metavar='SECONDS',
                        help='seconds between progress lines (default 5)')
    one = parser.add_argument_group('one walk (the reproduction of a violation)')
    one.add_argument('--terrain', default=None, metavar='SPEC', help='generator spec')
    one.add_argument('--start', type=pose_argument, default=None, metavar='X,Y,YAW')
    one.add_argument('--goal-x', type=finite_float, default=None, metavar='X')
    one.add_argument('--policy', default='heuristic')
    one.add_argument('--learner-seed', type=int, default=0)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Run the audit; exit 0 with no violation, 1 with violations, 2 on bad arguments."""
    parser = build_parser()
    args = parser.parse_args(argv)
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
    except ValueError as error:
        parser.error(str(error))
    progress = _progress_printer(None if args.quiet else sys.stderr, args.progress_every,
                                 args.json)
    result = AuditResult()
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
            audit_walk(terrain, WalkSpec(args.terrain, start, goal, policy, args.learner_seed),
                       result, max_steps=args.max_steps)
            result.seconds = time.perf_counter() - began
        else:
            run_sweep(Sweep(seeds=args.seeds, steps=args.steps, policies=policies,
                            generators=generators, max_steps=args.max_steps),
                      progress=progress, result=result)
        result.finished = True
    except KeyboardInterrupt:
        interrupted = True
    finally:
        signal.signal(signal.SIGTERM, previous)
    print(format_result(result))
    if interrupted:
        print('interrupted: the figures cover the steps checked so far', file=sys.stderr)
    if args.json is not None:
        _write_json(args.json, result.to_json())
    if result.violations:
        return 1
    return 130 if interrupted else 0


def _raise_interrupt(signum: int, frame: Any) -> None:
    raise KeyboardInterrupt


if __name__ == '__main__':
    sys.exit(main())
