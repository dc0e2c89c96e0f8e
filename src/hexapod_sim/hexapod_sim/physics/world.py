"""The PyBullet world of one terrain, owned by an object: ground, mines, gravity, time step.

Every :class:`SimWorld` connects its own physics client (``DIRECT`` unless ``gui=True``)
and passes it to every call, so several worlds can run in one process (tests do).

Alignment: PyBullet centres a heightfield on its origin in x and y and at the middle of
its height range in z, and treats each sample as a vertex.  Each terrain cell's elevation
is one vertex at the cell's centre, so the heightfield spans from the first to the last
cell centre and is placed at the grid's centre, raised by the middle of the height range:
the ground height at every cell centre is then exactly the cell's elevation (as seen by
:meth:`SimWorld.ground_height`).  The terrain's origin yaw turns the heightfield.

The terrain generators already sink holes and raise rubble in the elevation, so by default
the heightfield is the elevation as it is; for hand-made terrains whose HOLE or OBSTACLE
cells keep the ground's height, ``hole_depth`` and ``obstacle_height`` lower or raise them.
Every mine is a red cylinder body half sunk into the ground (and a MINE cell that no listed
mine covers gets a red block), collidable, so that a foot or the body touching it shows up
as a contact.  A texture paints the cell classes on the ground.
"""

from __future__ import annotations

from dataclasses import dataclass
import math
import os
import tempfile

import numpy as np

from hexapod_terrain.grid import CellClass, Mine, Terrain
from .bullet import connect, pybullet

#: RGB colours of the cell classes in the ground texture.
CLASS_COLOURS: dict[int, tuple[int, int, int]] = {
    CellClass.SAFE: (176, 160, 120),
    CellClass.MINE: (200, 30, 30),
    CellClass.HOLE: (25, 22, 20),
    CellClass.OBSTACLE: (110, 110, 118),
    CellClass.UNKNOWN: (120, 90, 150),
}


@dataclass(frozen=True)
class WorldConfig:
    """Physical parameters of the world."""

    #: Fixed physics time step, seconds.
    time_step: float = 1.0 / 240.0
    #: Gravity, m/s^2 (pointing down -z).
    gravity: float = 9.81
    #: Coulomb friction coefficient of the ground (the feet use the same).
    ground_friction: float = 1.0
    #: Depth by which HOLE cells are lowered below their elevation, metres (0: the
    #: elevation already has the hole, as generated terrains do).
    hole_depth: float = 0.0
    #: Height by which OBSTACLE cells are raised above their elevation, metres.
    obstacle_height: float = 0.0
    #: Height of a mine body; half of it stands above the ground, metres.
    mine_height: float = 0.03
    #: Constraint solver iterations per time step.
    solver_iterations: int = 30
    #: Texture pixels per cell of the ground texture.
    texture_pixels_per_cell: int = 4

    def __post_init__(self) -> None:
        """Reject non-physical values."""
        if not 0 < self.time_step <= 0.05:
            raise ValueError(f'time_step: expected 0 < dt <= 0.05 s, got {self.time_step!r}')
        for name in ('gravity', 'ground_friction', 'hole_depth', 'obstacle_height', 'mine_height'):
            if getattr(self, name) < 0:
                raise ValueError(f'{name}: must be >= 0, got {getattr(self, name)!r}')
        if self.solver_iterations < 1 or self.texture_pixels_per_cell < 1:
            raise ValueError('solver_iterations and texture_pixels_per_cell: must be >= 1')


def physics_elevation(terrain: Terrain, config: WorldConfig) -> np.ndarray:
    """Return the physics heightfield: the elevation, holes lowered and obstacles raised."""
    heights = terrain.elevation.astype(np.float64)
    heights[terrain.classes == CellClass.HOLE] -= config.hole_depth
    heights[terrain.classes == CellClass.OBSTACLE] += config.obstacle_height
    return heights


