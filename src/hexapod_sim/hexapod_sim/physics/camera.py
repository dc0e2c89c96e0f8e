"""Pictures of a run: headless TinyRenderer frames, an animated GIF (or MP4), a top-down map.

:class:`Camera` renders the robot on the terrain with PyBullet's CPU renderer
(``ER_TINY_RENDERER``: no display, no OpenGL), so it works in ``DIRECT`` mode on CI.
:class:`FrameRecorder` is the ``on_frame`` hook of
:class:`~hexapod_sim.execution.backends.PyBulletBackend` and keeps the frames of a run;
:func:`write_gif` and :func:`write_mp4` turn them into an animation, and
:func:`write_topdown` draws the terrain from above with every foothold of the walk
(:func:`hexapod_terrain.render.render_topdown`).
"""

from __future__ import annotations

from dataclasses import dataclass
import importlib.util
import math
from pathlib import Path
import sys
from typing import Sequence

import numpy as np

from hexapod_terrain.grid import Pose2D, Terrain
from .bullet import BulletClient, pybullet


@dataclass(frozen=True)
class CameraConfig:
    """Image size and a chase view of the body (angles in degrees, distances in metres)."""

    width: int = 480
    height: int = 270
    #: Vertical field of view.
    fov: float = 45.0
    #: Distance of the eye from the body centre.
    distance: float = 1.5
    #: Camera yaw relative to looking along the walking direction from behind (positive
    #: swings the eye round to the robot's right), and pitch (negative = from above).
    yaw: float = 30.0
    pitch: float = -28.0
    near: float = 0.02
    far: float = 20.0
    #: Point the camera aims at, relative to the body centre, in the map frame.
    target_offset: tuple[float, float, float] = (0.0, 0.0, -0.05)

    def __post_init__(self) -> None:
        """Reject empty images and a degenerate view."""
        if self.width < 8 or self.height < 8:
            raise ValueError(f'camera: image of {self.width}x{self.height} is too small')
        if not 1.0 <= self.fov <= 170.0 or not 0 < self.near < self.far:
            raise ValueError('camera: fov must be in [1, 170] degrees and 0 < near < far')


class Camera:
    """A TinyRenderer camera on one physics client."""

    def __init__(self, client: BulletClient, *, config: CameraConfig | None = None) -> None:
        """Bind the client; nothing is rendered until :meth:`render`."""
        self.client = client
        self.config = config or CameraConfig()
        c = self.config
        self._projection = client.computeProjectionMatrixFOV(c.fov, c.width / c.height,
                                                             c.near, c.far)

    def render(self, target: Sequence[float], *, heading: float = 0.0) -> np.ndarray:
        """Return an RGB image (h, w, 3) looking at ``target`` (map frame) from the chase view."""
        c = self.config
        aim = [float(target[i]) + c.target_offset[i] for i in range(3)]
        view = self.client.computeViewMatrixFromYawPitchRoll(
            cameraTargetPosition=aim, distance=c.distance,
            yaw=math.degrees(heading) - 90.0 + c.yaw, pitch=c.pitch, roll=0.0, upAxisIndex=2)
        _, _, rgba, _, _ = self.client.getCameraImage(
            c.width, c.height, viewMatrix=view, projectionMatrix=self._projection,
            renderer=pybullet.ER_TINY_RENDERER, shadow=1, lightDirection=[0.4, -0.3, 1.0])
        return np.asarray(rgba, dtype=np.uint8).reshape(c.height, c.width, 4)[:, :, :3].copy()

    def render_body(self, backend) -> np.ndarray:
        """Return a frame that follows a backend's body (anything with body_position/body_rpy)."""
        return self.render(backend.body_position, heading=backend.model.start.yaw)


class FrameRecorder:
    """Collects frames of a PyBullet run; pass it as the backend's ``on_frame`` hook."""

    def __init__(self, *, config: CameraConfig | None = None, limit: int = 2000) -> None:
        """Make an empty recorder; the camera binds to the first backend that calls it."""
        self.config = config or CameraConfig()
        self.limit = int(limit)
        self.frames: list[np.ndarray] = []
        self._camera: Camera | None = None

    def __call__(self, backend) -> None:
        """Render one frame of ``backend`` (stops silently past ``limit`` frames)."""
        if len(self.frames) >= self.limit:
            return
        if self._camera is None or self._camera.client is not backend.client:
            self._camera = Camera(backend.client, config=self.config)
        self.frames.append(self._camera.render_body(backend))


def save_png(image: np.ndarray, path: str | Path) -> Path:
    """Write an RGB image to a PNG file and return its path."""
    from PIL import Image

    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    Image.fromarray(np.asarray(image, dtype=np.uint8)).save(path)
    return path


def write_gif(frames: Sequence[np.ndarray], path: str | Path, *, fps: float = 10.0) -> Path:
    """Write frames as an endlessly looping animated GIF and return its path."""
    import imageio.v3 as iio

    if not frames:
        raise ValueError('write_gif: no frames to write')
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    iio.imwrite(path, list(frames), duration=1000.0 / fps, loop=0)
    return path


def mp4_available() -> bool:
    """Return whether imageio can write MP4 (it needs the imageio-ffmpeg package)."""
    return importlib.util.find_spec('imageio_ffmpeg') is not None


def write_mp4(frames: Sequence[np.ndarray], path: str | Path, *, fps: float = 10.0) -> Path | None:
    """Write frames as an MP4 and return its path; None (with a message) without imageio-ffmpeg."""
    if not mp4_available():
        print(f'write_mp4: skipped {path}: MP4 needs the imageio-ffmpeg package '
              '(pip install imageio-ffmpeg); the GIF has the same frames', file=sys.stderr)
        return None
    import imageio.v2 as imageio

    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    # Even sizes: H.264 needs them.
    frames = [np.asarray(f)[: f.shape[0] // 2 * 2, : f.shape[1] // 2 * 2] for f in frames]
    with imageio.get_writer(path, fps=fps) as writer:
        for frame in frames:
            writer.append_data(frame)
    return path


def write_topdown(terrain: Terrain, path: str | Path, *,
                  footholds: Sequence[tuple[float, float, int]] = (),
                  trail: Sequence[Sequence[float]] = (),
                  stance: Sequence[Sequence[float]] | None = None, body: Pose2D | None = None,
                  title: str | None = None,
                  route: Sequence[Sequence[float]] | None = None) -> Path:
    """Draw the terrain from above with the walk's footholds ``(x, y, leg)`` and body trail.

    ``route``: the planned route's segments ``(x, y, yaw, length)``, drawn with its turns.
    """
    from hexapod_terrain.render import render_topdown

    return render_topdown(terrain, path, footholds=list(footholds) or None,
                          trail=[tuple(p)[:2] for p in trail] or None,
                          stance=[tuple(p)[:2] for p in stance] if stance is not None else None,
                          body=body, title=title, route=route)
