"""The search for a turn: depth first and greedy over statically stable turn steps."""

from __future__ import annotations

from dataclasses import dataclass
import math
from typing import Iterator, Sequence

import numpy as np

from hexapod_msgs_py.legs import LEG_NAMES, NUM_LEGS, swing_legs
from hexapod_terrain.grid import CELL_EPS, Pose2D, Terrain, TerrainError
from .steps import Point3, TurnError, TurnStep
from .sweep import sweep_excess, to_body, to_map, TOLERANCE, turn_margin, workspace_excess
from ..actions import stable_actions
from ..footholds import FootholdMap
from ..geometry import Geometry
from ..stability import stability_margin


#: Default largest body rotation of one turn step, radians.  The 2-D workspace allows about
#: 25 degrees; in PyBullet the stance feet slip by about 9 mm over such a step and 7 mm
#: over 20 degrees (turn_bench), for no more steps in a quarter turn.
MAX_ROTATION = math.radians(20.0)
#: Step rotation of the fall-back search: more than the workspace ever allows.
FULL_ROTATION = math.radians(45.0)
#: How far a start foot may lie outside its turn workspace, metres: a measured stance
#: (physics) is a few millimetres off the model's, as the interlock allows.
START_TOLERANCE = 0.01


@dataclass(frozen=True)
class _Node:
    """A stance of the search: how far the body has turned and where the feet are."""

    turned: float
    feet: tuple[Point3, ...]
    last: tuple[int, ...]
    #: Steps in a row that moved feet without turning the body.
    idle: int = 0


