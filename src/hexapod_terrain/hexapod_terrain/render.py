"""Top-down PNG pictures of a terrain, optionally with a stance, footholds and a body trail.

Matplotlib's object API with the Agg canvas only: no pyplot, no screen, no global backend
switch, so that rendering is safe inside nodes, tests and worker processes.
"""

from __future__ import annotations

import math
import os
from pathlib import Path
from typing import Sequence

from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure
from matplotlib.lines import Line2D
from matplotlib.patches import Circle, Patch, Polygon
from matplotlib.transforms import Affine2D
import numpy as np

from hexapod_msgs_py.legs import LEG_NAMES, NUM_LEGS
from .complexity import complexity_profile
from .grid import CellClass, Pose2D, Terrain

#: Display colour and legend label of each class.
CLASS_STYLE = {
    CellClass.SAFE: ('#efe9d8', 'safe'),
    CellClass.MINE: ('#d62728', 'mine'),
    CellClass.HOLE: ('#262626', 'hole'),
    CellClass.OBSTACLE: ('#8c564b', 'obstacle'),
    CellClass.UNKNOWN: ('#a0a0a0', 'unknown'),
}
#: One colour per leg, leg order R1, L1, R2, L2, R3, L3.
LEG_COLOURS = ('#1f77b4', '#ff7f0e', '#2ca02c', '#9467bd', '#17becf', '#e377c2')
#: Body box drawn with a stance when no size is given: Geometry's body length and width.
BODY_SIZE = (0.50, 0.24)
#: Vertical exaggeration of the hill shading, so centimetre bumps show on a metre map.
SHADE_EXAGGERATION = 4.0

Point = Sequence[float]


def _hex_to_rgb(colour: str) -> tuple[float, float, float]:
    """Return an ``#rrggbb`` colour as three floats in [0, 1]."""
    return tuple(int(colour[i:i + 2], 16) / 255 for i in (1, 3, 5))  # type: ignore[return-value]


def _slope(elevation: np.ndarray, classes: np.ndarray, axis: int, step: float) -> np.ndarray:
    """Return the elevation slope along an axis using only neighbours of the same class.

    The cliff at a hole's or a stone's rim would otherwise shade the safe cells beside it
    as if they were sloped.
    """
    elevation = np.moveaxis(elevation, axis, 0)
    classes = np.moveaxis(classes, axis, 0)
    slope = np.zeros_like(elevation)
    if elevation.shape[0] < 2:
        return np.moveaxis(slope, 0, axis)
    diff = (elevation[1:] - elevation[:-1]) / step
    same = classes[1:] == classes[:-1]
    forward = np.zeros_like(elevation)
    backward = np.zeros_like(elevation)
    has_forward = np.zeros(elevation.shape, dtype=bool)
    has_backward = np.zeros(elevation.shape, dtype=bool)
    forward[:-1], has_forward[:-1] = np.where(same, diff, 0.0), same
    backward[1:], has_backward[1:] = np.where(same, diff, 0.0), same
    count = has_forward.astype(float) + has_backward
    slope = np.divide(forward + backward, count, out=slope, where=count > 0)
    return np.moveaxis(slope, 0, axis)


def shaded_classes(terrain: Terrain) -> np.ndarray:
    """Return an RGB image (rows = y upwards) of class colours shaded by the elevation."""
    palette = np.array([_hex_to_rgb(CLASS_STYLE[cls][0]) for cls in CellClass])
    rgb = palette[terrain.classes]
    elevation = terrain.elevation.astype(float) * SHADE_EXAGGERATION
    slope_x = _slope(elevation, terrain.classes, 1, terrain.resolution)
    slope_y = _slope(elevation, terrain.classes, 0, terrain.resolution)
    # Lambert shading lit from the upper left (-x, +y), normalised so that level ground is 1.
    light = np.array([-1.0, 1.0, 2.0]) / math.sqrt(6.0)
    normal_len = np.sqrt(slope_x ** 2 + slope_y ** 2 + 1.0)
    intensity = (-slope_x * light[0] - slope_y * light[1] + light[2]) / normal_len
    shade = np.clip(intensity / light[2], 0.55, 1.2)
    return np.clip(rgb * shade[..., None], 0.0, 1.0)


