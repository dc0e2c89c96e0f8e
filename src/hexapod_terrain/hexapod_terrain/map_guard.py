"""Monotonic map safety: during a walk a new map may add forbidden cells, never clear one.

Every terrain a node receives belongs to a *walk epoch*: the time the terrain node last
loaded a map on purpose (at start, on LoadMap, on a change of its parameters, or on the
``/hexapod/reset_episode`` service).  The epoch travels in the footprint map's
``info.map_load_time``.  Within one epoch a newer map is adopted only if every cell that was
forbidden (mine, hole, obstacle or unknown) stays forbidden, on the same grid, with the same
start and goal; a map of a newer epoch starts a new walk and is adopted as it is; a map of an
older epoch (a replay) is refused.

:class:`MapGuard` applies the rule for one node.  ``union=True`` (the simulator's interlock)
does not simply drop a refused map of the current epoch: it keeps the union of everything it
has seen forbidden, so a forged map can only ever make the interlock stricter.

In a sensed walk (``sensed=True``, parameter ``map:=sensed``) the map is the robot's own,
built as it walks by the mapping node, and a cell legitimately goes from UNKNOWN (not yet
shown safe) to SAFE as the sensors sweep it.  The rule then guards the *known hazards*: a
cell that was a mine, hole or obstacle stays one for the rest of the epoch; an UNKNOWN cell
may become SAFE or a hazard; a SAFE cell may become UNKNOWN or a hazard.  Whether a freed
cell was really swept is not something a map can prove: the simulator, which holds the
sensors, checks every foot against its own sweeps and detections
(``hexapod_sim.execution.hazard_memory``; docs/safety.md).

Pure numpy: no rclpy, no messages.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from .grid import CellClass, Terrain

#: The classes that are known hazards: in a sensed walk, these never become safe in an epoch.
HAZARD_CLASSES: tuple[CellClass, ...] = (CellClass.MINE, CellClass.HOLE, CellClass.OBSTACLE)


@dataclass(frozen=True)
class MapVerdict:
    """What a node does with a received map."""

    #: The terrain to use from now on (the previous one when the map is refused outright).
    terrain: Terrain
    #: The map begins a new walk epoch: the walk restarts from the start pose.
    new_walk: bool
    #: Why (part of) the map was refused, or '' when it was adopted as it is.
    refused: str = ''
    #: The adopted terrain differs from the previous one (False for a map equal in content).
    changed: bool = True


def same_layout(a: Terrain, b: Terrain) -> bool:
    """Return whether two terrains share resolution, origin and grid shape (cell for cell)."""
    return (a.resolution == b.resolution and a.origin == b.origin
            and a.classes.shape == b.classes.shape)


def guarded_cells(terrain: Terrain, *, sensed: bool = False) -> np.ndarray:
    """Return the cells the monotonic rule keeps: every forbidden cell, or (sensed) every hazard."""  # noqa: E501 (one-line summary; shortening would reword it)
    if sensed:
        return np.isin(terrain.classes, [int(c) for c in HAZARD_CLASSES])
    return terrain.forbidden()


def cleared_cells(old: Terrain, new: Terrain, *, sensed: bool = False) -> np.ndarray:
    """Return the ``(row, col)`` cells guarded in ``old`` that ``new`` no longer guards.

    Both terrains must have the same layout (:func:`same_layout`).  Guarded: forbidden, or in
    a sensed walk a known hazard (:func:`guarded_cells`).
    """
    return np.argwhere(guarded_cells(old, sensed=sensed) & ~guarded_cells(new, sensed=sensed))


def union_terrain(old: Terrain, new: Terrain, *, sensed: bool = False) -> Terrain:
    """Return ``new`` with every cell guarded in ``old`` kept as it was there (same layout)."""
    classes = new.classes.copy()
    keep = guarded_cells(old, sensed=sensed) & ~guarded_cells(new, sensed=sensed)
    classes[keep] = old.classes[keep]
    mines = tuple(dict.fromkeys((*old.mines, *new.mines)))
    return replace(new, classes=classes, elevation=new.elevation.copy(), mines=mines,
                   metadata=dict(new.metadata))


def same_content(a: Terrain, b: Terrain) -> bool:
    """Return whether two terrains are equal in everything a walk depends on."""
    return (same_layout(a, b) and np.array_equal(a.classes, b.classes)
            and np.array_equal(a.elevation, b.elevation) and set(a.mines) == set(b.mines)
            and a.start_pose() == b.start_pose() and a.goal_line_x() == b.goal_line_x())


class MapGuard:
    """Decides, for one node, whether a received map may replace the current one."""

    def __init__(self, *, union: bool = False, sensed: bool = False) -> None:
        """Start with no map; ``union`` keeps a refused map's added forbidden cells.

        ``sensed``: the maps are the robot's own (a sensed walk): unknown cells may become
        safe within an epoch, known hazards may not (see the module docstring).
        """
        self.union = union
        self.sensed = sensed
        self.terrain: Terrain | None = None
        self.epoch_ns: int | None = None

    def admit(self, terrain: Terrain, epoch_ns: int) -> MapVerdict:
        """Return the verdict on ``terrain`` of walk epoch ``epoch_ns`` and adopt what it says."""
        old = self.terrain
        if old is None or self.epoch_ns is None or epoch_ns > self.epoch_ns:
            self.terrain, self.epoch_ns = terrain, epoch_ns
            return MapVerdict(terrain, new_walk=True)
        if epoch_ns < self.epoch_ns:
            return MapVerdict(old, new_walk=False, changed=False, refused=(
                f'map of walk epoch {epoch_ns / 1e9:.3f} s is older than the current epoch '
                f'{self.epoch_ns / 1e9:.3f} s (a replayed map?)'))
        reason = self._why_not(old, terrain)
        if not reason:
            changed = not same_content(old, terrain)
            if changed:
                self.terrain = union_terrain(old, terrain, sensed=self.sensed)
            return MapVerdict(self.terrain, new_walk=False, changed=changed)
        refused = (f'{reason} during a walk; only LoadMap on the terrain node or '
                   '/hexapod/reset_episode may do that')
        if self.union and same_layout(old, terrain):
            merged = union_terrain(old, terrain, sensed=self.sensed)
            changed = not np.array_equal(merged.classes, old.classes)
            if changed:
                # Start and goal belong to the walk: keep the current ones.
                self.terrain = replace(merged, start=old.start, goal_x=old.goal_x)
            return MapVerdict(self.terrain, new_walk=False, changed=changed,
                              refused=refused + '; its added forbidden cells are kept')
        return MapVerdict(old, new_walk=False, changed=False, refused=refused)

    def _why_not(self, old: Terrain, new: Terrain) -> str:
        """Return why ``new`` may not replace ``old`` within one walk, or ''."""
        if not same_layout(old, new):
            return (f'the map changes its grid ({old.cols}x{old.rows} cells at {old.resolution} m '
                    f'-> {new.cols}x{new.rows} at {new.resolution} m, or its origin)')
        cleared = cleared_cells(old, new, sensed=self.sensed)
        if len(cleared):
            row, col = (int(v) for v in cleared[0])
            x, y = old.cell_center(row, col)
            kind = CellClass(int(old.classes[row, col])).name.lower()
            what = 'known hazard cell(s) not a hazard' if self.sensed else \
                'forbidden cell(s) safe'
            return (f'the map would make {len(cleared)} {what} (first: '
                    f'{kind} cell row {row} col {col} at ({x:.3f}, {y:.3f}))')
        if old.start_pose() != new.start_pose() or old.goal_line_x() != new.goal_line_x():
            return 'the map moves the start pose or the goal line'
        return ''
