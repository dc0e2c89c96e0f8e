"""The sensed walk: scan, fuse, replan and decide on the map as sensed (no ROS).

At the start pose and after every executed step (a straight step, or a whole turn in place)
the detector and the depth sensor scan the truth and the :class:`SensedMap` fuses them.  The
route planner (:func:`hexapod_planner.route.plan_route`) plans on the optimistic map
(unswept ground counts as safe, except within ``near`` metres of the body, where the robot
plans its next turn on ground it knows); the policy decides every step on a walking model of
the sensed map, so every foothold it chooses lies on swept safe cells.  A route is replanned
at the end of each segment and when a cell its corridor relied on has become forbidden
(at most every ``replan_interval`` steps).

When no step is possible the walk waits: it scans again where it stands (up to
``max_waits`` sweeps), then replans; it ends with 'no safe route' and the reason when the
planner finds no route, or after ``max_stuck`` sweeps without progress.  Before a step is
made every swing foot is checked against the plain sensed foothold map (no forced planted
points, see :mod:`.planted`) and the swept cells; a step that fails the check is refused
and counted (must be 0).
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace
import math
import time
from typing import Any, Callable

import numpy as np

from hexapod_planner.footholds import FootholdMap
from hexapod_planner.geometry import Geometry
from hexapod_planner.model import WalkingModel
from hexapod_planner.route import NoRouteError, plan_route, Route, RouteConfig
from hexapod_terrain.grid import CellClass, Pose2D, Terrain, TerrainError
from hexapod_terrain.mapping import DetectorModel, SensedMap, SensedMapConfig
from hexapod_terrain.mapping.online import START_AREA
from hexapod_terrain.sensing import (DepthConfig, DepthSensor, DetectorConfig, MineDetector,
                                     Scan)
from .metrics import TruthGauge
from .planted import PlantedFootholds
from ..policy import Policy, prepare_for


@dataclass(frozen=True)
class SensedWalkConfig:
    """Sensors, map and waiting rules of a sensed walk."""

    detector: DetectorConfig = field(default_factory=DetectorConfig)
    depth: DepthConfig = field(default_factory=DepthConfig)
    #: The map's settings; None: matched to ``detector`` (:func:`matched_map_config`).
    mapping: SensedMapConfig | None = None
    #: Seed of the sensors' noise.
    seed: int = 0
    #: Sweeps in place before the route is replanned.
    max_waits: int = 3
    #: Sweeps without progress before the walk ends with 'no safe route'.
    max_stuck: int = 12
    #: Unswept ground within this distance of the body is not assumed safe by the planner, m.
    near: float = 0.5
    #: Fewest steps between two replans that a changed corridor asks for (a stuck walk and
    #: the end of a segment replan at once): false alarms on the corridor are frequent.
    replan_interval: int = 6
    #: Most sweeps in place at one pose to finish ground about to leave the detector's strip
    #: (0: never; see :meth:`SensedWalk.leaving_unfinished`).
    finish_sweeps: int = 4
    #: The route planner's settings: a candidate count, not the wall clock, bounds each
    #: plan, so that a walk is the same on a loaded machine as on an idle one.
    route: RouteConfig = field(default_factory=lambda: RouteConfig(max_candidates=12,
                                                                   time_limit=1e6))
    #: Turns in place, from the heading, that sweep the ground beside it when the walk is
    #: stuck (radians, tried in this order, once per place; see :meth:`SensedWalk.look_around`).
    look_offsets: tuple[float, ...] = (0.3, -0.3, 0.6, -0.6)

    def map_config(self, truth: Terrain | None = None) -> SensedMapConfig:
        """Return the map's settings (matched to the detector and the field's survey)."""
        if self.mapping is not None:
            return self.mapping
        return matched_map_config(self.detector, **({} if truth is None
                                                    else field_survey(truth)))


def field_survey(terrain: Terrain) -> dict[str, float]:
    """Return what is known of a field's kind before any sweep: mine density and largest radius.

    Read from the generator's parameters (the kind of field, as a survey states it), never
    from the mines' positions; fields of unknown kind get the densest defaults.
    """
    params = dict(terrain.metadata.get('params', {}))
    kind = terrain.metadata.get('generator')
    try:
        if kind == 'minefield':
            return {'prior_density': float(params['density']),
                    'max_mine_radius': float(params['radius'])}
        if kind == 'dense_minefield':
            low, high = float(params['radius_min']), float(params['radius_max'])
            area = math.pi * (low * low + low * high + high * high) / 3
            return {'prior_density': float(params['cover']) / area, 'max_mine_radius': high}
        if kind == 'mixed':
            return {'prior_density': float(params['mine_density_max']),
                    'max_mine_radius': float(params['mine_radius'])}
    except (KeyError, TypeError, ValueError):
        pass
    return {}


def matched_map_config(detector: DetectorConfig, **options: Any) -> SensedMapConfig:
    """Return a map configuration whose detector model is the detector's parameters."""
    model = DetectorModel(detection_probability=detector.detection_probability,
                          position_sigma=detector.position_sigma,
                          false_alarm_rate=detector.false_alarm_rate,
                          radius_sigma=detector.radius_sigma)
    return SensedMapConfig(detector=model, **options)


