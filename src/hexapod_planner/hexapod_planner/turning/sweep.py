"""The checks of one rotation: frames, the leg workspace over the arc, the margin at each pose."""

from __future__ import annotations

import math
from typing import Sequence

from hexapod_terrain.grid import Pose2D
from ..geometry import Geometry
from ..stability import stability_margin


#: Largest rotation between two poses at which the margin is evaluated, radians.
MARGIN_SAMPLE_ANGLE = math.radians(1.0)
#: Largest body translation between two such poses, metres (the interlock's measured start
#: pose may be a few millimetres from the planned centre).
MARGIN_SAMPLE_DISTANCE = 0.005
#: Numerical slack on the workspace and margin tests, metres.
TOLERANCE = 1e-9


def to_body(point: Sequence[float], body: Pose2D) -> tuple[float, float]:
    """Return a map point's (x, y) in the body frame of ``body``."""
    dx, dy = point[0] - body.x, point[1] - body.y
    cos, sin = math.cos(body.yaw), math.sin(body.yaw)
    return cos * dx + sin * dy, -sin * dx + cos * dy


def to_map(local: Sequence[float], body: Pose2D) -> tuple[float, float]:
    """Return a body-frame point's (x, y) in the map frame."""
    cos, sin = math.cos(body.yaw), math.sin(body.yaw)
    return body.x + cos * local[0] - sin * local[1], body.y + sin * local[0] + cos * local[1]


def workspace_excess(geometry: Geometry, leg: int, local: Sequence[float]) -> float:
    """Return how far a body-frame foot lies outside its leg's turn workspace (0 inside), metres."""  # noqa: E501 (one-line summary; shortening would reword it)
    x_min, x_max, y_min, y_max = geometry.turn_workspace(leg)
    return max(0.0, x_min - local[0], local[0] - x_max, y_min - local[1], local[1] - y_max)


def sweep_excess(geometry: Geometry, leg: int, point: Sequence[float], body: Pose2D,
                 yaw_end: float) -> float:
    """Return the largest workspace excess of a fixed map foot while the body turns to ``yaw_end``.

    The body turns the short way round (yaws are taken modulo a full turn).  Exact: in the body frame the foot moves on a circle about the body centre, so each
    coordinate is a sinusoid of the rotation; its extremes over the turn lie at the two ends
    or where the foot crosses a body axis, and those poses are all evaluated.
    """  # noqa: E501 (summary line; shortening would reword it)
    qx, qy = to_body(point, body)
    turn = math.remainder(yaw_end - body.yaw, math.tau)
    angles = [0.0, turn]
    phase = math.atan2(qy, qx)
    low, high = min(0.0, turn), max(0.0, turn)
    # The body-frame angle of the foot is phase - theta; critical where it is k * pi / 2.
    first = math.ceil((phase - high) / (math.pi / 2))
    last = math.floor((phase - low) / (math.pi / 2))
    angles += [phase - k * math.pi / 2 for k in range(first, last + 1)]
    return max(workspace_excess(geometry, leg, to_body(point, Pose2D(body.x, body.y,
                                                                     body.yaw + theta)))
               for theta in angles)


def turn_poses(start: Pose2D, end: Pose2D) -> list[Pose2D]:
    """Return poses from ``start`` to ``end`` (both included) at most a degree and 5 mm apart.

    The body turns the short way round; the last pose is ``end`` itself.
    """
    dx, dy = end.x - start.x, end.y - start.y
    turn = math.remainder(end.yaw - start.yaw, math.tau)
    count = max(1, math.ceil(abs(turn) / MARGIN_SAMPLE_ANGLE),
                math.ceil(math.hypot(dx, dy) / MARGIN_SAMPLE_DISTANCE))
    return [Pose2D(start.x + dx * k / count, start.y + dy * k / count,
                   start.yaw + turn * k / count) for k in range(count)] + [end]


def turn_margin(stance: Sequence[Sequence[float]], start: Pose2D, end: Pose2D) -> float:
    """Return the smallest stability margin of the body centre over fixed stance feet along the turn.

    The centre of mass is taken at the body centre, as the walking model takes it; the
    margin is evaluated at every pose of :func:`turn_poses` (the body may also translate a
    little when the start pose is a measured one).
    """  # noqa: E501 (summary line; shortening would reword it)
    points = [(float(p[0]), float(p[1])) for p in stance]
    return min(stability_margin(points, (pose.x, pose.y)) for pose in turn_poses(start, end))
