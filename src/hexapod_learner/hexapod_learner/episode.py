"""Run a policy on the walking model: per-step records and a summary of the walk.

A walk starts from the model's start stance (or a given one) and ends at the goal line, in
a deadlock (no admissible action changes the stance), when the policy cannot make a step
(e.g. the cyclic tripod needs a forbidden foothold), when a step leaves the stance as it is
(never looped on), or after ``max_steps`` steps.

Scoring is honest: the K-step distance is capped at the goal line (a walk earns nothing past
it), ``steps_to_goal`` is the whole-walk measure, and ``decision_time`` is measured the same
way for every policy: from before the stance is evaluated (the heuristic's real cost) to after
the policy has learnt from the step.  What a policy prepares once per terrain
(``policy.prepare(model)``, e.g. the composed controller's complexity profile) is done before
the walk, untimed, as a robot does it when the terrain loads.  Every stance walked on is checked
independently of the policy: each foot must be on a foothold of the terrain
(:meth:`FootholdMap.is_foothold`) and the summary counts the feet that are not (must be 0).
"""

from __future__ import annotations

from dataclasses import asdict, dataclass, field
import math
import time
from typing import Any, Callable

from hexapod_planner.model import Transition, WalkingModel, WalkState
from .policy import cache_for, Decision, Policy, prepare_for

Point3 = tuple[float, float, float]
#: Executes a predicted step and returns the stance actually reached (default: the prediction).
Executor = Callable[[Transition], WalkState]


@dataclass(frozen=True)
class StepRecord:
    """One step of a walk."""

    #: Index of the step in the walk, from 0.
    step: int
    #: The 12 discrete levels (p of six legs, then r) of the stance decided on.
    levels: tuple[int, ...]
    #: The table key of that stance.
    key: int
    action: int
    #: Readable action, e.g. 'R1+L2+R3'.
    action_name: str
    #: Method that made the decision (one of hexapod_msgs_py.domain.METHODS).
    method: str
    #: Reward ``c`` of the step made, and the body advance ``l`` in metres.
    reward: float
    advance: float
    #: Predicted smallest stability margin during the body shift, metres.
    margin: float
    #: Body pose (x, y, yaw) in the map frame before and after the step.
    body_before: tuple[float, float, float]
    body_after: tuple[float, float, float]
    #: Target footholds of the decision, map frame, leg order.
    targets: tuple[Point3, ...]
    #: Footholds actually reached, map frame, leg order.
    feet: tuple[Point3, ...]
    #: Seconds the policy took: stance evaluation, decision and learning from the step.
    decision_time: float
    #: Body distance walked after the step, metres.
    distance: float
    #: Extra facts from the decision (T-map hit, complexity, ...), JSON-friendly.
    info: dict[str, Any] = field(default_factory=dict)

    def to_json(self) -> dict[str, Any]:
        """Return the record as plain JSON values."""
        return asdict(self)


@dataclass
class EpisodeSummary:
    """How a walk went."""

    policy: str
    terrain: str
    #: Steps made.
    steps: int = 0
    #: Body distance walked, metres.
    distance: float = 0.0
    #: Body distance walked within the first ``horizon`` steps, capped at the goal line, metres.
    distance_in_horizon: float = 0.0
    horizon: int = 11
    #: Distance left to the goal line along the walking direction, metres (0 at the goal).
    distance_to_goal: float = 0.0
    reached_goal: bool = False
    #: Steps made to reach the goal line (None when the walk did not reach it).
    steps_to_goal: int | None = None
    #: The walk ended in a deadlock: no admissible action changes the stance.
    deadlocked: bool = False
    #: Why the walk ended: 'goal', 'deadlock', 'max_steps', 'no_progress' or the policy's reason.
    end_reason: str = ''
    #: Feet found off a foothold over every stance walked on (must be 0).
    forbidden_footholds: int = 0
    #: Smallest predicted stability margin over every step, metres (inf with no step).
    min_margin: float = math.inf
    #: Mean, median and largest decision time per step, seconds (see module docstring).
    decision_time_mean: float = 0.0
    decision_time_median: float = 0.0
    decision_time_max: float = 0.0
    #: Steps decided by each method.
    methods: dict[str, int] = field(default_factory=dict)
    #: Sum of the rewards.
    total_reward: float = 0.0

    def to_json(self) -> dict[str, Any]:
        """Return the summary as plain JSON values (an infinite margin as None)."""
        values = asdict(self)
        if not math.isfinite(values['min_margin']):
            values['min_margin'] = None
        return values


@dataclass
class Episode:
    """The records and the summary of one walk."""

    records: list[StepRecord]
    summary: EpisodeSummary
    #: The stances walked on, the start first.
    states: list[WalkState]


def forbidden_feet(model: WalkingModel, state: WalkState) -> int:
    """Return how many feet of a stance are not on a foothold of the terrain."""
    return sum(not model.footholds.is_foothold(x, y) for x, y, _ in model.feet_points(state))


def distance_to_goal(model: WalkingModel, state: WalkState) -> float:
    """Return the distance from the body to the goal line along the walking direction."""
    pose = model.body_pose(state)
    cos = math.cos(model.start.yaw)
    if abs(cos) < 1e-9:
        return math.inf
    return max(0.0, (model.goal_x - pose.x) / cos)