@dataclass
class SensedWalkResult:
    """What a sensed walk did, and how it measured against the truth."""

    reached_goal: bool = False
    end_reason: str = ''
    #: Straight steps, turn steps, sweeps in place (waits) and all sweeps.
    steps: int = 0
    turn_steps: int = 0
    waits: int = 0
    sweeps: int = 0
    replans: int = 0
    #: Turns in place made only to sweep the ground beside the heading (their turn steps
    #: count in ``turn_steps``).
    looks: int = 0
    #: Steps refused because a swing foot failed the plain sensed-map check (must be 0).
    refused: int = 0
    #: Smallest predicted stability margin over every straight and turn step, metres.
    min_margin: float = math.inf
    #: Body poses (x, y, yaw) after each executed step, the start first.
    path: list[tuple[float, float, float]] = field(default_factory=list)
    #: Every foot landing (x, y), the start stance first.
    landings: list[tuple[float, float]] = field(default_factory=list)
    #: Landings on a cell that was never swept when the foot landed (must be 0).
    unswept_landings: int = 0
    #: Truth measures (:class:`~.metrics.TruthGauge`).
    truth: dict[str, Any] = field(default_factory=dict)
    #: Seconds spent deciding (policy) and in total.
    decision_time: float = 0.0
    seconds: float = 0.0
    #: The robot's map at the end (for pictures), not serialised.
    sensed: SensedMap | None = field(default=None, repr=False)

    def to_json(self) -> dict[str, Any]:
        """Return the result as plain JSON values."""
        skip = {'sensed', 'path', 'landings'}
        values = {k: v for k, v in self.__dict__.items() if k not in skip}
        values['min_margin'] = self.min_margin if math.isfinite(self.min_margin) else None
        return values


def _wrap(angle: float) -> float:
    return math.remainder(angle, math.tau)


def corridor_mask(terrain: Terrain, route: Route, half_width: float) -> np.ndarray:
    """Return the cells within ``half_width`` of the route's segments."""
    row, col = np.mgrid[0:terrain.rows, 0:terrain.cols]
    x, y = terrain.cell_center(row + 0.0, col + 0.0)
    mask = np.zeros(terrain.classes.shape, dtype=bool)
    for segment in route.segments:
        cos, sin = math.cos(segment.heading), math.sin(segment.heading)
        dx, dy = x - segment.start.x, y - segment.start.y
        along = np.clip(cos * dx + sin * dy, 0.0, segment.length)
        px, py = segment.start.x + cos * along, segment.start.y + sin * along
        mask |= np.hypot(x - px, y - py) <= half_width
    return mask