class _TurnPlanner:
    """Depth-first search for the steps of one turn (see the module docstring)."""

    #: Rotation resolution of the search, radians.
    ANGLE_STEP = math.radians(0.5)
    #: Further rotation a swing foot is placed for: as much as its workspace allows, or a
    #: gentle stride that keeps the feet nearer their workspace centres, radians.
    FULL_STRIDE = math.radians(60.0)
    GENTLE_STRIDE = math.radians(10.0)
    #: Feet-only steps allowed in a row before the final heading (on held-out minefields one
    #: finds as many turns as more, in fewer steps).
    MAX_IDLE = 1

    def __init__(self, terrain: Terrain, geometry: Geometry, body: Pose2D,
                 feet: tuple[Point3, ...], target_yaw: float, footholds: FootholdMap,
                 max_steps: int, budget: int, max_rotation: float, long_way: bool = False,
                 final: tuple[Point3, ...] | None = None) -> None:
        self.terrain = terrain
        self.geometry = geometry
        self.body = body
        self.footholds = footholds
        self.target_yaw = float(target_yaw)
        self.total = math.remainder(self.target_yaw - body.yaw, math.tau)
        if long_way:
            self.total -= math.copysign(math.tau, self.total)
        self.sign = 1.0 if self.total >= 0 else -1.0
        self.amount = abs(self.total)
        self.max_steps = max_steps
        self.budget = budget
        self.max_rotation = max_rotation
        self.expanded = 0
        self.failure = ''
        self._landings: dict[tuple, Point3 | None] = {}
        self.start = _Node(0.0, feet, ())
        # A measured start foot may lie a little outside its workspace; until it lifts it
        # may ride the rotation as long as it gets no further out.
        self.slack = [max(TOLERANCE, workspace_excess(geometry, leg, to_body(feet[leg], body)))
                      for leg in range(NUM_LEGS)]
        self.final = final if final is not None else self._final_feet()
        self.lift_sets = sorted({tuple(swing_legs(a)) for a in stable_actions(geometry)},
                                key=lambda legs: -len(legs))
        spacing = min(terrain.resolution, 0.01)
        self.grids = []
        for leg in range(NUM_LEGS):
            x_min, x_max, y_min, y_max = geometry.turn_workspace(leg)
            xs = np.arange(x_min, x_max + 1e-9, spacing)
            ys = np.arange(y_min, y_max + 1e-9, spacing)
            gx, gy = np.meshgrid(xs, ys)
            self.grids.append((gx.ravel(), gy.ravel()))

    def _final_feet(self) -> tuple[Point3, ...]:
        from ..model import WalkingModel  # the model imports this package's modules too

        start = Pose2D(self.body.x, self.body.y, self.target_yaw)
        try:
            model = WalkingModel(self.terrain, self.geometry, start=start,
                                 footholds=self.footholds)
            return model.feet_points(model.initial_state())
        except TerrainError as error:
            raise TurnError(f'turn to yaw {self.target_yaw:.3f} rad: no straight-walk stance '
                            f'at the new heading ({error})') from None

    # -- poses --------------------------------------------------------------------------------
    def pose(self, turned: float) -> Pose2D:
        """Return the body pose after turning ``turned`` (>= 0) toward the target."""
        if abs(turned - self.amount) <= 1e-12:
            return Pose2D(self.body.x, self.body.y, self.target_yaw)
        return Pose2D(self.body.x, self.body.y, self.body.yaw + self.sign * turned)

    def allowance(self, leg: int, x: np.ndarray, y: np.ndarray, turned: float,
                  cap: float) -> np.ndarray:
        """Return, per map foot, how much further the body can turn (<= cap) keeping it inside."""  # noqa: E501 (one-line summary; shortening would reword it)
        count = int(math.floor(cap / self.ANGLE_STEP + 1e-9))
        thetas = np.append(np.arange(1, count + 1) * self.ANGLE_STEP, cap)
        yaws = self.body.yaw + self.sign * (turned + thetas)
        dx, dy = np.asarray(x)[:, None] - self.body.x, np.asarray(y)[:, None] - self.body.y
        cos, sin = np.cos(yaws)[None, :], np.sin(yaws)[None, :]
        lx, ly = cos * dx + sin * dy, -sin * dx + cos * dy
        x_min, x_max, y_min, y_max = self.geometry.turn_workspace(leg)
        inside = ((lx >= x_min - TOLERANCE) & (lx <= x_max + TOLERANCE)
                  & (ly >= y_min - TOLERANCE) & (ly <= y_max + TOLERANCE))
        exits = np.where(inside.all(axis=1), len(thetas), np.argmin(inside, axis=1))
        reach = np.concatenate([[0.0], thetas])
        return reach[exits]

    # -- steps --------------------------------------------------------------------------------
    def done(self, node: _Node) -> bool:
        """Return whether a node is the final stance at the target heading."""
        return abs(node.turned - self.amount) <= 1e-12 and node.feet == self.final

    def options(self, node: _Node) -> Iterator[tuple[TurnStep, _Node]]:
        """Yield the steps from a node, the most promising first.

        Per lift set (those that did not just swing and the largest first): the largest
        rotation the stance allows with the swing feet placed for the most further rotation;
        then a gentle stride (feet nearer their workspace centres, larger margins); then no
        rotation, only moving the feet.
        """
        g = self.geometry
        before = self.pose(node.turned)
        limits = [self.leg_rotation(node, leg) for leg in range(NUM_LEGS)]
        sets = sorted(self.lift_sets, key=lambda legs: (bool(set(legs) & set(node.last)),
                                                        -len(legs)))
        for lifted in sets:
            stance = [leg for leg in range(NUM_LEGS) if leg not in lifted]
            margin = turn_margin([node.feet[leg] for leg in stance], before, before)
            if margin < g.stability_margin - TOLERANCE:
                self.failure = self.failure or 'lifting any leg set loses static stability'
                continue
            rotation = min([self.max_rotation] + [limits[leg] for leg in stance])
            gentle = min(rotation, self.GENTLE_STRIDE)
            variants = ((rotation, self.FULL_STRIDE), (gentle, self.GENTLE_STRIDE),
                        (0.0, self.FULL_STRIDE))
            # Feet-only steps re-place feet for the next rotation; more than a few in a row
            # before the final heading only wander (at it, they are the last steps).
            idle_ok = node.idle < self.MAX_IDLE or self.amount - node.turned <= 1e-12
            for delta, stride in dict.fromkeys(variants):
                if delta <= 0 and not idle_ok:
                    continue
                option = self._option(node, lifted, stance, delta, stride)
                if option is not None:
                    yield option

    def stance_holds(self, node: _Node, stance: Sequence[int], turned: float) -> bool:
        """Return whether every stance foot stays in its workspace while the body turns on."""
        before, after = self.pose(node.turned), self.pose(turned)
        return all(sweep_excess(self.geometry, leg, node.feet[leg], before, after.yaw)
                   <= (self.slack[leg] if node.feet[leg] == self.start.feet[leg] else TOLERANCE)
                   for leg in stance)

    def leg_rotation(self, node: _Node, leg: int) -> float:
        """Return the largest rotation (the rest of the turn, or a multiple of ANGLE_STEP) a stance foot allows."""  # noqa: E501 (one-line summary; shortening would reword it)
        remaining = self.amount - node.turned
        if self.stance_holds(node, (leg,), self.amount):
            return remaining
        # The excess over the rotation is a maximum over a growing interval: monotone, bisect.
        low, high = 0, int(math.ceil(remaining / self.ANGLE_STEP))
        while high - low > 1:
            middle = (low + high) // 2
            if self.stance_holds(node, (leg,), node.turned + middle * self.ANGLE_STEP):
                low = middle
            else:
                high = middle
        return low * self.ANGLE_STEP

    def _option(self, node: _Node, lifted: tuple[int, ...], stance: list[int], delta: float,
                stride: float) -> tuple[TurnStep, _Node] | None:
        """Return the step lifting ``lifted`` with body rotation ``delta``, or None."""
        g = self.geometry
        before = self.pose(node.turned)
        turned = node.turned + delta
        if self.amount - turned <= 1e-12:
            turned = self.amount
        after = self.pose(turned)
        if not self.stance_holds(node, stance, turned):
            return None
        feet = list(node.feet)
        moved = []
        for leg in lifted:
            landing = self._landing(leg, node.feet[leg], turned, stride)
            if landing is None:
                self.failure = (f'{LEG_NAMES[leg]} has no foothold in its turn workspace '
                                f'at yaw {after.yaw:.3f} rad')
                return None
            # A leg that would land where it stands stays down if it can ride the rotation.
            if (landing != node.feet[leg]
                    or sweep_excess(g, leg, landing, before, after.yaw) > TOLERANCE):
                feet[leg] = landing
                moved.append(leg)
        if delta <= 0 and not moved:
            return None
        stance_feet = [node.feet[leg] for leg in range(NUM_LEGS) if leg not in moved]
        margin = turn_margin(stance_feet, before, after)
        if margin < g.stability_margin - TOLERANCE:
            return None
        step = TurnStep(lifted=tuple(moved), body_before=before, body_after=after,
                        feet_before=node.feet, feet_after=tuple(feet), margin=margin)
        idle = node.idle + 1 if turned == node.turned else 0
        return step, _Node(turned, tuple(feet), tuple(moved), idle)

    def _landing(self, leg: int, foot: Point3, turned: float, stride: float) -> Point3 | None:
        """Return where a swing foot lands, or None when no foothold is in its workspace.

        Its final foothold when that holds for the rest of the turn; otherwise the foothold
        that allows the most further rotation up to ``stride``, nearest the place from which
        the body's next ``stride`` would carry the foot through its workspace centre.
        """
        key = (leg, foot[2], turned, stride)
        if key not in self._landings:
            self._landings[key] = self._compute_landing(leg, foot, turned, stride)
        return self._landings[key]

    def _compute_landing(self, leg: int, foot: Point3, turned: float,
                         stride: float) -> Point3 | None:
        g = self.geometry
        after = self.pose(turned)
        final = self.final[leg]
        remaining = self.amount - turned
        if (workspace_excess(g, leg, to_body(final, after)) <= TOLERANCE
                and abs(final[2] - foot[2]) <= g.max_step_height + 1e-9
                and sweep_excess(g, leg, final, after, self.target_yaw) <= TOLERANCE):
            return final
        cap = min(remaining, stride)
        if cap >= remaining - 1e-12:
            ideal = final[:2]
        else:
            # The nominal foot of the pose half a stride on: the stride centres it.
            ideal = to_map(self.geometry.nominal_foot(leg), self.pose(turned + cap / 2))
        gx, gy = self.grids[leg]
        cos, sin = math.cos(after.yaw), math.sin(after.yaw)
        x = after.x + cos * gx - sin * gy
        y = after.y + sin * gx + cos * gy
        ok = self.footholds.points_ok(x, y)
        if not ok.any():
            return None
        x, y = x[ok], y[ok]
        z = self._elevations(x, y)
        ok = np.abs(z - foot[2]) <= g.max_step_height + 1e-9
        if not ok.any():
            return None
        x, y, z = x[ok], y[ok], z[ok]
        reach = self.allowance(leg, x, y, turned, cap) if cap > 0 else np.zeros(len(x))
        distance = np.hypot(x - ideal[0], y - ideal[1])
        best = int(np.lexsort((distance, -np.round(reach / self.ANGLE_STEP)))[0])
        return float(x[best]), float(y[best]), float(z[best])

    def _elevations(self, x: np.ndarray, y: np.ndarray) -> np.ndarray:
        """Return the terrain elevation under map points (vectorised ``elevation_at``)."""
        t = self.terrain
        gc, gr = t.world_to_grid(x, y)
        col = np.clip(np.floor(gc + CELL_EPS).astype(int), 0, t.cols - 1)
        row = np.clip(np.floor(gr + CELL_EPS).astype(int), 0, t.rows - 1)
        return t.elevation[row, col].astype(float)

    def blocked_band(self) -> str:
        """Return why a leg cannot get across the turn, or '' (a quick test before the search).

        A leg whose workspace holds no candidate foothold over a band of headings wider than
        one step may rotate must stand in it or be lifted across it in one step: neither.
        Only the foothold map's cell pre-filter is asked (cheap, and never stricter than the
        whole test), so a band found here is one the search cannot cross.
        """
        terrain = self.terrain
        allowed = self.footholds.grid_ok
        count = int(math.ceil(self.amount / self.ANGLE_STEP))
        turned = np.minimum(np.arange(count + 1) * self.ANGLE_STEP, self.amount)
        yaws = self.body.yaw + self.sign * turned
        cos, sin = np.cos(yaws)[:, None], np.sin(yaws)[:, None]
        for leg in range(NUM_LEGS):
            gx, gy = self.grids[leg]
            x = self.body.x + cos * gx[None, :] - sin * gy[None, :]
            y = self.body.y + sin * gx[None, :] + cos * gy[None, :]
            gc, gr = terrain.world_to_grid(x, y)
            col = np.floor(gc + CELL_EPS).astype(int)
            row = np.floor(gr + CELL_EPS).astype(int)
            inside = (row >= 0) & (row < terrain.rows) & (col >= 0) & (col < terrain.cols)
            ok = np.zeros(x.shape, dtype=bool)
            ok[inside] = allowed[row[inside], col[inside]]
            empty = ~ok.any(axis=1)
            run = 0
            for k, none in enumerate(empty):
                run = run + 1 if none else 0
                # run samples without a foothold span at least (run - 1) angle steps.
                if (run - 1) * self.ANGLE_STEP >= self.max_rotation:
                    return (f'{LEG_NAMES[leg]} has no foothold in its turn workspace from yaw '
                            f'{yaws[k - run + 1]:.3f} to {yaws[k]:.3f} rad, more than one step '
                            f'of at most {math.degrees(self.max_rotation):.0f} deg can cross')
        return ''

    def search(self) -> list[TurnStep]:
        """Return the steps of the turn, or raise TurnError."""
        if self.done(self.start):
            return []
        seen = {self._key(self.start)}
        path: list[TurnStep] = []
        stack = [self.options(self.start)]
        while stack:
            if self.expanded >= self.budget:
                break
            try:
                step, child = next(stack[-1])
            except StopIteration:
                stack.pop()
                if path:
                    path.pop()
                continue
            self.expanded += 1
            key = self._key(child)
            if key in seen:
                continue
            seen.add(key)
            path.append(step)
            if self.done(child):
                return path
            if len(path) >= self.max_steps:
                path.pop()
                continue
            stack.append(self.options(child))
        raise TurnError(f'no statically stable turn from yaw {self.body.yaw:.3f} to '
                        f'{self.target_yaw:.3f} rad at ({self.body.x:.3f}, {self.body.y:.3f}) '
                        f'within {self.max_steps} steps: {self.failure or "search exhausted"}')

    @staticmethod
    def _key(node: _Node) -> tuple:
        return (round(node.turned, 6),
                tuple((round(f[0], 4), round(f[1], 4)) for f in node.feet))


