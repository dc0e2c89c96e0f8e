"""A segment's walking model: built from the route, walked greedily, named on the wire."""

from __future__ import annotations

import math

from hexapod_terrain.grid import Pose2D, Terrain
from .segment import Route
from ..footholds import FootholdMap
from ..geometry import Geometry
from ..model import WalkingModel, WalkState


def greedy_walk(model: WalkingModel, state: WalkState | None = None, *,
                max_steps: int = 10_000) -> tuple[WalkState, bool]:
    """Walk the model greedily (largest advance, then foot progress); return (stance, reached)."""
    state = state or model.initial_state()
    for _ in range(max_steps):
        if model.is_goal(state):
            return state, True
        moving = [t for t in model.evaluate_all(state) if t.moved]
        if not moving:
            return state, False
        state = max(moving, key=lambda t: (t.advance, t.foot_progress, -t.action)).next_state
    return state, model.is_goal(state)


def segment_model(terrain: Terrain, geometry: Geometry, route: Route, index: int, *,
                  footholds: FootholdMap | None = None, model_class: type = WalkingModel,
                  **options) -> WalkingModel:
    """Return the walking model of segment ``index``: its start, its stop or the goal line."""
    segment = route.segments[index]
    last = route.is_last(index) and route.goal_x is not None
    return model_class(terrain, geometry, start=segment.start,
                       goal_x=route.goal_x if route.goal_x is not None else None,
                       stop_distance=None if last else segment.length,
                       footholds=footholds, continuation=_continuation(route, index),
                       **options)


def _continuation(route: Route, index: int) -> Pose2D | None:
    """Return where the route goes on after segment ``index``: its end, the next heading."""
    if route.is_last(index):
        return None
    end = route.segments[index].end
    return Pose2D(end.x, end.y, route.segments[index + 1].heading)


def next_segment_model(terrain: Terrain, geometry: Geometry, route: Route, index: int,
                       body: Pose2D, *, footholds: FootholdMap | None = None,
                       model_class: type = WalkingModel, **options) -> WalkingModel:
    """Return segment ``index``'s model started where the body really is (after a turn).

    The start is the body's position with the segment's heading; the stop is the planned
    segment end projected on that heading (the last segment ends at the goal line), so a
    body a few millimetres off its planned place still ends where the route says.
    """
    segment = route.segments[index]
    start = Pose2D(body.x, body.y, segment.heading)
    last = route.is_last(index) and route.goal_x is not None
    stop = None
    if not last:
        end = segment.end
        along = ((end.x - body.x) * math.cos(segment.heading)
                 + (end.y - body.y) * math.sin(segment.heading))
        stop = max(0.0, round(along / terrain.resolution) * terrain.resolution)
    return model_class(terrain, geometry, start=start, goal_x=route.goal_x, stop_distance=stop,
                       footholds=footholds, continuation=_continuation(route, index),
                       **options)


#: Keys of a step outcome's extras that describe the walking model of the current segment
#: (``segment_next_yaw``: the heading after the segment's end, '' on the last segment).
SEGMENT_KEYS = ('segment', 'segment_x', 'segment_y', 'segment_yaw', 'segment_stop',
                'segment_next_yaw')
#: A segment named by step-outcome extras: (index, start pose, stop distance, next heading).
SegmentInfo = tuple[int, Pose2D, 'float | None', 'float | None']


def segment_extras(index: int, model: WalkingModel) -> dict[str, str]:
    """Return the extras that let another node rebuild ``model`` (segment_from_extras)."""
    stop = '' if model.stop_distance is None else repr(float(model.stop_distance))
    following = '' if model.continuation is None else repr(float(model.continuation.yaw))
    return {'segment': str(index), 'segment_x': repr(float(model.start.x)),
            'segment_y': repr(float(model.start.y)),
            'segment_yaw': repr(float(model.start.yaw)), 'segment_stop': stop,
            'segment_next_yaw': following}


def segment_from_extras(extras: dict) -> SegmentInfo | None:
    """Return the segment step-outcome extras name, or None when they name none."""
    try:
        index = int(extras['segment'])
        start = Pose2D(float(extras['segment_x']), float(extras['segment_y']),
                       float(extras['segment_yaw']))
        stop = float(extras['segment_stop']) if extras['segment_stop'] else None
        following = (float(extras['segment_next_yaw']) if extras.get('segment_next_yaw')
                     else None)
    except (KeyError, ValueError):
        return None
    numbers = [start.x, start.y, start.yaw] + ([] if following is None else [following])
    if not all(math.isfinite(v) for v in numbers) or index < 0 or (
            stop is not None and not (math.isfinite(stop) and stop >= 0)):
        return None
    return index, start, stop, following


class SegmentModels:
    """The walking model of each route segment a node is told of, built once per segment."""

    def __init__(self, base: WalkingModel) -> None:
        """Derive segment models from ``base`` (its terrain, geometry, goal and tables' key)."""
        self.base = base
        self._models: dict[tuple, WalkingModel] = {}

    def model(self, segment: SegmentInfo | None) -> WalkingModel:
        """Return the model of a segment from :func:`segment_from_extras` (None: the base)."""
        if segment is None:
            return self.base
        _, start, stop, following = segment
        key = (start, stop, following)
        if key not in self._models:
            if len(self._models) > 64:
                self._models.clear()
            base = self.base
            continuation = None
            if stop is not None and following is not None:
                continuation = Pose2D(start.x + math.cos(start.yaw) * stop,
                                      start.y + math.sin(start.yaw) * stop, following)
            # The base's class, so that a formulation's state key carries over.
            self._models[key] = type(base)(
                base.terrain, base.geometry, reward_exponent=base.reward_exponent,
                discretisation=base.discretisation, start=start, goal_x=base.goal_x,
                stop_distance=stop, footholds=base.footholds, continuation=continuation)
        return self._models[key]
