"""Keeping a backend on a planned route: segment models and the turn at each segment end.

:class:`RouteFollower` is the one place that knows how a route is walked on an
undercarriage, used by :func:`hexapod_sim.execution.walk.run_route` (tools and tests) and by
the sim node (the graph): each straight segment is walked with its own walking model (the
backend switched to it with ``set_model``), and when the body reaches a segment's end the
robot turns in place to the next heading (:func:`hexapod_planner.turning.plan_turn` from the
snapped measured stance, each step executed through the backend's interlock) before the next
segment's model takes over, started where the body really is.
"""

from __future__ import annotations

import math
from typing import Any, Callable

from hexapod_planner.route import next_segment_model, Route, segment_extras
from .backends import Backend
from .outcome import SimOutcome


def _angle(a: float, b: float) -> float:
    """Return the smallest absolute difference of two headings, radians."""
    return abs(math.atan2(math.sin(a - b), math.cos(a - b)))


class RouteFollower:
    """Walks ``route`` segment by segment on ``backend`` (see the module docstring)."""

    def __init__(self, backend: Backend, route: Route, *,
                 turn_planner: Callable[..., list] | None = None) -> None:
        """Bind the backend and the route; :meth:`begin` puts the robot on segment 0."""
        if turn_planner is None:
            from hexapod_planner.turning import plan_turn as turn_planner  # noqa: N813
        self.backend = backend
        self.route = route
        self.turn_planner = turn_planner
        self.segment = -1
        #: Every turn made: (segment it leads into, its steps, their outcomes).
        self.turns: list[tuple[int, list[Any], list[SimOutcome]]] = []
        #: Why following stopped ('' while it goes on).
        self.failure = ''
        self._heading = backend.model.start.yaw
        self._pivot = backend.body_pose

    @property
    def last(self) -> bool:
        """Return whether the robot is on the last segment."""
        return self.route.is_last(self.segment)

    def begin(self) -> bool:
        """Switch to segment 0, turning first if its heading differs; False on failure."""
        self.segment = -1
        return self._enter(0)

    def at_segment_end(self) -> bool:
        """Return whether the body has reached the end of a segment that is not the last."""
        if self.segment < 0 or self.last:
            return False
        x, y, _ = self.backend.body_position
        model = self.backend.model
        return model.is_goal(type(model.initial_state())(model.index_of(x, y), ()))

    def advance(self) -> bool:
        """Turn to the next segment and switch to its model; False (see failure) on failure."""
        return self._enter(self.segment + 1)

    def extras(self) -> dict[str, str]:
        """Return the step-outcome extras naming the current segment's walking model."""
        return segment_extras(max(self.segment, 0), self.backend.model)

    def _enter(self, index: int) -> bool:
        segment = self.route.segments[index]
        backend = self.backend
        # Turn where the planned heading changes (the measured yaw of a physics backend
        # wanders by a fraction of a degree, which is no reason to turn).
        model = backend.model
        # The next model starts where the model says the body is: after a turn, the centre
        # the turn was planned about (its final feet are that model's initial stance); at
        # the start, the start pose; else the body snapped to the current model.
        origin = model.start if index == 0 else self._snapped()[0]
        if _angle(segment.heading, self._heading) > 1e-6:
            if not self._turn(index):
                return False
            origin = self._pivot
        self._heading = segment.heading
        backend.set_model(next_segment_model(model.terrain, model.geometry, self.route, index,
                                             origin, footholds=model.footholds,
                                             reward_exponent=model.reward_exponent,
                                             discretisation=model.discretisation))
        self.segment = index
        return True

    def _snapped(self) -> tuple[Any, Any]:
        """Return the body pose and feet of the current stance snapped to the model."""
        backend, model = self.backend, self.backend.model
        state = backend.model_state()
        if state is None:
            return backend.body_pose, backend.feet
        return model.body_pose(state), model.feet_points(state)

    def _turn(self, index: int) -> bool:
        backend, model = self.backend, self.backend.model
        heading = self.route.segments[index].heading
        # Plan from the model's stance (measured feet snapped to their footholds): a physics
        # backend's feet slip by millimetres, which must not void the turn.
        body, feet = self._snapped()
        self._pivot = body
        try:
            plan = self.turn_planner(model.terrain, model.geometry, body, feet, heading,
                                     footholds=model.footholds)
        except ValueError as error:
            self.failure = f'turn to segment {index} failed: {error}'
            return False
        outcomes: list[SimOutcome] = []
        self.turns.append((index, plan, outcomes))
        for step in plan:
            outcome = backend.execute_turn_step(step)
            outcomes.append(outcome)
            if not outcome.executed:
                self.failure = f'turn to segment {index} refused: {outcome.reason}'
                return False
        return True
