"""The safety interlock: a decision is checked before anything moves, and refused with a reason.

Checks, in order (the first failure is the reason):

1. the decision is well formed: six lift flags, six finite targets, a finite body advance
   that is not negative;
2. at least three legs stay on the ground;
3. every swing target is a foothold: its pad's edge at least the safety margin, in metres,
   from every forbidden cell (as a square), known mine (as a disc) and the map's edge, on
   the grid pre-filter's allowed cells and flat enough
   (:meth:`hexapod_planner.footholds.FootholdMap.why_not`), at the terrain's height, and
   within the step height of the leg's current foot;
4. clearance of the measured feet: every stance foot, where it actually stands, keeps the
   metric safety margin (:meth:`SafetyInterlock.clearance_problem`); a foot that physics put
   into the margin stops the walk rather than carry the body; and every foot about to be
   lifted stands outside it too (:meth:`SafetyInterlock.landing_problem`, the check
   ``landing``): a foot that landed inside the margin and could not be placed again is never
   lifted and forgotten, the walk stops there (:mod:`hexapod_sim.execution.landing`);
5. every stance target is the leg's current foot (a stance foot cannot move);
6. static stability: the centre of mass stays inside the stance feet's support polygon with
   at least the geometry's stability margin during the whole body shift
   (:func:`hexapod_planner.stability.margin_along_shift`);
7. reach: every foot is within the leg's reach and joint limits before and after the shift
   (:class:`hexapod_sim.physics.kinematics.LegKinematics`);
8. the model: the decision is the walking model's own transition for that action from the
   current stance (same body advance, same swing targets), so a forged decision that the
   physical checks let through (say, no leg lifted and the body pushed 0.15 m) cannot put the
   robot in a stance the model cannot represent (:meth:`SafetyInterlock.model_problem`).

A turn step (:class:`hexapod_planner.turning.TurnStep`) gets the same checks in
:meth:`SafetyInterlock.check_turn`, with the straight shift replaced by the rotation about
the body centre: every swing target a foothold inside its leg's 2-D turn workspace of the
body's end pose, the measured stance feet clear of the metric margin, every stance foot
inside its workspace and the stability margin at or above the minimum at every intermediate
pose of the rotation, and the reach before and after.

Both backends run it; a refused decision leaves the robot exactly as it was.
"""

from __future__ import annotations

from dataclasses import dataclass
import math

import numpy as np

from hexapod_msgs_py.domain import GaitDecision
from hexapod_msgs_py.legs import action_names, action_to_index, LEG_NAMES, NUM_LEGS
from hexapod_planner.model import WalkingModel
from hexapod_planner.stability import margin_along_shift
from hexapod_planner.turning import to_body, turn_margin, turn_poses, TurnStep, workspace_excess
from hexapod_terrain.grid import Pose2D
from .landing import check_landing, LandingReport
from ..physics.kinematics import LegKinematics, yaw_matrix

#: Numerical slack on the stability and reach checks, metres.
SLACK = 1e-9


@dataclass(frozen=True)
class InterlockVerdict:
    """The interlock's answer: allowed or refused (with the first reason)."""

    ok: bool
    reason: str = ''
    #: Which check refused: '', 'malformed', 'support', 'foothold', 'clearance', 'landing',
    #: 'stance', 'workspace' (turn steps), 'stability', 'reach', 'model'.
    check: str = ''
    #: Predicted smallest stability margin of the stance feet during the shift, metres.
    margin: float = math.nan
    #: Smallest metric gap, pad edge to forbidden geometry, of the measured stance feet and
    #: the swing targets, metres (nan when not measured).
    clearance: float = math.nan