def plan_turn(terrain: Terrain, geometry: Geometry, body: Pose2D,
              feet: Sequence[tuple[float, float, float]], target_yaw: float,
              *, footholds: FootholdMap | None = None, max_steps: int = 48,
              budget: int = 1000, max_rotation: float = MAX_ROTATION) -> list[TurnStep]:
    """Return the steps that turn the robot in place from body.yaw to target_yaw.

    The final stance's feet are those of
    ``WalkingModel(terrain, geometry, start=Pose2D(body.x, body.y, target_yaw)).initial_state()``,
    so the next straight segment starts from it.  The turn goes the short way round, or the
    long way when the short way finds no turn (see the module docstring).
    ``feet`` are six map points (x, y, z), leg order, each inside its turn workspace of
    ``body`` (a measured stance may be up to :data:`START_TOLERANCE` outside);
    ``max_rotation`` bounds the body rotation of one step (radians) in the first search
    (the fall-backs, with a quarter of the ``budget`` each, let steps rotate as far as the
    workspace allows); ``max_steps`` bounds the turn and ``budget`` the steps the search tries.
    Raises :class:`TurnError` when no safe, statically stable turn is found.
    """  # noqa: E501 (the interface's docstring)
    footholds = footholds or FootholdMap(terrain, geometry)
    points = tuple(tuple(float(v) for v in foot) for foot in feet)
    if len(points) != NUM_LEGS or any(len(p) != 3 for p in points):
        raise TurnError(f'feet: expected {NUM_LEGS} points (x, y, z), got {len(points)}')
    if not all(math.isfinite(v) for v in (body.x, body.y, body.yaw, target_yaw)):
        raise TurnError('plan_turn: body pose and target_yaw must be finite')
    for leg, point in enumerate(points):
        excess = workspace_excess(geometry, leg, to_body(point, body))
        if excess > START_TOLERANCE:
            raise TurnError(f'feet[{leg}]: ({point[0]:.3f}, {point[1]:.3f}) lies {excess:.3f} m '
                            f'outside the turn workspace of {LEG_NAMES[leg]}')
    margin = stability_margin([p[:2] for p in points], (body.x, body.y))
    if margin < geometry.stability_margin - TOLERANCE:
        raise TurnError(f'the start stance has stability margin {margin:.4f} m, below '
                        f'{geometry.stability_margin:.4f} m')
    first: TurnError | None = None
    final = None
    # The short way, then the long way; each with steps of at most max_rotation first, then
    # as large as the workspace allows (a leg may have to cross, in the air, a band of
    # headings at which its workspace holds no foothold).
    for long_way in (False, True):
        for rotation in dict.fromkeys((max_rotation, max(max_rotation, FULL_ROTATION))):
            # The fall-backs rarely need a long search: a quarter of the budget each.
            share = budget if first is None else max(1, budget // 4)
            planner = _TurnPlanner(terrain, geometry, body, points, target_yaw, footholds,
                                   max_steps=max_steps, budget=share, max_rotation=rotation,
                                   long_way=long_way, final=final)
            final = planner.final
            if planner.amount < 1e-9:
                return planner.search()
            try:
                blocked = planner.blocked_band()
                if blocked:
                    raise TurnError(f'no statically stable turn from yaw {body.yaw:.3f} to '
                                    f'{target_yaw:.3f} rad at ({body.x:.3f}, {body.y:.3f}): '
                                    f'{blocked}')
                return planner.search()
            except TurnError as error:
                first = first or error
    raise TurnError(f'{first} (nor the long way round, nor with larger steps)')
