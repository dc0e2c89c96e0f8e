"""A picture of a sensed walk: the robot's mine map against the truth, with the feet."""

from __future__ import annotations

import os
from typing import Any

from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure
from matplotlib.lines import Line2D
from matplotlib.patches import Circle
import numpy as np

from .walk import SensedWalk


def render_sensed_walk(walk: SensedWalk, path: str | os.PathLike, *,
                       title: str = '') -> dict[str, Any]:
    """Draw the walk's final map and the truth to a PNG; return the summary figures."""
    sensed, truth = walk.map, walk.detector.terrain
    result = walk.result
    width, height = truth.size_m
    extent = (truth.origin.x, truth.origin.x + width, truth.origin.y, truth.origin.y + height)
    figure = Figure(figsize=(11, 2.0 + 6.0 * height / width * 2), dpi=110)
    FigureCanvasAgg(figure)
    top, bottom = figure.subplots(2, 1, sharex=True)
    probability = np.ma.masked_where(sensed.mines.scans == 0, sensed.probability())
    top.imshow(probability, origin='lower', extent=extent, cmap='magma_r', vmin=0, vmax=1,
               interpolation='nearest')
    top.set_title('sensed: mine probability (white: never swept), reports and feet')
    bottom.imshow(truth.classes != 0, origin='lower', extent=extent, cmap='Greys', vmin=0,
                  vmax=2, interpolation='nearest')
    bottom.set_title('truth: mines (grey), found (green), missed on swept ground (red)')
    gauge = walk.gauge
    for index, mine in enumerate(gauge.mines):
        cell = truth.cell_of(mine.x, mine.y)
        swept = cell is not None and gauge.swept[cell]
        colour = 'tab:green' if gauge.detected[index] else ('tab:red' if swept else '0.6')
        bottom.add_patch(Circle((mine.x, mine.y), mine.radius, color=colour, lw=0))
    kept = sensed.detections
    if kept:
        top.scatter([m.x for m in kept], [m.y for m in kept], s=6, c='tab:cyan',
                    label='reports kept')
    for axes in (top, bottom):
        if result.landings:
            feet = np.array(result.landings)
            axes.scatter(feet[:, 0], feet[:, 1], s=4, c='tab:blue', label='foot landings')
        path_xy = np.array(result.path)
        axes.plot(path_xy[:, 0], path_xy[:, 1], c='tab:orange', lw=1)
        axes.axvline(truth.goal_line_x(), c='tab:green', ls='--', lw=0.8)
        axes.set_aspect('equal')
        axes.set_xlim(extent[0], extent[1])
        axes.set_ylim(extent[2], extent[3])
    summary = {**result.truth, 'steps': result.steps, 'turn_steps': result.turn_steps,
               'waits': result.waits, 'reached_goal': result.reached_goal,
               'end_reason': result.end_reason}
    gap = summary.get('min_true_gap')
    text = (f'{title}  goal {result.reached_goal} ({result.end_reason}); steps '
            f'{result.steps} + turn {result.turn_steps} + waits {result.waits}; reports '
            f'{summary["detections"]} ({summary["false_alarms"]} false alarms); missed mines '
            f'{summary["missed_mines"]}; smallest true pad-to-mine gap '
            f'{"-" if gap is None else f"{gap:.3f} m"}')
    figure.suptitle(text, fontsize=8)
    top.legend(handles=[Line2D([], [], color='tab:orange', label='body path'),
                        Line2D([], [], color='tab:blue', marker='.', ls='', label='feet'),
                        Line2D([], [], color='tab:cyan', marker='.', ls='',
                               label='reports kept')], loc='upper left', fontsize=7)
    figure.tight_layout()
    figure.savefig(os.fspath(path))
    return summary
