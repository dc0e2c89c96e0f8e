"""Route over the footprint map: straight segments with turns in place between them.

The robot's free gait walks straight: on each segment its six feet follow two lines (left
and right track) parallel to the heading.  :func:`plan_route` finds a sequence of segments
from the start pose to the goal line along which those tracks carry enough safe footholds,
in two stages:

1. **Corridor search.**  Body positions lie on a square lattice anchored at the start pose
   (spacing :attr:`RouteConfig.lattice_spacing`, axes along the start heading); headings are
   the directions of small integer lattice vectors, so a straight step always lands on a
   node.  For each heading the foothold map is resampled in that heading's frame and a
   lattice step is kept when both foot tracks, over the whole reach of the feet, have no run
   of non-footholds longer than :attr:`RouteConfig.max_gap`.  Consecutive windows overlap by
   the feet's whole reach, longer than any allowed gap, so a gap that two steps share is
   seen by one of them.  Dijkstra (``scipy.sparse.csgraph``) over (node, heading) states
   with turn edges between headings finds the cheapest route: length, plus a cost per turn
   and per radian turned, plus a clutter cost for tracks with few footholds.
2. **Walking-model check.**  Each segment of the candidate is walked with the walking model
   itself (a :class:`~hexapod_planner.model.WalkingModel` whose start is the segment start
   and whose ``stop_distance`` is the segment length), greedily, from the stance the
   previous turn leaves (the model's initial stance); each turn is planned with the turn
   planner (:func:`hexapod_planner.turning.plan_turn`) from the stance the walk ended in.
   A segment that deadlocks or a turn that fails removes the lattice edges concerned and
   the search runs again.

No route: :class:`NoRouteError` says why (how far the corridor reaches, or which checks
failed).  Pure numpy/scipy; no ROS.

Modules: :mod:`.segment` (:class:`Route`, :class:`Segment`, :class:`NoRouteError`),
:mod:`.lattice` (the corridor search, :class:`RouteConfig`), :mod:`.checks` (the walking-model
check), :mod:`.segments` (a segment's walking model and its step-outcome extras) and
:mod:`.planner` (:func:`plan_route`).
"""

from .lattice import RouteConfig
from .planner import plan_route
from .segment import NoRouteError, Route, Segment, TurnPlanner
from .segments import (greedy_walk, next_segment_model, segment_extras, segment_from_extras,
                       SEGMENT_KEYS, segment_model, SegmentInfo, SegmentModels)

__all__ = ['NoRouteError', 'Route', 'RouteConfig', 'Segment', 'SEGMENT_KEYS', 'SegmentInfo',
           'SegmentModels', 'TurnPlanner', 'greedy_walk', 'next_segment_model', 'plan_route',
           'segment_extras', 'segment_from_extras', 'segment_model']