def _stance_artists(axes, stance: Sequence[Point], body: Pose2D | None,
                    body_size: tuple[float, float]) -> None:
    """Draw six feet, their support polygon and the body box."""
    feet = np.array([tuple(point)[:2] for point in stance], dtype=float)
    if feet.shape != (NUM_LEGS, 2):
        raise ValueError(f'stance: expected {NUM_LEGS} (x, y) feet in leg order, '
                         f'got shape {feet.shape}')
    # Around the body: right legs front to back, then left legs back to front.
    ring = [0, 2, 4, 5, 3, 1]
    axes.add_patch(Polygon(feet[ring], closed=True, fill=False, edgecolor='#333333',
                           linestyle=':', linewidth=1.0, zorder=4))
    if body is None:
        centre = feet.mean(axis=0)
        body = Pose2D(float(centre[0]), float(centre[1]), 0.0)
    half_l, half_w = body_size[0] / 2, body_size[1] / 2
    corners = np.array([[half_l, half_w], [-half_l, half_w], [-half_l, -half_w],
                        [half_l, -half_w]])
    cos, sin = math.cos(body.yaw), math.sin(body.yaw)
    box = corners @ np.array([[cos, sin], [-sin, cos]]) + [body.x, body.y]
    axes.add_patch(Polygon(box, closed=True, facecolor='#4a6fa5', alpha=0.35,
                           edgecolor='#1f3b63', linewidth=1.2, zorder=4))
    for leg, (x, y) in enumerate(feet):
        axes.add_patch(Circle((x, y), 0.02, facecolor=LEG_COLOURS[leg], edgecolor='black',
                              linewidth=0.8, zorder=6))
        axes.text(x, y + 0.035, LEG_NAMES[leg], fontsize=6, ha='center', va='bottom', zorder=6)


def _foothold_artists(axes, footholds: Sequence[Point]) -> None:
    """Draw footholds coloured by leg: ``(x, y, leg)`` items, or ``(x, y)`` in leg order."""
    points = [tuple(point) for point in footholds]
    xs, ys, legs = [], [], []
    for index, point in enumerate(points):
        if len(point) not in (2, 3):
            raise ValueError(f'footholds[{index}]: expected (x, y) or (x, y, leg), got {point!r}')
        xs.append(float(point[0]))
        ys.append(float(point[1]))
        legs.append(int(point[2]) if len(point) == 3 else index % NUM_LEGS)
    colours = [LEG_COLOURS[leg % NUM_LEGS] for leg in legs]
    axes.scatter(xs, ys, s=9, c=colours, edgecolors='black', linewidths=0.3, zorder=5)


def _legend_handles(terrain: Terrain, *, stance: bool, footholds: bool, trail: bool) -> list:
    """Return legend entries for the classes and whatever else is drawn."""
    handles = [Patch(facecolor=colour, edgecolor='#555555', label=label)
               for colour, label in CLASS_STYLE.values()]
    handles.append(Line2D([], [], color=CLASS_STYLE[CellClass.MINE][0], marker='o',
                          markerfacecolor='none', linestyle='none', label='mine radius'))
    handles.append(Line2D([], [], color='#1a9641', marker='>', linestyle='none', label='start'))
    handles.append(Line2D([], [], color='#1a9641', linestyle='--', label='goal line'))
    if stance:
        handles.append(Patch(facecolor='#4a6fa5', alpha=0.35, edgecolor='#1f3b63',
                             label='body'))
    if footholds or stance:
        handles += [Line2D([], [], color=colour, marker='o', linestyle='none', label=name)
                    for name, colour in zip(LEG_NAMES, LEG_COLOURS)]
    if trail:
        handles.append(Line2D([], [], color='#0b3d91', marker='.', label='body trail'))
    return handles


#: Colour of the planned route and its turns.
ROUTE_COLOUR = '#e66101'


def _route_artists(axes, route: Sequence[Sequence[float]]) -> None:
    """Draw route segments (x, y, yaw, length) with their numbers and the turns."""
    for index, (x, y, yaw, length) in enumerate(route):
        ex, ey = x + math.cos(yaw) * length, y + math.sin(yaw) * length
        axes.plot([x, ex], [y, ey], color=ROUTE_COLOUR, linestyle='--', linewidth=1.6,
                  zorder=6)
        axes.text((x + ex) / 2, (y + ey) / 2 + 0.06, str(index), fontsize=7,
                  color=ROUTE_COLOUR, ha='center', zorder=8)
        if index:
            previous = route[index - 1][2]
            if abs(math.atan2(math.sin(yaw - previous), math.cos(yaw - previous))) > 1e-6:
                axes.plot([x], [y], marker='D', color=ROUTE_COLOUR, markersize=6,
                          linestyle='none', zorder=8)


def _draw_sections(axes, terrain: Terrain, top: float) -> None:
    """Label a course's stretches when the generator recorded them."""
    for section in terrain.metadata.get('sections', []) or []:
        try:
            name, (x0, x1) = str(section['name']), section['x']
        except (KeyError, TypeError, ValueError):
            continue
        axes.axvline(float(x0), color='#555555', linewidth=0.6, linestyle=':', zorder=3)
        axes.text((float(x0) + float(x1)) / 2, top, name.replace('_', ' '), fontsize=7,
                  ha='center', va='bottom', color='#333333')


