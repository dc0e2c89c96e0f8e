"""The walking-model check of a candidate: walk each segment, plan each turn, or say why not."""

from __future__ import annotations

import math

from hexapod_terrain.grid import Pose2D, Terrain, TerrainError
from .lattice import _Lattice
from .segment import _wrap, Route, Segment, TurnPlanner
from .segments import greedy_walk
from ..footholds import FootholdMap
from ..geometry import Geometry
from ..model import WalkingModel


def _legs_of_path(path: list[tuple[int, int, int]]) -> list[list[tuple[int, int, int]]]:
    """Split a lattice path into runs of one heading (a turn between runs)."""
    runs: list[list[tuple[int, int, int]]] = []
    for state in path:
        if runs and runs[-1][-1][0] == state[0]:
            runs[-1].append(state)
        elif runs and runs[-1][-1][1:] == state[1:] and len(runs[-1]) == 1:
            runs[-1] = [state]  # two turns in a row at one node: keep the last heading
        else:
            runs.append([state])
    return runs


def _check(terrain: Terrain, geometry: Geometry, start: Pose2D, goal_x: float,
           footholds: FootholdMap, lattice: _Lattice, path: list[tuple[int, int, int]],
           turn_planner: TurnPlanner) -> tuple[Route | None, str]:
    """Walk a lattice path with the walking model; return the route, or None and why not.

    A failure removes the lattice step or turn concerned from the lattice's graph.
    """
    runs = _legs_of_path(path)
    segments: list[Segment] = []
    pose = start
    model = WalkingModel(terrain, geometry, start=start, footholds=footholds)
    state = model.initial_state()
    for index, run in enumerate(runs):
        h, i, j = run[0]
        heading = lattice.headings[h]
        if abs(_wrap(heading - pose.yaw)) > 1e-9:
            body = Pose2D(pose.x, pose.y, pose.yaw)
            try:
                turn_planner(terrain, geometry, body, model.feet_points(state), heading,
                             footholds=footholds, budget=lattice.config.turn_budget)
            except ValueError as error:
                previous = runs[index - 1][-1][0] if index else 0
                lattice.removed_turns.add((previous, h, i, j))
                return None, (f'turn at ({pose.x:.2f}, {pose.y:.2f}) to '
                              f'{math.degrees(heading):.0f} deg: {error}')
        last = index == len(runs) - 1
        end = lattice.pose(*run[-1])
        c, s = math.cos(heading), math.sin(heading)
        if last:
            length = (goal_x - pose.x) / c
        else:
            length = (end.x - pose.x) * c + (end.y - pose.y) * s
        length = max(0.0, round(length / terrain.resolution) * terrain.resolution)
        segment = Segment(Pose2D(pose.x, pose.y, heading), length)
        model = WalkingModel(terrain, geometry, start=segment.start, goal_x=goal_x,
                             stop_distance=None if last else length, footholds=footholds)
        try:
            state = model.initial_state()
        except TerrainError as error:
            lattice.removed_turns.add((runs[index - 1][-1][0] if index else 0, h, i, j))
            return None, f'segment {index}: {error}'
        max_steps = int(lattice.config.steps_per_metre * (length + 1.0))
        state, reached = greedy_walk(model, state, max_steps=max_steps)
        walked = model.body_distance(state)
        step = lattice.step_lengths[h]
        if not reached and not last and walked > 0 and length - walked < step / 2:
            # Stuck just short of a turn point: end the segment where the walk stands (the
            # next segment and its turn start from there).
            segment = Segment(segment.start, walked)
            reached = True
        if not reached:
            # Remove the lattice steps around where the walk stuck (steps leave run[0..-2]).
            if len(run) < 2:
                lattice.removed_turns.add((runs[index - 1][-1][0] if index else 0, h, i, j))
            k = min(int(walked // step), len(run) - 2)
            for m in {max(k, 0), min(k + 1, len(run) - 2)}:
                if m >= 0:
                    lattice.removed_steps.add(run[m])
            return None, (f'segment {index} (heading {math.degrees(heading):.0f} deg) deadlocks '
                          f'after {walked:.2f} of {length:.2f} m')
        segments.append(segment)
        end_pose = model.body_pose(state)
        pose = Pose2D(end_pose.x, end_pose.y, heading)
    return Route(tuple(segments), goal_x=goal_x), ''
