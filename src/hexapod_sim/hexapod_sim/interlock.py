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
   same metric margin (:meth:`SafetyInterlock.clearance_problem`); a foot that physics put
   into the margin stops the walk rather than carry the body;
5. every stance target is the leg's current foot (a stance foot cannot move);
6. static stability: the centre of mass stays inside the stance feet's support polygon with
   at least the geometry's stability margin during the whole body shift
   (:func:`hexapod_planner.stability.margin_along_shift`);
7. reach: every foot is within the leg's reach and joint limits before and after the shift
   (:class:`hexapod_sim.kinematics.LegKinematics`).

Both backends run it; a refused decision leaves the robot exactly as it was.
"""

from __future__ import annotations

from dataclasses import dataclass
import math

import numpy as np

from hexapod_msgs_py.domain import GaitDecision
from hexapod_msgs_py.legs import LEG_NAMES, NUM_LEGS
from hexapod_planner.model import WalkingModel
from hexapod_planner.stability import margin_along_shift
from .kinematics import LegKinematics, yaw_matrix

#: Numerical slack on the stability and reach checks, metres.
SLACK = 1e-9


@dataclass(frozen=True)
class InterlockVerdict:
    """The interlock's answer: allowed or refused (with the first reason)."""

    ok: bool
    reason: str = ''
    #: Which check refused: '', 'malformed', 'support', 'foothold', 'clearance', 'stance',
    #: 'stability', 'reach'.
    check: str = ''
    #: Predicted smallest stability margin of the stance feet during the shift, metres.
    margin: float = math.nan
    #: Smallest metric gap, pad edge to forbidden geometry, of the measured stance feet and
    #: the swing targets, metres (nan when not measured).
    clearance: float = math.nan


class SafetyInterlock:
    """Checks gait decisions against the terrain, the mine margin, stability and reach."""

    def __init__(self, model: WalkingModel, *, kinematics: LegKinematics | None = None,
                 stance_tolerance: float = 0.03, max_advance: float | None = None) -> None:
        """Bind the model's footholds and geometry; ``stance_tolerance`` in metres."""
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
        terrain = self.model.terrain
        for leg in np.flatnonzero(lift):
            x, y, z = targets[leg]
            why = self.footholds.why_not(float(x), float(y))
            if why:
                return InterlockVerdict(False, f'{LEG_NAMES[leg]} target {why}', 'foothold')
            ground = terrain.elevation_at(float(x), float(y))
            if abs(z - ground) > g.max_foot_roughness + 1e-6:
                return InterlockVerdict(False, f'{LEG_NAMES[leg]} target height {z:.3f} m differs '
                                               f'from the terrain ({ground:.3f} m)', 'foothold')
            if abs(z - feet[leg, 2]) > g.max_step_height + 1e-6:
                return InterlockVerdict(False, f'{LEG_NAMES[leg]} step height '
                                               f'{abs(z - feet[leg, 2]):.3f} m exceeds '
                                               f'{g.max_step_height:.3f} m', 'foothold')
        clearance = self.smallest_gap(feet, targets, lift)
        problem = self.clearance_problem(feet, stance)
        if problem:
            return InterlockVerdict(False, problem, 'clearance', clearance=clearance)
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
        return InterlockVerdict(True, '', '', margin, clearance)

    def clearance_problem(self, feet: np.ndarray, legs: list[int]) -> str:
        """Return why a measured foot of ``legs`` breaks the metric safety margin, or ''."""
        metric = self.footholds.clearance
        feet = np.asarray(feet, dtype=float).reshape(NUM_LEGS, 3)
        gaps = metric.gap(feet[:, 0], feet[:, 1])
        for leg in legs:
            if gaps[leg] < self.geometry.safety_margin:
                x, y = float(feet[leg, 0]), float(feet[leg, 1])
                return f'{LEG_NAMES[leg]} measured foot {metric.why_not(x, y)}'
        return ''

    def smallest_gap(self, feet: np.ndarray, targets: np.ndarray, lift: np.ndarray) -> float:
        """Return the smallest metric gap of the stance feet and swing targets, metres."""
        points = np.where(np.asarray(lift, dtype=bool)[:, None], targets, feet)
        return float(np.min(self.footholds.clearance.gap(points[:, 0], points[:, 1])))

    def reach_problem(self, *, feet: np.ndarray, targets: np.ndarray, lift: np.ndarray,
                      body_xy: np.ndarray, body_end_xy: np.ndarray, yaw: float) -> str:
        """Return why some foot is out of reach before or after the shift, or ''."""
        g = self.geometry
        end_feet = np.where(lift[:, None], targets, feet)
        rotation = yaw_matrix(yaw)
        lift_pad = np.array([0.0, 0.0, g.foot_radius])
        for when, ground, xy in (('before', feet, body_xy), ('after', end_feet, body_end_xy)):
            centre = np.array([*xy, float(ground[:, 2].mean()) + g.standing_height])
            local = (ground + lift_pad - centre) @ rotation
            if self.kinematics.solve(local)[1].all():
                continue
            for solution in self.kinematics.inverse(local):
                if not solution.ok:
                    return f'reach {when} the shift: {solution.reason}'
        return ''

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