def render_topdown(terrain: Terrain, path: str | os.PathLike, *,
                   stance: Sequence[Point] | None = None,
                   footholds: Sequence[Point] | None = None,
                   trail: Sequence[Point] | None = None, title: str | None = None,
                   body: Pose2D | None = None, body_size: tuple[float, float] = BODY_SIZE,
                   show_complexity: bool = False, dpi: int = 120,
                   route: Sequence[Sequence[float]] | None = None) -> Path:
    """Draw the terrain from above into a PNG and return its path.

    ``route`` is the planned route as segments ``(x, y, yaw, length)``: drawn as a dashed
    polyline with each segment's number and a marker where the robot turns in place.

    ``stance`` is six ``(x, y)`` feet in leg order R1, L1, R2, L2, R3, L3, drawn with the
    body box (at ``body``, else centred on the feet); ``footholds`` are ``(x, y, leg)``
    points, or ``(x, y)`` points taken in leg order; ``trail`` is the body's positions.
    """
    path = Path(path)
    width, height = terrain.size_m
    map_height = max(1.2, 12.0 * height / max(width, 1e-9))
    figure = Figure(figsize=(12.0, map_height + 1.6 + (1.6 if show_complexity else 0.0)),
                    layout='constrained')
    FigureCanvasAgg(figure)
    if show_complexity:
        axes, profile_axes = figure.subplots(2, 1, height_ratios=[map_height, 1.2])
    else:
        axes, profile_axes = figure.subplots(1, 1), None
    origin = terrain.origin
    image = axes.imshow(shaded_classes(terrain), origin='lower', interpolation='nearest',
                        extent=(origin.x, origin.x + width, origin.y, origin.y + height))
    if origin.yaw:
        image.set_transform(Affine2D().rotate_around(origin.x, origin.y, origin.yaw)
                            + axes.transData)
    for mine in terrain.mines:
        axes.add_patch(Circle((mine.x, mine.y), max(mine.radius, terrain.resolution / 2),
                              fill=False, edgecolor=CLASS_STYLE[CellClass.MINE][0],
                              linewidth=1.0, zorder=3))
    start = terrain.start_pose()
    axes.annotate('', xy=(start.x + 0.15 * math.cos(start.yaw),
                          start.y + 0.15 * math.sin(start.yaw)),
                  xytext=(start.x, start.y),
                  arrowprops={'arrowstyle': '->', 'color': '#1a9641', 'linewidth': 1.8},
                  zorder=7)
    axes.plot([start.x], [start.y], marker='o', color='#1a9641', markersize=4, zorder=7)
    axes.axvline(terrain.goal_line_x(), color='#1a9641', linestyle='--', linewidth=1.5,
                 zorder=3)
    _draw_sections(axes, terrain, origin.y + height)
    if trail is not None and len(trail):
        points = np.array([tuple(point)[:2] for point in trail], dtype=float)
        axes.plot(points[:, 0], points[:, 1], color='#0b3d91', marker='.', markersize=3,
                  linewidth=1.0, zorder=5)
    if footholds is not None and len(footholds):
        _foothold_artists(axes, footholds)
    if route:
        _route_artists(axes, route)
    if stance is not None:
        _stance_artists(axes, stance, body, body_size)
    axes.set_aspect('equal')
    axes.set_xlim(origin.x, origin.x + width)
    axes.set_ylim(origin.y, origin.y + height)
    axes.set_ylabel('y (m)')
    axes.set_title(title if title is not None else terrain.name, fontsize=10, pad=12)
    handles = _legend_handles(terrain, stance=stance is not None,
                              footholds=bool(footholds), trail=bool(trail))
    if route:
        handles += [Line2D([], [], color=ROUTE_COLOUR, linestyle='--', label='route'),
                    Line2D([], [], color=ROUTE_COLOUR, marker='D', linestyle='none',
                           label='turn in place')]
    figure.legend(handles=handles, loc='outside lower center', ncol=min(len(handles), 9),
                  fontsize=7, frameon=False)
    if profile_axes is not None:
        xs, values = complexity_profile(terrain)
        profile_axes.plot(xs, values, color='#444444')
        profile_axes.set_xlim(origin.x, origin.x + width)
        profile_axes.set_ylim(0, 1)
        profile_axes.set_ylabel('complexity')
        profile_axes.set_xlabel('x (m)')
        profile_axes.grid(alpha=0.3)
    else:
        axes.set_xlabel('x (m)')
    path.parent.mkdir(parents=True, exist_ok=True)
    figure.savefig(path, dpi=dpi)
    return path
