"""Static stability: support polygon of the stance feet and the stability margin.

The stability margin is the signed distance from the projection of the centre of mass to
the nearest edge of the support polygon (the convex hull of the stance feet), positive
inside.  Pure Python on purpose: polygons have at most six vertices, and numpy's call
overhead would dominate.
"""

from __future__ import annotations

import math
from typing import Sequence

Point = tuple[float, float]


def convex_hull(points: Sequence[Point]) -> list[Point]:
    """Return the convex hull counter-clockwise (Andrew's monotone chain), collinear points dropped."""  # noqa: E501 (one-line summary; shortening would reword it)
    pts = sorted(set(points))
    if len(pts) < 3:
        return pts
    # cross(o, a, b) = (a - o) x (b - o), written out: the walking model builds a hull for
    # every action of every new stance, and a nested function call per test doubled its cost.
    lower: list[Point] = []
    for p in pts:
        while len(lower) >= 2:
            (ox, oy), (ax, ay) = lower[-2], lower[-1]
            if (ax - ox) * (p[1] - oy) - (ay - oy) * (p[0] - ox) > 1e-12:
                break
            lower.pop()
        lower.append(p)
    upper: list[Point] = []
    for p in reversed(pts):
        while len(upper) >= 2:
            (ox, oy), (ax, ay) = upper[-2], upper[-1]
            if (ax - ox) * (p[1] - oy) - (ay - oy) * (p[0] - ox) > 1e-12:
                break
            upper.pop()
        upper.append(p)
    return lower[:-1] + upper[:-1]


def edge_constraints(hull: Sequence[Point]) -> list[tuple[float, float, float]]:
    """Return each hull edge as ``(nx, ny, c)``: inward unit normal and offset, distance = n.p - c."""  # noqa: E501 (one-line summary; shortening would reword it)
    edges = []
    count = len(hull)
    for k in range(count):
        ax, ay = hull[k]
        bx, by = hull[(k + 1) % count]
        dx, dy = bx - ax, by - ay
        length = math.hypot(dx, dy)
        # Counter-clockwise hull: the interior lies to the left of each edge.
        nx, ny = -dy / length, dx / length
        edges.append((nx, ny, nx * ax + ny * ay))
    return edges


def stability_margin(feet: Sequence[Point], com: Point) -> float:
    """Return the margin of ``com`` in the support polygon of ``feet``; -inf with fewer than 3 feet."""  # noqa: E501 (one-line summary; shortening would reword it)
    hull = convex_hull(feet)
    if len(hull) < 3:
        return -math.inf
    return min(nx * com[0] + ny * com[1] - c for nx, ny, c in edge_constraints(hull))


def shift_limit(feet: Sequence[Point], com: Point, direction: Point,
                minimum: float) -> tuple[float, float]:
    """Return how far the centre of mass can move along ``direction`` with the margin >= ``minimum``.

    Returns ``(distance, margin_at_start)``; distance is -1 when the margin is already below
    ``minimum`` at the start, and ``inf`` when no edge limits the motion.  The margin along a
    straight path through a convex polygon is concave, so checking both ends of the shift is
    checking the whole shift.
    """  # noqa: E501 (summary line; shortening would reword it)
    hull = convex_hull(feet)
    if len(hull) < 3:
        return -1.0, -math.inf
    limit = math.inf
    start = math.inf
    ux, uy = direction
    for nx, ny, c in edge_constraints(hull):
        d0 = nx * com[0] + ny * com[1] - c
        start = min(start, d0)
        rate = nx * ux + ny * uy
        if rate < -1e-12:
            limit = min(limit, (d0 - minimum) / -rate)
    if start < minimum - 1e-12:
        return -1.0, start
    return max(limit, 0.0), start


def margin_along_shift(feet: Sequence[Point], com: Point, direction: Point,
                       distance: float) -> float:
    """Return the smallest margin while the centre of mass moves ``distance`` along ``direction``."""  # noqa: E501 (one-line summary; shortening would reword it)
    end = (com[0] + direction[0] * distance, com[1] + direction[1] * distance)
    return min(stability_margin(feet, com), stability_margin(feet, end))
