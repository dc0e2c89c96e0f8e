"""The safety audit's sweep: walks over seeded terrains, every stance re-checked by plain geometry.

What ``hexapod_safety_audit`` (:mod:`.safety_audit`) runs: :class:`MetricCheck` and
:func:`support_margin` are the independent geometry (no distance transform, no masks, no
walking-model foothold code); :func:`audit_walks` walks the policies from one start pose
and checks every stance; :func:`audit_route` walks a planned route (straight segments and
the turns in place between them) and checks every stance and every turn step as well;
:func:`run_sweep` goes over seeded terrains until its step budget is used, in chunks that
a checkpoint (:meth:`AuditResult.to_json` / :meth:`AuditResult.from_json`) resumes.
The figures' text and JSON are in :mod:`.audit_report`.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass, field
import math
import time
from typing import Any, Callable, Sequence

import numpy as np

from hexapod_msgs_py.legs import LEG_NAMES, NUM_LEGS, swing_legs
from hexapod_planner.geometry import Geometry
from hexapod_planner.model import Transition, WalkingModel, WalkState
from hexapod_terrain.generators import generate, generator_parameters, GENERATORS
from hexapod_terrain.grid import Pose2D, Terrain, TerrainError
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
    #: Walk the planned route (segments and turns in place) instead of the straight line.
    route: bool = False

    def repro(self, step: int | None = None) -> str:
        """Return the command line that walks this again (up to ``step``, from 0)."""
        s = self.start
        steps = f' --max-steps {step + 1}' if step is not None else ''
        route = ' --route' if self.route else ''
        return (f"hexapod_safety_audit --terrain '{self.terrain}' "
                f'--start {s.x!r},{s.y!r},{s.yaw!r} --goal-x {self.goal_x!r} '
                f'--policy {self.policy} --learner-seed {self.learner_seed}{route}{steps}')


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
    #: Route walks (straight segments with turns in place), the turns made and their steps
    #: (turn steps count in ``steps`` too), the smallest gap of a turn stance.
    route_walks: int = 0
    turns: int = 0
    turn_steps: int = 0
    turn_min_gap: float = math.inf
    seconds: float = 0.0
    #: How many seeds of the sweep's sequence are done (a resumed sweep starts after them).
    seeds_done: int = 0
    #: Violations of the chunks before a resume, as written in the checkpoint.
    earlier_violations: list = field(default_factory=list)
    #: False while running and after an interruption (the figures cover what was checked).
    finished: bool = False

    @property
    def violation_count(self) -> int:
        """Return the violations found, in this run and in the chunks it resumed."""
        return len(self.violations) + len(self.earlier_violations)

    def to_json(self) -> dict[str, Any]:
        """Return the figures as plain JSON values."""
        return {
            'steps': self.steps, 'feet_checked': self.feet_checked, 'walks': self.walks,
            'terrains': self.terrains, 'skipped': len(self.skipped),
            'min_gap_m': None if math.isinf(self.min_gap) else self.min_gap,
            'min_gap_at': self.min_gap_at,
            'min_margin_m': None if math.isinf(self.min_margin) else self.min_margin,
            'min_margin_at': self.min_margin_at,
            'violations': list(self.earlier_violations) + [
                {**asdict(v), 'walk': v.walk.repro(max(v.step, 0)), 'line': v.line()}
                for v in self.violations],
            'resolutions': sorted(self.resolutions), 'generators': sorted(self.generators),
            'policies': sorted(self.policies), 'policy_steps': dict(self.policy_steps),
            'route_walks': self.route_walks, 'turns': self.turns, 'turn_steps': self.turn_steps,
            'turn_min_gap_m': None if math.isinf(self.turn_min_gap) else self.turn_min_gap,
            'seconds': self.seconds, 'seeds_done': self.seeds_done, 'finished': self.finished,
        }

    @classmethod
    def from_json(cls, data: dict[str, Any]) -> 'AuditResult':
        """Return the result a checkpoint written by :meth:`to_json` holds, to resume it."""
        def number(key: str) -> float:
            value = data.get(key)
            return math.inf if value is None else float(value)

        try:
            return cls(
                steps=int(data['steps']), feet_checked=int(data['feet_checked']),
                walks=int(data['walks']), terrains=int(data['terrains']),
                skipped=['(an earlier chunk)'] * int(data.get('skipped', 0)),
                min_gap=number('min_gap_m'), min_gap_at=str(data.get('min_gap_at', '')),
                min_margin=number('min_margin_m'),
                min_margin_at=str(data.get('min_margin_at', '')),
                resolutions=set(data.get('resolutions', [])),
                generators=set(data.get('generators', [])),
                policies=set(data.get('policies', [])),
                policy_steps=dict(data.get('policy_steps', {})),
                route_walks=int(data.get('route_walks', 0)), turns=int(data.get('turns', 0)),
                turn_steps=int(data.get('turn_steps', 0)),
                turn_min_gap=number('turn_min_gap_m'),
                seconds=float(data.get('seconds', 0.0)),
                seeds_done=int(data['seeds_done']),
                earlier_violations=list(data.get('violations', [])))
        except (KeyError, TypeError, ValueError) as error:
            raise ValueError(f'not a checkpoint of hexapod_safety_audit ({error!r})') from None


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


def check_feet(check: MetricCheck, feet: Sequence[Sequence[float]], spec: WalkSpec,
               result: AuditResult, step: int, gap_limit: float) -> float:
    """Check the pad gap of every foot of one stance into ``result``; return the smallest."""
    smallest = math.inf
    for leg, (x, y, _) in enumerate(feet):
        gap = check.gap(x, y)
        smallest = min(smallest, gap)
        result.feet_checked += 1
        if gap < result.min_gap:
            result.min_gap = gap
            result.min_gap_at = (f'{LEG_NAMES[leg]} at ({x:.4f}, {y:.4f}), step {step}, '
                                 f'{spec.repro(max(step, 0))}')
        if not gap >= gap_limit - SLACK:
            result.violations.append(Violation(
                'clearance', spec, step, f'{LEG_NAMES[leg]} at ({x:.4f}, {y:.4f}) pad gap',
                gap, gap_limit))
    return smallest


def _walk(model: WalkingModel, start: WalkState, spec: WalkSpec, result: AuditResult, *,
          max_steps: int, check: MetricCheck, policy: Any = None, reset: bool = True,
          first_step: int = 0) -> Any:
    """Walk one policy from ``start`` and check every stance (see :func:`audit_walks`).

    Returns the episode; ``policy`` (default a fresh one of the spec) carries over from
    segment to segment of a route, whose steps count on from ``first_step``.
    """
    geometry = model.geometry
    margin_limit = geometry.stability_margin
    gap_limit = geometry.safety_margin

    def check_state(state: WalkState, step: int) -> None:
        check_feet(check, model.feet_points(state), spec, result, step, gap_limit)

    steps = [first_step]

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
        check_state(after, step)
        result.steps += 1
        name = canonical_name(spec.policy)
        result.policy_steps[name] = result.policy_steps.get(name, 0) + 1
        return after

    if reset:
        check_state(start, -1)
    policy = policy if policy is not None else _policy(spec.policy, spec.learner_seed)
    episode = run_episode(model, policy, max_steps=max_steps, start=start, learn=True,
                          record=False, check_footholds=False, execute=execute,
                          terrain_name=spec.terrain, reset=reset)
    if reset:
        result.walks += 1
        result.policies.add(canonical_name(spec.policy))
    return episode


def audit_route(terrain: Terrain, spec: WalkSpec, result: AuditResult, *,
                max_steps: int = MAX_STEPS, geometry: Geometry | None = None,
                check: MetricCheck | None = None, route: Any = None,
                footholds: Any = None) -> None:
    """Walk one policy along the planned route of ``spec`` and check every stance and turn.

    The route (default :func:`hexapod_planner.route.plan_route` from the spec's start to its
    goal line) is walked as the learner does (:mod:`hexapod_learner.route_episode`): each
    segment's walking model, the policy carried over, and between segments the turn in place
    (:func:`hexapod_planner.turning.plan_turn`); every turn step's feet are checked for the
    pad gap and its stance feet for the stability margin about the body centre (a turn
    rotates about it).  Turn steps count as steps.
    """
    from hexapod_planner.footholds import FootholdMap
    from hexapod_planner.route import NoRouteError, plan_route, segment_model
    from hexapod_planner.turning import plan_turn

    geometry = geometry or Geometry()
    check = check or MetricCheck(terrain, geometry)
    footholds = footholds or FootholdMap(terrain, geometry)
    try:
        route = route or plan_route(terrain, geometry, spec.start, spec.goal_x,
                                    footholds=footholds)
    except (NoRouteError, TerrainError) as error:
        result.skipped.append(f'{spec.repro()}: {error}')
        return
    policy = _policy(spec.policy, spec.learner_seed)
    name = canonical_name(spec.policy)
    remaining, step, previous = max_steps, 0, None
    for index, segment in enumerate(route.segments):
        try:
            model = segment_model(terrain, geometry, route, index, footholds=footholds)
            start = model.initial_state()
        except (TerrainError, ValueError) as error:
            result.skipped.append(f'{spec.repro()}: segment {index}: {error}')
            break
        if previous is not None:
            last_model, last_state = previous
            feet = last_model.feet_points(last_state)
            try:
                turn = plan_turn(terrain, geometry, last_model.body_pose(last_state), feet,
                                 segment.heading, footholds=footholds)
            except ValueError as error:
                result.skipped.append(f'{spec.repro()}: turn into segment {index}: {error}')
                break
            for turn_step in turn:
                _check_turn_step(check, turn_step, feet, spec, result, step, geometry)
                feet = turn_step.feet_after
                step += 1
                result.policy_steps[name] = result.policy_steps.get(name, 0) + 1
            result.turns += 1
            result.turn_steps += len(turn)
        episode = _walk(model, start, spec, result, max_steps=remaining, check=check,
                        policy=policy, reset=index == 0, first_step=step)
        walked = episode.summary.steps
        remaining -= walked
        step += walked
        final = episode.states[-1]
        if remaining <= 0 or not model.is_goal(final):
            break
        previous = (model, final)
    result.route_walks += 1


def _check_turn_step(check: MetricCheck, turn_step: Any, feet_before: Sequence[Any],
                     spec: WalkSpec, result: AuditResult, step: int,
                     geometry: Geometry) -> None:
    """Check one turn step: every foot's pad gap after it, the stance's margin about the centre."""
    lifted = set(turn_step.lifted)
    support = [tuple(feet_before[leg][:2]) for leg in range(NUM_LEGS) if leg not in lifted]
    centre = (turn_step.body_before.x, turn_step.body_before.y)
    margin = support_margin(support, centre)
    result.steps += 1
    if margin < result.min_margin:
        result.min_margin = margin
        result.min_margin_at = f'turn step at step {step}, {spec.repro(step)}'
    limit = geometry.stability_margin
    if margin < limit - SLACK:
        result.violations.append(Violation('stability', spec, step,
                                           f'turn margin about ({centre[0]:.4f}, {centre[1]:.4f})',
                                           margin, limit))
    gap = check_feet(check, turn_step.feet_after, spec, result, step, geometry.safety_margin)
    result.turn_min_gap = min(result.turn_min_gap, gap)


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
    #: Also walk the planned route (with turns) of every terrain (all but the slow policies).
    routes: bool = True
    #: Stop after this many more steps (at a terrain's end) so that a long audit runs in
    #: chunks, each resumed from the last one's checkpoint (None: until ``steps``).
    chunk_steps: int | None = None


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
              result: AuditResult | None = None,
              checkpoint: Callable[[AuditResult], None] | None = None) -> AuditResult:
    """Audit seeded terrains until ``steps`` steps are checked (or the seeds run out).

    The figures gather in ``result`` (a new one by default, or a resumed checkpoint's: the
    sweep then starts after its ``seeds_done`` seeds), so that a caller interrupted part way
    still has what was checked; ``checkpoint`` is called after every whole terrain.  With
    ``chunk_steps`` the sweep stops after that many more steps, at a terrain's end.
    """
    result = result if result is not None else AuditResult()
    began = time.perf_counter() - result.seconds
    seeds = iter(sweep.seeds) if sweep.seeds is not None else _count()
    for _ in range(result.seeds_done):  # a resumed sweep: those terrains were audited
        next(seeds, None)
    chunk_end = math.inf if sweep.chunk_steps is None else result.steps + sweep.chunk_steps
    geometry = Geometry()
    for seed in seeds:
        if result.steps >= min(sweep.steps, chunk_end):
            break
        spec, resolution = terrain_spec(seed, sweep.generators)
        try:
            terrain = generate(spec)
        except ValueError as error:
            result.skipped.append(f'{spec}: {error}')
            result.seeds_done += 1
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
        route, footholds = _route_with_turns(terrain, geometry) if sweep.routes else (None, None)
        if route is not None:
            for walk in route_walks_of_terrain(terrain, spec, seed, sweep.policies):
                audit_route(terrain, walk, result, max_steps=sweep.max_steps,
                            geometry=geometry, check=check, route=route, footholds=footholds)
                result.seconds = time.perf_counter() - began
                if progress is not None:
                    progress(result, sweep.steps)
        # A terrain is audited whole before it counts: a checkpoint resumes after it.
        result.seeds_done += 1
        if checkpoint is not None:
            checkpoint(result)
    result.seconds = time.perf_counter() - began
    return result


def _route_with_turns(terrain: Terrain, geometry: Geometry) -> tuple[Any, Any]:
    """Return the planned route of a terrain from its start and its foothold map.

    (None, None) without a route or a turn: a route without a turn is the straight walk from
    the generator's start, walked already.
    """
    from hexapod_planner.footholds import FootholdMap
    from hexapod_planner.route import NoRouteError, plan_route

    footholds = FootholdMap(terrain, geometry)
    try:
        route = plan_route(terrain, geometry, footholds=footholds)
    except (NoRouteError, TerrainError, ValueError):
        return None, None
    return (route, footholds) if route.turns else (None, None)


def route_walks_of_terrain(terrain: Terrain, spec: str, seed: int,
                           policies: Sequence[str]) -> list[WalkSpec]:
    """Return the route walks of one terrain: the generator's start, all but the slow policies."""  # noqa: E501 (one-line summary; shortening would reword it)
    start, goal = terrain.start_pose(), terrain.goal_line_x()
    return [WalkSpec(spec, start, float(goal), name, seed, route=True)
            for name in (canonical_name(p) for p in policies) if name not in SLOW_POLICIES]


def _count() -> Any:
    seed = 0
    while True:
        yield seed
        seed += 1
