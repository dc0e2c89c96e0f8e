"""Run a policy along a route: one walking model per straight segment, turns in between.

On each segment the policy walks that segment's model (:func:`~.episode.run_episode`, the
same ``(p, r)`` state, actions, T-map and Q-table as a straight walk, in the segment's
frame) from the stance the turn before it left (the model's initial stance), until the
segment's end; the policy is reset only once, so its tables carry over from segment to
segment.  Between segments the robot turns in place (:func:`hexapod_planner.turning.plan_turn`
from the stance the segment ended in); every turn step's margin and every foot of every
stance are checked against the terrain.
"""

from __future__ import annotations

from dataclasses import dataclass, field
import math
from typing import Any, Callable

from hexapod_planner.footholds import FootholdMap
from hexapod_planner.model import WalkingModel
from hexapod_planner.route import Route, segment_model
from .episode import Episode, run_episode, StepRecord
from .policy import Policy


@dataclass
class RouteEpisode:
    """What a walk along a route did."""

    #: One episode per segment walked (the last may have stopped early).
    segments: list[Episode] = field(default_factory=list)
    #: The walking model of each segment walked.
    models: list[WalkingModel] = field(default_factory=list)
    #: Steps of each turn made, in order.
    turn_steps: list[int] = field(default_factory=list)
    #: Smallest stability margin over every turn step, metres (inf without a turn).
    turn_min_margin: float = math.inf
    #: Feet of turn stances off a foothold (must be 0).
    turn_forbidden_footholds: int = 0
    reached_goal: bool = False
    end_reason: str = ''
    #: Body position at the end, map frame.
    final_position: tuple[float, float] = (0.0, 0.0)

    @property
    def steps(self) -> int:
        """Return the straight-walk steps made over all segments."""
        return sum(e.summary.steps for e in self.segments)

    @property
    def forbidden_footholds(self) -> int:
        """Return the feet off a foothold over every stance walked on (must be 0)."""
        return sum(e.summary.forbidden_footholds for e in self.segments) + (
            self.turn_forbidden_footholds)


def run_route_episode(route: Route, policy: Policy, *, geometry: Any = None,
                      footholds: FootholdMap | None = None, max_steps: int = 1000,
                      learn: bool = False, horizon: int = 11,
                      turn_planner: Callable[..., list] | None = None,
                      on_step: Callable[[int, StepRecord], None] | None = None,
                      on_turn: Callable[[int, list], None] | None = None,
                      terrain_name: str | None = None, terrain: Any = None,
                      **model_options: Any) -> RouteEpisode:
    """Walk ``policy`` along ``route`` on ``terrain`` (see the module docstring).

    ``on_step`` is told the segment index and the record of every step; ``on_turn`` the
    index of the segment a turn leads into and its steps (each
    :class:`hexapod_planner.turning.TurnStep`), before they are walked.
    """
    from hexapod_planner.geometry import Geometry

    if turn_planner is None:
        from hexapod_planner.turning import plan_turn as turn_planner  # noqa: N813
    if terrain is None:
        raise ValueError('run_route_episode: terrain is required')
    geometry = geometry or Geometry()
    footholds = footholds or FootholdMap(terrain, geometry)
    result = RouteEpisode()
    remaining = max_steps
    previous: tuple[WalkingModel, Any] | None = None
    for index, segment in enumerate(route.segments):
        model = segment_model(terrain, geometry, route, index, footholds=footholds,
                              **model_options)
        if previous is not None:
            last_model, last_state = previous
            feet = last_model.feet_points(last_state)
            try:
                steps = turn_planner(terrain, geometry, last_model.body_pose(last_state), feet,
                                     segment.heading, footholds=footholds)
            except ValueError as error:
                result.end_reason = f'turn failed: {error}'
                return result
            result.turn_steps.append(len(steps))
            if on_turn is not None:
                on_turn(index, steps)
            for step in steps:
                result.turn_min_margin = min(result.turn_min_margin, step.margin)
                result.turn_forbidden_footholds += sum(
                    not footholds.is_foothold(x, y) for x, y, _ in step.feet_after)
        report = None if on_step is None else (
            lambda record, index=index: on_step(index, record))
        episode = run_episode(model, policy, max_steps=remaining, learn=learn,
                              horizon=horizon, reset=index == 0, on_step=report,
                              terrain_name=terrain_name)
        result.segments.append(episode)
        result.models.append(model)
        remaining -= episode.summary.steps
        final = episode.states[-1]
        pose = model.body_pose(final)
        result.final_position = (pose.x, pose.y)
        if not model.is_goal(final):
            result.end_reason = episode.summary.end_reason
            return result
        previous = (model, final)
    result.reached_goal = True
    result.end_reason = 'goal'
    return result