class SafetyInterlock:
    """Checks gait decisions against the terrain, the mine margin, stability and reach."""

    #: The walk's hazard memory (:mod:`hexapod_sim.execution.hazard_memory`): a swing target
    #: within the margin of a hazard it remembers is refused too (None: not used).
    hazards = None

    def __init__(self, model: WalkingModel, *, kinematics: LegKinematics | None = None,
                 stance_tolerance: float = 0.03, max_advance: float | None = None,
                 workspace_tolerance: float = 0.01, yaw_tolerance: float = 0.05,
                 max_turn: float = math.radians(45.0)) -> None:
        """Bind the model's footholds and geometry; tolerances in metres and radians.

        ``workspace_tolerance`` is how far a measured stance foot may lie outside its turn
        workspace (physics moves a foot by millimetres), ``yaw_tolerance`` how far the measured
        heading may be from a turn step's start, ``max_turn`` the largest rotation of one step.
        """
        self._max_advance = max_advance
        self.workspace_tolerance = float(workspace_tolerance)
        self.yaw_tolerance = float(yaw_tolerance)
        self.max_turn = float(max_turn)
        self.model = model
        self.geometry = model.geometry
        self.footholds = model.footholds
        self.kinematics = kinematics or LegKinematics(model.geometry)
        self.stance_tolerance = float(stance_tolerance)
        # A body shift beyond a whole workspace length cannot keep a stance foot in reach.
        self.max_advance = float(max_advance if max_advance is not None
                                 else self.geometry.workspace_length + model.step_size)
        yaw = model.start.yaw
        self.direction = np.array([math.cos(yaw), math.sin(yaw)])

    def check(self, decision: GaitDecision, *, feet: np.ndarray, body_xy: np.ndarray,
              yaw: float, body_end_xy: np.ndarray | None = None) -> InterlockVerdict:
        """Return whether ``decision`` may run from feet (6, 3) and body ``body_xy``/``yaw``.

        The body is taken to move straight to ``body_end_xy`` (default: ``body_xy`` plus
        the decision's advance along the walking direction).
        """
        feet = np.asarray(feet, dtype=float).reshape(NUM_LEGS, 3)
        body_xy = np.asarray(body_xy, dtype=float)[:2]
        problem = self._malformed(decision)
        if problem:
            return InterlockVerdict(False, problem, 'malformed')
        lift = np.array(decision.lift, dtype=bool)
        targets = np.array(decision.targets, dtype=float)
        stance = [leg for leg in range(NUM_LEGS) if not lift[leg]]
        if len(stance) < 3:
            return InterlockVerdict(False, f'only {len(stance)} stance legs: at least three must '
                                           'stay on the ground', 'support')
        g = self.geometry
        refused = self._placement_refusal(lift, targets, feet, stance)
        if refused is not None:
            return refused
        clearance = self.smallest_gap(feet, targets, lift)
        for leg in stance:
            moved = float(np.hypot(*(targets[leg, :2] - feet[leg, :2])))
            if moved > self.stance_tolerance:
                return InterlockVerdict(
                    False, f'{LEG_NAMES[leg]} is a stance leg but its target is {moved:.3f} m '
                           'from its foot (a stance foot cannot move; stale decision?)', 'stance')
        advance = float(decision.body_advance)
        end = (body_xy + self.direction * advance if body_end_xy is None
               else np.asarray(body_end_xy, dtype=float)[:2])
        shift = end - body_xy
        distance = float(np.hypot(*shift))
        direction = tuple(shift / distance) if distance > 0 else tuple(self.direction)
        margin = margin_along_shift([tuple(feet[leg, :2]) for leg in stance], tuple(body_xy),
                                    direction, distance)
        if margin < g.stability_margin - SLACK:
            names = '+'.join(LEG_NAMES[leg] for leg in stance)
            return InterlockVerdict(
                False, f'static stability: margin {margin:.4f} m over the stance legs {names} '
                       f'falls below {g.stability_margin:.4f} m during the {distance:.3f} m '
                       'body shift', 'stability', margin, clearance)
        reach = self.reach_problem(feet=feet, targets=targets, lift=lift, body_xy=body_xy,
                                   body_end_xy=end, yaw=yaw)
        if reach:
            return InterlockVerdict(False, reach, 'reach', margin, clearance)
        problem = self.model_problem(decision, feet=feet, body_xy=body_xy)
        if problem:
            return InterlockVerdict(False, problem, 'model', margin, clearance)
        return InterlockVerdict(True, '', '', margin, clearance)

    def _placement_refusal(self, lift: np.ndarray, targets: np.ndarray, feet: np.ndarray,
                           stance: list[int]) -> InterlockVerdict | None:
        """Return the refusal for an unsafe swing target or measured stance foot, or None."""
        problem = self._swing_problem(lift, targets, feet)
        if problem:
            return InterlockVerdict(False, problem, 'foothold')
        problem = self.clearance_problem(feet, stance)
        if problem:
            return InterlockVerdict(False, problem, 'clearance',
                                    clearance=self.smallest_gap(feet, targets, lift))
        problem = self.landing_problem(feet, np.flatnonzero(lift))
        if problem:
            return InterlockVerdict(False, problem, 'landing',
                                    clearance=self.smallest_gap(feet, targets, lift))
        return None

    def landing_report(self, feet: np.ndarray, legs=None) -> LandingReport:
        """Return the landing check of measured feet (6, 3): gaps, and who is inside the margin."""
        return check_landing(self.footholds.clearance, feet, legs)

    def landing_problem(self, feet: np.ndarray, legs) -> str:
        """Return why a measured foot of ``legs`` (about to be lifted) is inside the margin, or ''."""  # noqa: E501 (one-line summary; shortening would reword it)
        return self.landing_report(feet, legs).problem

    def clearance_problem(self, feet: np.ndarray, legs: list[int]) -> str:
        """Return why a measured foot of ``legs`` breaks the metric safety margin, or ''."""
        metric = self.footholds.clearance
        feet = np.asarray(feet, dtype=float).reshape(NUM_LEGS, 3)
        gaps = metric.gap(feet[:, 0], feet[:, 1])
        for leg in legs:
            if not gaps[leg] >= self.geometry.safety_margin:
                x, y = float(feet[leg, 0]), float(feet[leg, 1])
                return f'{LEG_NAMES[leg]} measured foot {metric.why_not_landed(x, y)}'
        return ''

    def smallest_gap(self, feet: np.ndarray, targets: np.ndarray, lift: np.ndarray) -> float:
        """Return the smallest metric gap of the stance feet and swing targets, metres."""
        points = np.where(np.asarray(lift, dtype=bool)[:, None], targets, feet)
        return float(np.min(self.footholds.clearance.gap(points[:, 0], points[:, 1])))

    def for_model(self, model: WalkingModel) -> 'SafetyInterlock':
        """Return an interlock with the same settings bound to another (the next segment's) model."""  # noqa: E501 (one-line summary; shortening would reword it)
        other = type(self)(model, kinematics=self.kinematics,
                           stance_tolerance=self.stance_tolerance, max_advance=self._max_advance,
                           workspace_tolerance=self.workspace_tolerance,
                           yaw_tolerance=self.yaw_tolerance, max_turn=self.max_turn)
        other.hazards = self.hazards
        return other

    def check_turn(self, step: TurnStep, *, feet: np.ndarray, body_xy: np.ndarray,
                   yaw: float) -> InterlockVerdict:
        """Return whether a turn step may run from feet (6, 3) and body ``body_xy``/``yaw``.

        The body is taken to move from where it is to ``step.body_after`` (the planned
        centre and heading), the stance feet staying put.
        """
        feet = np.asarray(feet, dtype=float).reshape(NUM_LEGS, 3)
        body_xy = np.asarray(body_xy, dtype=float)[:2]
        problem = self._malformed_turn(step)
        if problem:
            return InterlockVerdict(False, problem, 'malformed')
        lift = np.zeros(NUM_LEGS, dtype=bool)
        lift[list(step.lifted)] = True
        stance = [leg for leg in range(NUM_LEGS) if not lift[leg]]
        if len(stance) < 3:
            return InterlockVerdict(False, f'only {len(stance)} stance legs: at least three must '
                                           'stay on the ground', 'support')
        g = self.geometry
        start = Pose2D(float(body_xy[0]), float(body_xy[1]), float(yaw))
        before, after = step.body_before, step.body_after
        off = math.hypot(start.x - before.x, start.y - before.y)
        turn_error = abs(math.remainder(start.yaw - before.yaw, math.tau))
        if off > self.stance_tolerance or turn_error > self.yaw_tolerance:
            return InterlockVerdict(False, f'the body is {off:.3f} m and {turn_error:.3f} rad '
                                           "from the turn step's start pose (stale step?)",
                                    'stance')
        # The measured heading, unwrapped next to the planned one, turns to the planned end.
        end = Pose2D(after.x, after.y, start.yaw + math.remainder(after.yaw - start.yaw,
                                                                  math.tau))
        targets = np.array(step.feet_after, dtype=float)
        refused = self._placement_refusal(lift, targets, feet, stance)
        if refused is not None:
            return refused
        clearance = self.smallest_gap(feet, targets, lift)
        for leg in np.flatnonzero(lift):
            excess = workspace_excess(g, leg, to_body(targets[leg], end))
            if excess > SLACK:
                return InterlockVerdict(False, f'{LEG_NAMES[leg]} target lies {excess:.3f} m '
                                               'outside its turn workspace', 'workspace')
        for leg in stance:
            moved = float(np.hypot(*(targets[leg, :2] - feet[leg, :2])))
            if moved > self.stance_tolerance:
                return InterlockVerdict(
                    False, f'{LEG_NAMES[leg]} is a stance leg but its target is {moved:.3f} m '
                           'from its foot (a stance foot cannot move; stale step?)', 'stance')
        poses = turn_poses(start, end)
        for leg in stance:
            excess = max(workspace_excess(g, leg, to_body(feet[leg], pose)) for pose in poses)
            if excess > self.workspace_tolerance:
                return InterlockVerdict(False, f'{LEG_NAMES[leg]} stance foot leaves its turn '
                                               f'workspace by {excess:.3f} m during the rotation',
                                        'workspace')
        margin = turn_margin([feet[leg] for leg in stance], start, end)
        if margin < g.stability_margin - SLACK:
            names = '+'.join(LEG_NAMES[leg] for leg in stance)
            return InterlockVerdict(
                False, f'static stability: margin {margin:.4f} m over the stance legs {names} '
                       f'falls below {g.stability_margin:.4f} m during the '
                       f'{math.degrees(end.yaw - start.yaw):.1f} deg rotation', 'stability',
                margin)
        reach = self._reach_at(((('before the turn', feet, start),
                                 ('after the turn', np.where(lift[:, None], targets, feet),
                                  end))))
        if reach:
            return InterlockVerdict(False, reach, 'reach', margin, clearance)
        return InterlockVerdict(True, '', '', margin, clearance)

    def _swing_problem(self, lift: np.ndarray, targets: np.ndarray, feet: np.ndarray) -> str:
        """Return why some swing target is not a foothold for its leg, or ''."""
        g = self.geometry
        terrain = self.model.terrain
        for leg in np.flatnonzero(lift):
            x, y, z = targets[leg]
            why = self.footholds.why_not(float(x), float(y))
            if not why and self.hazards is not None:
                why = self.hazards.why_not(float(x), float(y))
            if why:
                return f'{LEG_NAMES[leg]} target {why}'
            ground = terrain.elevation_at(float(x), float(y))
            if abs(z - ground) > g.max_foot_roughness + 1e-6:
                return (f'{LEG_NAMES[leg]} target height {z:.3f} m differs '
                        f'from the terrain ({ground:.3f} m)')
            if abs(z - feet[leg, 2]) > g.max_step_height + 1e-6:
                return (f'{LEG_NAMES[leg]} step height {abs(z - feet[leg, 2]):.3f} m exceeds '
                        f'{g.max_step_height:.3f} m')
        return ''

    def _reach_at(self, poses) -> str:
        """Return why some foot is out of reach at one of ``(when, feet, Pose2D)``, or ''."""
        g = self.geometry
        lift_pad = np.array([0.0, 0.0, g.foot_radius])
        for when, ground, pose in poses:
            centre = np.array([pose.x, pose.y, float(ground[:, 2].mean()) + g.standing_height])
            local = (ground + lift_pad - centre) @ yaw_matrix(pose.yaw)
            if self.kinematics.solve(local)[1].all():
                continue
            for solution in self.kinematics.inverse(local):
                if not solution.ok:
                    return f'reach {when}: {solution.reason}'
        return ''

    def _malformed_turn(self, step: TurnStep) -> str:
        """Return what is wrong with the shape of a turn step, or ''."""
        lifted = tuple(step.lifted)
        if len(set(lifted)) != len(lifted) or not all(
                isinstance(leg, (int, np.integer)) and 0 <= leg < NUM_LEGS for leg in lifted):
            return f'turn step lifts {lifted!r}: expected distinct leg indices 0..5'
        if len(step.feet_after) != NUM_LEGS or any(len(p) != 3 for p in step.feet_after):
            return f'turn step needs {NUM_LEGS} feet_after of (x, y, z)'
        values = [v for p in step.feet_after for v in p]
        for pose in (step.body_before, step.body_after):
            values += [pose.x, pose.y, pose.yaw]
        if not all(math.isfinite(v) for v in values):
            return 'turn step has a non-finite value'
        if math.hypot(step.body_after.x - step.body_before.x,
                      step.body_after.y - step.body_before.y) > 1e-6:
            return 'turn step moves the body centre: a turn rotates about it'
        turn = abs(math.remainder(step.body_after.yaw - step.body_before.yaw, math.tau))
        if turn > self.max_turn + SLACK:
            return (f'turn step rotates {math.degrees(turn):.1f} deg, more than the largest '
                    f'{math.degrees(self.max_turn):.1f} deg of one step')
        return ''

    def model_problem(self, decision: GaitDecision, *, feet: np.ndarray,
                      body_xy: np.ndarray) -> str:
        """Return why ``decision`` is not the model's transition from this stance, or ''."""
        model = self.model
        action = action_to_index(decision.lift)
        name = action_names(action) or 'no leg'
        if action not in model.actions:
            return f"action {name} is not in the walking model's stable action set"
        # The stance as the planner and the learner see it: the nearest model stance of the
        # measured feet and body (the one their decisions are made from).
        try:
            state = model.state_from_feet((float(body_xy[0]), float(body_xy[1])),
                                          [tuple(foot) for foot in feet])
        except ValueError as error:
            return f'the current stance is no stance of the walking model ({error})'
        targets = np.array(decision.targets, dtype=float)
        swing = np.array(decision.lift, dtype=bool)
        # Within half a sample of the model's advance and one sample of its swing targets:
        # the model is exact, so a real decision matches to rounding.
        advance_tolerance = 0.5 * model.step_size + 1e-6
        target_tolerance = model.step_size + 1e-6
        if not model.admissible(state, action):
            return f'action {name} is not admissible in the walking model from this stance'
        try:
            transition = model.step(state, action)
        except ValueError as error:
            return f'action {name}: {error}'
        predicted = np.array(model.feet_points(transition.next_state), dtype=float)
        miss = (float(np.max(np.hypot(*(targets[swing, :2] - predicted[swing, :2]).T)))
                if swing.any() else 0.0)
        if abs(decision.body_advance - transition.advance) <= advance_tolerance \
                and miss <= target_tolerance:
            return ''
        expected = (f'the model steps {transition.advance:.3f} m with its swing targets '
                    f"{miss:.3f} m from the decision's")
        return (f'decision {name} with body advance {decision.body_advance:.3f} m is not the '
                f"walking model's step from this stance ({expected})")

    def reach_problem(self, *, feet: np.ndarray, targets: np.ndarray, lift: np.ndarray,
                      body_xy: np.ndarray, body_end_xy: np.ndarray, yaw: float) -> str:
        """Return why some foot is out of reach before or after the shift, or ''."""
        end_feet = np.where(lift[:, None], targets, feet)
        return self._reach_at((
            ('before the shift', feet, Pose2D(float(body_xy[0]), float(body_xy[1]), yaw)),
            ('after the shift', end_feet, Pose2D(float(body_end_xy[0]), float(body_end_xy[1]),
                                                 yaw))))

    def _malformed(self, decision: GaitDecision) -> str:
        """Return what is wrong with the shape of a decision, or ''."""
        if len(decision.lift) != NUM_LEGS:
            return f'decision has {len(decision.lift)} lift flags, expected {NUM_LEGS}'
        if len(decision.targets) != NUM_LEGS or any(len(t) != 3 for t in decision.targets):
            return f'decision needs {NUM_LEGS} targets of (x, y, z)'
        if not all(math.isfinite(v) for t in decision.targets for v in t):
            return 'decision has a non-finite target'
        advance = decision.body_advance
        if not math.isfinite(advance) or advance < -SLACK:
            return f'body advance {advance!r} m: expected a finite distance >= 0'
        if advance > self.max_advance + SLACK:
            return (f'body advance {advance:.3f} m exceeds the largest possible shift '
                    f'{self.max_advance:.3f} m')
        return ''
