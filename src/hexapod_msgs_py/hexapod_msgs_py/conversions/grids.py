"""The footprint map as ``nav_msgs/OccupancyGrid`` and the elevation as a 32FC1 Image.

Both are numpy 2-D arrays with rows along ``y`` and columns along ``x``; row 0 is the
lowest ``y``, which is the row order of ``OccupancyGrid.data``, so the elevation image is
aligned cell for cell with the grid (no flip).  Cells hold -1 (unknown), 0 (safe) ..
100 (forbidden).

>>> cells = np.array([[0, 100, -1], [0, 0, 0]], dtype=np.int8)
>>> msg = occupancy_grid_to_msg(cells, resolution=0.05, origin=(-1.0, -0.5, 0.0))
>>> msg.info.width, msg.info.height, list(msg.data)
(3, 2, [0, 100, -1, 0, 0, 0])
>>> grid = occupancy_grid_from_msg(msg)
>>> bool((grid.cells == cells).all()), grid.resolution, grid.origin
(True, 0.05, (-1.0, -0.5, 0.0))
>>> image = elevation_to_msg(np.zeros((2, 3), dtype=np.float32))
>>> image.encoding, image.step, image.is_bigendian
('32FC1', 12, 0)
"""

from __future__ import annotations

from array import array
from typing import NamedTuple

from geometry_msgs.msg import Point, Pose
from nav_msgs.msg import MapMetaData, OccupancyGrid
import numpy as np
from sensor_msgs.msg import Image

from hexapod_msgs_py.conversions.geometry import quaternion_to_yaw, yaw_to_quaternion
from hexapod_msgs_py.conversions.stamps import (
    check_frame, header_to_msg, stamp_from_msg, stamp_to_msg)
from hexapod_msgs_py.names import MAP_FRAME
from hexapod_msgs_py.validation import (
    check_elevation, check_finite, check_occupancy, check_pose2d, check_positive)

#: Image encoding of the elevation: one little-endian float32 per cell.
ELEVATION_ENCODING: str = '32FC1'

_UINT32_MAX = 2 ** 32 - 1


class GridMap(NamedTuple):
    """A footprint map: cells (rows = y, columns = x), cell size and the pose of cell (0, 0)."""

    cells: np.ndarray
    #: Cell edge, metres.
    resolution: float
    #: ``(x, y, yaw)`` of the corner of cell (0, 0) in the map frame.
    origin: tuple[float, float, float]
    stamp_ns: int = 0


def occupancy_grid_to_msg(cells: np.ndarray, *, resolution: float,
                          origin: tuple[float, float, float] = (0.0, 0.0, 0.0),
                          stamp_ns: int = 0, frame_id: str = MAP_FRAME) -> OccupancyGrid:
    """Return an int8 array of -1, 0..100 (rows = y) as an OccupancyGrid."""
    cells = check_occupancy('cells', cells)
    x, y, yaw = check_pose2d('origin', origin)
    resolution = check_positive('resolution', resolution)
    if not np.isfinite(np.float32(resolution)) or np.float32(resolution) == 0.0:
        raise ValueError(f'resolution: expected a positive float32 number, got {resolution!r}')
    height, width = cells.shape
    info = MapMetaData(
        map_load_time=stamp_to_msg(stamp_ns), resolution=resolution, width=width, height=height,
        origin=Pose(position=Point(x=x, y=y, z=0.0), orientation=yaw_to_quaternion(yaw)))
    return OccupancyGrid(header=header_to_msg(stamp_ns, frame_id), info=info,
                         data=array('b', cells.tobytes()))


def occupancy_grid_from_msg(msg: OccupancyGrid, *, frame_id: str | None = MAP_FRAME
                            ) -> GridMap:
    """Return the cells, resolution and origin of an OccupancyGrid (``frame_id=None``: any).

    The resolution travels as float32; it comes back as the shortest decimal of that float32
    (0.05 stays 0.05 rather than 0.05000000074505806).
    """
    if frame_id is not None:
        check_frame('occupancy grid', msg.header, frame_id)
    width, height = int(msg.info.width), int(msg.info.height)
    if len(msg.data) != width * height:
        raise ValueError(f'data: expected width*height = {width}*{height} = {width * height} '
                         f'cells, got {len(msg.data)}')
    cells = check_occupancy('data', np.array(msg.data, dtype=np.int8).reshape(height, width))
    origin = msg.info.origin
    return GridMap(
        cells=cells,
        resolution=_float32_exact(check_positive('info.resolution', msg.info.resolution)),
        origin=(check_finite('info.origin.position.x', origin.position.x),
                check_finite('info.origin.position.y', origin.position.y),
                quaternion_to_yaw(origin.orientation)),
        stamp_ns=stamp_from_msg(msg.header.stamp))


def _float32_exact(value: float) -> float:
    # MapMetaData.resolution is float32: 0.05 comes back as 0.05000000074505806.  Return the
    # shortest decimal that is the same float32, which is what the sender wrote.
    single = np.float32(value)
    return float(np.format_float_positional(single, unique=True))


def elevation_to_msg(heights: np.ndarray, *, stamp_ns: int = 0,
                     frame_id: str = MAP_FRAME) -> Image:
    """Return a 2-D array of heights (metres, rows = y as in the grid) as a 32FC1 Image."""
    heights = check_elevation('heights', heights)
    height, width = heights.shape
    if width * 4 > _UINT32_MAX:
        raise ValueError(f'heights: expected at most {_UINT32_MAX // 4} columns, got {width}')
    return Image(header=header_to_msg(stamp_ns, frame_id), height=height, width=width,
                 encoding=ELEVATION_ENCODING, is_bigendian=0, step=4 * width,
                 data=array('B', heights.astype('<f4').tobytes()))


def elevation_from_msg(msg: Image, *, frame_id: str | None = MAP_FRAME) -> np.ndarray:
    """Return the heights of a 32FC1 Image as a float32 array; NaN and inf are refused."""
    if frame_id is not None:
        check_frame('elevation', msg.header, frame_id)
    if msg.encoding != ELEVATION_ENCODING:
        raise ValueError(f'encoding: expected {ELEVATION_ENCODING!r}, got {msg.encoding!r}')
    width, height, step = int(msg.width), int(msg.height), int(msg.step)
    if step < 4 * width:
        raise ValueError(f'step: expected at least 4*width = {4 * width}, got {step}')
    if len(msg.data) != step * height:
        raise ValueError(f'data: expected step*height = {step * height} bytes, '
                         f'got {len(msg.data)}')
    order = '>' if msg.is_bigendian else '<'
    rows = np.frombuffer(bytes(msg.data), dtype=np.uint8).reshape(height, step)
    heights = rows[:, :4 * width].copy().view(f'{order}f4').reshape(height, width)
    return check_elevation('data', heights.astype(np.float32))