def _pose(model: WalkingModel, state: WalkState) -> tuple[float, float, float]:
    pose = model.body_pose(state)
    return pose.x, pose.y, pose.yaw


def _plain(info: Any) -> dict[str, Any]:
    """Keep the JSON-friendly items of a decision's info."""
    return {k: v for k, v in dict(info).items()
            if isinstance(v, (bool, int, float, str)) or v is None}


def run_episode(model: WalkingModel, policy: Policy, *, max_steps: int = 11,
                start: WalkState | None = None, learn: bool = False, record: bool = True,
                check_footholds: bool = True, horizon: int = 11,
                execute: Executor | None = None, reset: bool = True,
                on_step: Callable[[StepRecord], None] | None = None,
                terrain_name: str | None = None) -> Episode:
    """Walk ``policy`` on ``model`` (see module docstring); learn from each step if asked.

    ``record=False`` and ``check_footholds=False`` skip the per-step records and the
    independent foothold check, for training loops.
    """
    cache = cache_for(model)
    state = start if start is not None else model.initial_state()
    if reset:
        policy.reset()
    prepare_for(policy, model)
    summary = EpisodeSummary(policy=policy.name,
                             terrain=terrain_name or model.terrain.name, horizon=horizon)
    origin = model.distance(state.body)
    left = distance_to_goal(model, state)
    times: list[float] = []
    records: list[StepRecord] = []
    states = [state]
    if check_footholds:
        summary.forbidden_footholds += forbidden_feet(model, state)
    total_time = 0.0
    clock = time.perf_counter
    for index in range(max_steps):
        begin = clock()
        info = cache.info(state)
        if info.goal:
            summary.end_reason = 'goal'
            break
        if not info.moves:
            summary.deadlocked = True
            summary.end_reason = 'deadlock'
            break
        decision: Decision = policy.decide(model, state)
        elapsed = clock() - begin
        transition = decision.transition
        if transition is None:
            summary.end_reason = str(decision.info.get('reason', 'no decision'))
            summary.deadlocked = summary.end_reason == 'deadlock'
            break
        if transition.state != state:
            raise RuntimeError(f'{policy.name}: decided for another stance than the current one')
        next_state = execute(transition) if execute is not None else transition.next_state
        if next_state == state:
            summary.end_reason = 'no_progress'
            break
        if learn:
            begin = clock()
            policy.learn(model, transition, next_state)
            elapsed += clock() - begin
        total_time += elapsed
        times.append(elapsed)
        summary.decision_time_max = max(summary.decision_time_max, elapsed)
        summary.steps += 1
        summary.methods[decision.method] = summary.methods.get(decision.method, 0) + 1
        summary.min_margin = min(summary.min_margin, transition.margin)
        reward = transition.reward if next_state == transition.next_state else (
            max(0.0, model.distance(next_state.body) - model.distance(state.body))
            ** model.reward_exponent)
        summary.total_reward += reward
        if check_footholds:
            summary.forbidden_footholds += forbidden_feet(model, next_state)
        if index + 1 == horizon:
            summary.distance_in_horizon = min(model.distance(next_state.body) - origin, left)
        if record:
            rec = StepRecord(
                step=index, levels=model.levels(state), key=cache.key(state),
                action=transition.action, action_name=model.move_name(transition.action),
                method=decision.method, reward=reward,
                advance=model.distance(next_state.body) - model.distance(state.body),
                margin=transition.margin, body_before=_pose(model, state),
                body_after=_pose(model, next_state),
                targets=model.feet_points(transition.next_state),
                feet=model.feet_points(next_state), decision_time=elapsed,
                distance=model.distance(next_state.body) - origin, info=_plain(decision.info))
            records.append(rec)
            if on_step is not None:
                on_step(rec)
        state = next_state
        states.append(state)
    else:
        summary.end_reason = 'goal' if model.is_goal(state) else 'max_steps'
    summary.reached_goal = model.is_goal(state)
    if summary.reached_goal:
        summary.end_reason = 'goal'
    summary.distance = model.distance(state.body) - origin
    if summary.steps < horizon:
        summary.distance_in_horizon = min(summary.distance, left)
    if summary.reached_goal:
        summary.steps_to_goal = summary.steps
    summary.distance_to_goal = distance_to_goal(model, state)
    summary.decision_time_mean = total_time / summary.steps if summary.steps else 0.0
    if times:
        ordered = sorted(times)
        middle = len(ordered) // 2
        summary.decision_time_median = (ordered[middle] if len(ordered) % 2 else
                                        (ordered[middle - 1] + ordered[middle]) / 2)
    return Episode(records, summary, states)


def heuristic_steps(terrain: Any, *, max_steps: int = 400, geometry: Any = None) -> int | None:
    """Return the steps a heuristic-only walk of a terrain's model takes to the goal (None: never)."""  # noqa: E501 (one-line summary; shortening would reword it)
    from .policies.heuristic import HeuristicPolicy

    model = WalkingModel(terrain, geometry)
    episode = run_episode(model, HeuristicPolicy(), max_steps=max_steps, record=False,
                          check_footholds=False)
    return episode.summary.steps_to_goal