def ground_texture(terrain: Terrain, *, pixels_per_cell: int = 4) -> np.ndarray:
    """Return an RGB image (h, w, 3) of the cell classes, shaded by elevation, for the ground.

    Texels are sampled so that each lands on the cell whose centre-vertex is nearest, and
    the columns are mirrored: PyBullet maps a heightfield texture's first column to +x.
    """
    palette = np.array([CLASS_COLOURS[c] for c in sorted(CLASS_COLOURS)], dtype=np.float64)
    rgb = palette[terrain.classes]
    span = float(np.ptp(terrain.elevation))
    if span > 1e-6:
        shade = (terrain.elevation - terrain.elevation.min()) / span
        rgb = rgb * (0.75 + 0.35 * shade[..., None])
    # Light grid lines every 10 cells help to read distances on a frame.
    rows, cols = terrain.rows, terrain.cols
    width, height = cols * pixels_per_cell, rows * pixels_per_cell
    col_of = np.floor((np.arange(width) + 0.5) / width * (cols - 1) + 0.5).astype(int)
    row_of = np.floor((np.arange(height) + 0.5) / height * (rows - 1) + 0.5).astype(int)
    image = rgb[row_of[:, None], col_of[None, :]]
    line = np.zeros((height, width), dtype=bool)
    line[:, (col_of % 10 == 0) & (np.r_[True, np.diff(col_of) != 0])] = True
    line[(row_of % 10 == 0) & (np.r_[True, np.diff(row_of) != 0]), :] = True
    image[line & (terrain.classes[row_of[:, None], col_of[None, :]] == CellClass.SAFE)] *= 0.85
    return np.clip(image[:, ::-1], 0, 255).astype(np.uint8)