class SensedWalk:
    """One sensed walk of one truth terrain (see the module docstring)."""

    def __init__(self, truth: Terrain, policy: Policy, *, geometry: Geometry | None = None,
                 config: SensedWalkConfig | None = None, learn: bool = False,
                 model_class: type = WalkingModel,
                 progress: Callable[[str], None] | None = None) -> None:
        """Set up the sensors on the truth and an empty map with the truth's geometry only."""
        self.geometry = geometry or Geometry()
        self.config = config or SensedWalkConfig()
        self.policy = policy
        self.learn = learn
        self.model_class = model_class
        self.progress = progress
        seed = self.config.seed
        self.detector = MineDetector(truth, self.config.detector, seed=seed)
        self.depth = DepthSensor(truth, self.config.depth, seed=None if seed is None
                                 else seed + 1)
        self.gauge = TruthGauge(truth, self.detector.mines, foot_radius=self.geometry.foot_radius)
        self.map = SensedMap(truth, self.config.map_config(truth))
        self.start = truth.start_pose()
        self.goal_x = truth.goal_line_x()
        self.body = self.start
        self.feet: list[tuple[float, float, float]] | None = None
        self.result = SensedWalkResult(sensed=self.map)
        self.scans: list[Scan] = []
        #: Per place (x, y): the heading when the body first looked around there, and the
        #: offsets tried (:meth:`look_around`).
        self._looked: dict[tuple[float, float], tuple[float, set[float]]] = {}

    # -- sensing ----------------------------------------------------------------------------
    def sense(self) -> None:
        """Sweep both sensors at the current body pose and fuse them."""
        scan = self.detector.scan(self.body)
        self.map.add_sweep(scan.scanned, [(d.x, d.y, d.radius) for d in scan.detections])
        samples = self.depth.scan(self.body)
        self.map.add_depth(samples.x, samples.y, samples.z)
        self.gauge.add_scan(scan)
        self.result.sweeps += 1

    def wait(self) -> None:
        """Sweep again in place (a step that only scans)."""
        self.result.waits += 1
        self.sense()

    def look_around(self) -> bool:
        """Turn in place to sweep the ground beside the heading; return whether it turned.

        The strip sweeps only ahead, so a walk stopped by reports ahead knows nothing of the
        ground beside it, where the way around lies.  Each offset of ``look_offsets`` from
        the heading the body had when it first looked at this place is tried once.
        """
        place = (round(self.body.x, 3), round(self.body.y, 3))
        base, tried = self._looked.setdefault(place, (self.body.yaw, set()))
        for offset in self.config.look_offsets:
            if offset in tried:
                continue
            tried.add(offset)
            heading = _wrap(base + offset)
            turned = Pose2D(self.body.x, self.body.y, heading)
            if self.leaving_unfinished(turned) or self._turn(heading):
                continue
            self.result.looks += 1
            return True
        return False

    def leaving_unfinished(self, body: Pose2D) -> bool:
        """Return whether moving to ``body`` leaves swept ground behind that is not cleared yet.

        The strip sweeps only ahead, so a cell that the move leaves behind the strip's near
        edge is never swept again (the robot does not walk backwards): a cell swept too few
        times to meet the risk bound, with no report raising it, would stay forbidden for
        good, and a band of them walls the robot in.  Such cells are swept again in place
        before the body moves on.  (Cells a turn leaves beside the strip are swept again when
        the walk comes that way.)
        """
        footprint = self.config.detector.footprint
        grid = self.map.grid
        leaving = footprint.cells(grid, self.body) & ~footprint.cells(grid, body)
        rows, cols = np.nonzero(leaving)
        x, y = grid.cell_center(rows + 0.0, cols + 0.0)
        along = (np.cos(body.yaw) * (x - body.x) + np.sin(body.yaw) * (y - body.y))
        leaving[rows[along >= footprint.near], cols[along >= footprint.near]] = False
        needed = self.map.risk.scans_needed(self.map.prior,
                                            self.map.config.detector.detection_probability)
        if not needed:
            return False
        # Cells near a report may never clear, however often they are swept: only the
        # sweep count says whether sweeping again can help.
        cleared = self.map.risk.threshold / int(np.count_nonzero(self.map.risk.kernel))
        unfinished = (leaving & self.map.swept() & (self.map.mines.scans < needed)
                      & (self.map.probability() > cleared))
        return bool(np.any(unfinished))

    def _land(self, points: list[tuple[float, float, float]],
              before: list[tuple[float, float, float]] | None) -> None:
        """Record the feet that moved (all of them when ``before`` is None)."""
        swept = self.map.swept()
        grid = self.map.grid
        for leg, point in enumerate(points):
            if before is not None and math.hypot(point[0] - before[leg][0],
                                                 point[1] - before[leg][1]) < 1e-9:
                continue
            self.result.landings.append((point[0], point[1]))
            self.gauge.add_landing(point[0], point[1])
            cell = grid.cell_of(point[0], point[1])
            if cell is None or not swept[cell]:
                self.result.unswept_landings += 1

    # -- planning ---------------------------------------------------------------------------
    def plan(self) -> Route:
        """Plan a route from the body on the optimistic map; NoRouteError if there is none."""
        optimistic = self.map.optimistic(self.body, self.config.near)
        # Ground the strip still covers clears by sweeping in place: near the body it counts
        # as optimistic too (only reports and the elevation hold there).
        strip = self.config.detector.footprint.cells(self.map.grid, self.body)
        classes = optimistic.classes.copy()
        classes[strip] = self.map.classes(optimistic=True)[strip]
        optimistic = replace(optimistic, classes=classes)
        route = plan_route(optimistic, self.geometry, self.body, self.goal_x,
                           config=self.config.route)
        self.result.replans += 1
        self._planned_at = self.result.steps
        self._planned_forbidden = optimistic.classes != CellClass.SAFE
        reach = self.geometry.foot_y + self.geometry.lateral_reach + 0.08
        self._corridor = corridor_mask(self.map.grid, route, reach)
        return route

    def route_broken(self) -> bool:
        """Return whether a cell the route's corridor relied on has become forbidden."""
        now = self.map.classes(optimistic=True)
        newly = (now != CellClass.SAFE) & ~self._planned_forbidden
        return bool(np.any(newly & self._corridor))

    def _model(self, start: Pose2D, stop: float | None) -> WalkingModel:
        sensed = self.map.terrain()
        footholds = PlantedFootholds(sensed, self.geometry, heading=start.yaw,
                                     feet=self.feet or [])
        return self.model_class(sensed, self.geometry, start=start, goal_x=self.goal_x,
                                stop_distance=stop, footholds=footholds)

    def _turn(self, heading: float) -> str:
        """Turn in place to ``heading`` on the sensed map; return '' or why it failed."""
        from hexapod_planner.turning import plan_turn

        sensed = self.map.terrain()
        try:
            steps = plan_turn(sensed, self.geometry, self.body, self.feet,
                              heading, footholds=FootholdMap(sensed, self.geometry))
        except (ValueError, TerrainError) as error:
            return f'turn failed: {error}'
        for step in steps:
            self._land(list(step.feet_after), list(step.feet_before))
            self.result.min_margin = min(self.result.min_margin, step.margin)
            self.result.turn_steps += 1
        if steps:
            self.feet = [tuple(p) for p in steps[-1].feet_after]
        self.body = Pose2D(self.body.x, self.body.y, heading)
        self.result.path.append((self.body.x, self.body.y, self.body.yaw))
        self.sense()
        return ''

    def _swing_ok(self, model: WalkingModel, points: list[tuple[float, float, float]]) -> bool:
        """Return whether every foot that moves lands on the plain sensed map, swept."""
        swept = self.map.swept()
        plain = FootholdMap.points_ok
        for leg, point in enumerate(points):
            if self.feet is not None and math.hypot(point[0] - self.feet[leg][0],
                                                    point[1] - self.feet[leg][1]) < 1e-9:
                continue
            cell = self.map.grid.cell_of(point[0], point[1])
            if cell is None or not swept[cell]:
                return False
            if not plain(model.footholds, np.array([point[0]]), np.array([point[1]]))[0]:
                return False
        return True

    # -- the loop ---------------------------------------------------------------------------
    def run(self, max_steps: int = 600) -> SensedWalkResult:
        """Walk until the goal, 'no safe route' or ``max_steps`` executed steps and sweeps."""
        began = time.perf_counter()
        result = self.result
        self.map.clear_area(START_AREA.cells(self.map.grid, self.start))
        self.sense()
        self.policy.reset()
        result.path.append((self.body.x, self.body.y, self.body.yaw))
        route: Route | None = None
        segment_start, stop = self.start, None
        stuck, reason, finishing = 0, '', 0
        while result.steps + result.turn_steps + result.waits < max_steps:
            if stuck >= self.config.max_stuck:
                result.end_reason = f'no safe route: {reason or "no safe foothold ahead"}'
                break
            if (stuck and stuck % self.config.max_waits == 0 and self.feet is not None
                    and self.look_around()):
                # New ground beside the heading is swept: plan again from the new heading.
                stuck, route = 1, None
                continue
            if route is None or (stuck and stuck % self.config.max_waits == 0):
                try:
                    route = self.plan()
                except NoRouteError as error:
                    reason = str(error)
                    stuck += 1
                    if stuck >= self.config.max_stuck or self.feet is None and stuck > 3:
                        result.end_reason = f'no safe route: {reason}'
                        break
                    self.wait()
                    continue
                first = route.segments[0]
                if self.feet is not None and abs(_wrap(first.heading - self.body.yaw)) > 1e-6:
                    turned = Pose2D(self.body.x, self.body.y, first.heading)
                    while (finishing < self.config.finish_sweeps
                           and self.leaving_unfinished(turned)):
                        finishing += 1
                        self.wait()
                    failure = self._turn(first.heading)
                    if failure:
                        reason = failure
                        stuck += 1
                        route = None
                        self.wait()
                        continue
                segment_start = Pose2D(self.body.x, self.body.y, first.heading)
                stop = None if len(route.segments) == 1 else first.length
            try:
                model = self._model(segment_start, stop)
                if self.feet is None:
                    state = model.initial_state()
                    self.feet = list(model.feet_points(state))
                    self._land(self.feet, None)
                else:
                    state = model.state_from_feet((self.body.x, self.body.y), self.feet)
            except (ValueError, TerrainError) as error:
                reason = str(error)
                stuck += 1
                self.wait()
                continue
            if model.is_goal(state):
                if stop is None:
                    result.reached_goal = True
                    result.end_reason = 'goal'
                    break
                route = None
                continue
            tick = time.perf_counter()
            prepare_for(self.policy, model)
            decision = self.policy.decide(model, state)
            transition = decision.transition
            result.decision_time += time.perf_counter() - tick
            if transition is None or not transition.moved:
                reason = str(decision.info.get('reason', 'no safe step ahead'))
                stuck += 1
                self.wait()
                continue
            points = list(model.feet_points(transition.next_state))
            if not self._swing_ok(model, points):
                result.refused += 1
                stuck += 1
                self.wait()
                continue
            if (finishing < self.config.finish_sweeps
                    and self.leaving_unfinished(model.body_pose(transition.next_state))):
                finishing += 1
                self.wait()
                continue
            if self.learn:
                self.policy.learn(model, transition, transition.next_state)
            self._land(points, self.feet)
            self.feet = points
            self.body = model.body_pose(transition.next_state)
            result.steps += 1
            result.min_margin = min(result.min_margin, transition.margin)
            result.path.append((self.body.x, self.body.y, self.body.yaw))
            stuck, reason, finishing = 0, '', 0
            self.sense()
            if model.is_goal(transition.next_state):
                if stop is None:
                    result.reached_goal = True
                    result.end_reason = 'goal'
                    break
                route = None
            elif (result.steps - self._planned_at >= self.config.replan_interval
                  and self.route_broken()):
                route = None
            if self.progress is not None and result.steps % 20 == 0:
                self.progress(f'sensed walk: {result.steps} steps, x={self.body.x:.2f} m')
        else:
            result.end_reason = 'max_steps'
        result.truth = self.gauge.summary()
        result.seconds = time.perf_counter() - began
        return result


def run_sensed_walk(truth: Terrain, policy: Policy, *, max_steps: int = 600,
                    **options: Any) -> SensedWalkResult:
    """Walk ``policy`` on ``truth`` as sensed (see :class:`SensedWalk`)."""
    return SensedWalk(truth, policy, **options).run(max_steps)