class SimWorld:
    """A PyBullet physics client holding one terrain: ground heightfield, mines, gravity."""

    def __init__(self, terrain: Terrain, *, gui: bool = False, config: WorldConfig | None = None,
                 texture: bool = True) -> None:
        """Connect a physics client (DIRECT unless ``gui``) and build the terrain in it."""
        self.terrain = terrain
        self.config = config or WorldConfig()
        self.gui = bool(gui)
        self.client = connect(gui=self.gui)
        self._closed = False
        self.step_count = 0
        c = self.client
        c.resetSimulation()
        c.setGravity(0.0, 0.0, -self.config.gravity)
        c.setPhysicsEngineParameter(fixedTimeStep=self.config.time_step,
                                    numSolverIterations=self.config.solver_iterations,
                                    numSubSteps=0, deterministicOverlappingPairs=1)
        if self.gui:
            c.configureDebugVisualizer(pybullet.COV_ENABLE_GUI, 0)
        self.heights = physics_elevation(terrain, self.config)
        self.ground = self._build_ground(texture)
        self.mine_bodies: dict[int, Mine] = {}
        self._build_mines()
        # Mines (static rigid bodies, not multibodies, which cost solver time each) and the
        # ground are both static, and every mine is half sunk into the ground: without the
        # filter Bullet builds a cylinder-heightfield contact per mine every step.  Mines
        # still collide with the robot.
        for body in self.mine_bodies:
            c.setCollisionFilterPair(self.ground, body, -1, -1, 0)

    # -- building -----------------------------------------------------------------------------
    def _build_ground(self, texture: bool) -> int:
        """Create the heightfield body aligned with the terrain's cells (module docstring)."""
        c, t = self.client, self.terrain
        heights = self.heights
        if t.rows < 2 or t.cols < 2:
            raise ValueError(f'terrain {t.name!r}: a heightfield needs at least 2 x 2 cells')
        low, high = float(heights.min()), float(heights.max())
        shape = c.createCollisionShape(
            pybullet.GEOM_HEIGHTFIELD, meshScale=[t.resolution, t.resolution, 1.0],
            heightfieldData=heights.ravel().tolist(),  # row-major: x (columns) varies fastest
            numHeightfieldRows=t.cols, numHeightfieldColumns=t.rows,
            heightfieldTextureScaling=1.0)
        centre_x, centre_y = self.grid_centre()
        ground = c.createMultiBody(
            baseMass=0, baseCollisionShapeIndex=shape,
            basePosition=[centre_x, centre_y, (low + high) / 2],
            baseOrientation=c.getQuaternionFromEuler([0.0, 0.0, t.origin.yaw]))
        c.changeDynamics(ground, -1, lateralFriction=self.config.ground_friction,
                         restitution=0.0)
        if texture:
            self._paint(ground)
        else:
            c.changeVisualShape(ground, -1, rgbaColor=[0.7, 0.63, 0.47, 1.0])
        return ground

    def _paint(self, ground: int) -> None:
        """Give the ground the class texture (PyBullet loads textures from files only)."""
        from PIL import Image

        image = ground_texture(self.terrain, pixels_per_cell=self.config.texture_pixels_per_cell)
        handle, path = tempfile.mkstemp(prefix='hexapod_ground_', suffix='.png')
        os.close(handle)
        try:
            Image.fromarray(image).save(path)
            texture_id = self.client.loadTexture(path)
        finally:
            os.unlink(path)
        self.client.changeVisualShape(ground, -1, textureUniqueId=texture_id,
                                      rgbaColor=[1.0, 1.0, 1.0, 1.0])

    def _build_mines(self) -> None:
        """Create a red cylinder per listed mine and a red block per uncovered MINE cell."""
        c, t, cfg = self.client, self.terrain, self.config
        half = cfg.mine_height / 2
        for mine in t.mines:
            radius = max(mine.radius, t.resolution / 2)
            shape = c.createCollisionShape(pybullet.GEOM_CYLINDER, radius=radius,
                                           height=cfg.mine_height)
            visual = c.createVisualShape(pybullet.GEOM_CYLINDER, radius=radius,
                                         length=cfg.mine_height, rgbaColor=[0.85, 0.1, 0.1, 1.0])
            body = c.createMultiBody(0, shape, visual, useMaximalCoordinates=True,
                                     basePosition=[mine.x, mine.y, t.elevation_at(mine.x, mine.y)])
            self.mine_bodies[body] = mine
        cells = np.argwhere(t.classes == CellClass.MINE)
        loose = [(int(r), int(col)) for r, col in cells
                 if not any(math.dist(t.cell_center(int(r), int(col)), (m.x, m.y))
                            <= m.radius + t.resolution for m in t.mines)]
        if not loose:
            return
        size = t.resolution / 2
        shape = c.createCollisionShape(pybullet.GEOM_BOX, halfExtents=[size, size, half])
        visual = c.createVisualShape(pybullet.GEOM_BOX, halfExtents=[size, size, half],
                                     rgbaColor=[0.85, 0.1, 0.1, 1.0])
        for row, col in loose:
            x, y = t.cell_center(row, col)
            body = c.createMultiBody(
                0, shape, visual, useMaximalCoordinates=True,
                basePosition=[x, y, float(t.elevation[row, col])],
                baseOrientation=c.getQuaternionFromEuler([0, 0, t.origin.yaw]))
            self.mine_bodies[body] = Mine(x, y, size)

    # -- queries ------------------------------------------------------------------------------
    def grid_centre(self) -> tuple[float, float]:
        """Return the map point of the grid's centre (the heightfield's origin)."""
        t = self.terrain
        gx, gy = t.cols * t.resolution / 2, t.rows * t.resolution / 2
        cos, sin = math.cos(t.origin.yaw), math.sin(t.origin.yaw)
        return t.origin.x + cos * gx - sin * gy, t.origin.y + sin * gx + cos * gy

    def ground_height(self, x: float, y: float) -> float:
        """Return the physical ground height under a map point (ray test; nan off the ground)."""
        hit = self.client.rayTest([x, y, 50.0], [x, y, -50.0])[0]
        return float(hit[3][2]) if hit[0] == self.ground else math.nan

    @property
    def time_step(self) -> float:
        """The fixed physics time step, seconds."""
        return self.config.time_step

    @property
    def sim_time(self) -> float:
        """Simulated seconds since the world was built."""
        return self.step_count * self.config.time_step

    def is_mine(self, body: int) -> bool:
        """Return whether a body id is one of the mine bodies."""
        return body in self.mine_bodies

    # -- running ------------------------------------------------------------------------------
    def step(self, count: int = 1) -> None:
        """Advance the physics by ``count`` fixed time steps."""
        step = self.client.stepSimulation
        for _ in range(count):
            step()
        self.step_count += count

    def close(self) -> None:
        """Disconnect the physics client (idempotent)."""
        if not self._closed:
            self._closed = True
            try:
                self.client.disconnect()
            except pybullet.error:
                pass

    @property
    def closed(self) -> bool:
        """Whether :meth:`close` has been called."""
        return self._closed

    def __enter__(self) -> 'SimWorld':
        """Return the world itself."""
        return self

    def __exit__(self, *exc: object) -> None:
        """Close the physics client."""
        self.close()
