"""Detector reports and depth samples as ``sensor_msgs/PointCloud2``, the swept footprint as ``geometry_msgs/PolygonStamped``.

Reports carry the float32 fields ``x, y, z, radius, confidence`` (metres, metres, metres,
metres, 0-1); depth samples ``x, y, z``; both in the ``map`` frame, one point per row.

>>> msg = detections_to_msg([(1.0, 0.5, 0.0, 0.03, 0.98)], stamp_ns=7)
>>> msg.width, [f.name for f in msg.fields], msg.point_step
(1, ['x', 'y', 'z', 'radius', 'confidence'], 20)
>>> [tuple(round(v, 3) for v in p) for p in detections_from_msg(msg)]
[(1.0, 0.5, 0.0, 0.03, 0.98)]
>>> footprint_from_msg(footprint_to_msg([(0, 0), (1, 0), (1, 1)], stamp_ns=7))
[(0.0, 0.0), (1.0, 0.0), (1.0, 1.0)]
"""  # noqa: E501 (one-line summary; shortening would reword it)

from __future__ import annotations

from array import array
from collections.abc import Sequence

from geometry_msgs.msg import Point32, Polygon, PolygonStamped
import numpy as np
from sensor_msgs.msg import PointCloud2, PointField

from hexapod_msgs_py.conversions.stamps import check_frame, header_to_msg
from hexapod_msgs_py.names import MAP_FRAME

#: Fields of a detection cloud, in order.
DETECTION_FIELDS = ('x', 'y', 'z', 'radius', 'confidence')
#: Fields of a depth cloud, in order.
DEPTH_FIELDS = ('x', 'y', 'z')


def _cloud(rows: np.ndarray, names: Sequence[str], stamp_ns: int, frame_id: str) -> PointCloud2:
    rows = np.asarray(rows, dtype=np.float32).reshape(-1, len(names))
    if not np.all(np.isfinite(rows)):
        raise ValueError(f'{names[0]}..{names[-1]}: NaN or infinite value in the points')
    fields = [PointField(name=name, offset=4 * i, datatype=PointField.FLOAT32, count=1)
              for i, name in enumerate(names)]
    return PointCloud2(header=header_to_msg(stamp_ns, frame_id), height=1,
                       width=rows.shape[0], fields=fields, is_bigendian=False,
                       point_step=4 * len(names), row_step=4 * len(names) * rows.shape[0],
                       # An array('B') is taken as is; bytes are checked value by value by the
                       # message's setter (1.5 ms for a step's depth cloud, against 0.04).
                       data=array('B', rows.astype('<f4').tobytes()), is_dense=True)


def _rows(msg: PointCloud2, names: Sequence[str], frame_id: str | None) -> np.ndarray:
    if frame_id is not None:
        check_frame('header', msg.header, frame_id)
    got = [f.name for f in msg.fields]
    if got != list(names) or any(f.datatype != PointField.FLOAT32 or f.offset != 4 * i
                                 for i, f in enumerate(msg.fields)):
        raise ValueError(f'fields: expected float32 {list(names)} packed in order, got {got}')
    count = msg.width * msg.height
    if msg.is_bigendian or msg.point_step != 4 * len(names) or \
            len(msg.data) != count * msg.point_step:
        raise ValueError(f'data: expected {count} little-endian points of '
                         f'{4 * len(names)} bytes, got {len(msg.data)} bytes')
    rows = np.frombuffer(bytes(msg.data), dtype='<f4').reshape(count, len(names))
    if not np.all(np.isfinite(rows)):
        raise ValueError('points: NaN or infinite value')
    return rows.astype(float)


def detections_to_msg(reports: Sequence[Sequence[float]], *, stamp_ns: int,
                      frame_id: str = MAP_FRAME) -> PointCloud2:
    """Return reports ``(x, y, z, radius, confidence)`` as a PointCloud2."""
    return _cloud(np.array(list(reports), dtype=float), DETECTION_FIELDS, stamp_ns, frame_id)


def detections_from_msg(msg: PointCloud2, *,
                        frame_id: str | None = MAP_FRAME) -> list[tuple[float, ...]]:
    """Return the reports of a detection cloud; ValueError names a malformed field."""
    rows = _rows(msg, DETECTION_FIELDS, frame_id)
    if np.any(rows[:, 3] < 0) or np.any((rows[:, 4] < 0) | (rows[:, 4] > 1)):
        raise ValueError('radius, confidence: expected radius >= 0 and confidence in [0, 1]')
    return [tuple(float(v) for v in row) for row in rows]


def depth_to_msg(x: np.ndarray, y: np.ndarray, z: np.ndarray, *, stamp_ns: int,
                 frame_id: str = MAP_FRAME) -> PointCloud2:
    """Return depth samples as a PointCloud2 of ``x, y, z``."""
    return _cloud(np.column_stack([np.ravel(x), np.ravel(y), np.ravel(z)]), DEPTH_FIELDS,
                  stamp_ns, frame_id)


def depth_from_msg(msg: PointCloud2, *,
                   frame_id: str | None = MAP_FRAME) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Return the ``x, y, z`` arrays of a depth cloud."""
    rows = _rows(msg, DEPTH_FIELDS, frame_id)
    return rows[:, 0], rows[:, 1], rows[:, 2]


def footprint_to_msg(corners: Sequence[Sequence[float]], *, stamp_ns: int,
                     frame_id: str = MAP_FRAME) -> PolygonStamped:
    """Return the swept footprint's corners (map frame) as a PolygonStamped."""
    points = [(float(c[0]), float(c[1])) for c in corners]
    if len(points) < 3 or not np.all(np.isfinite(points)):
        raise ValueError(f'footprint: expected at least 3 finite corners, got {points}')
    return PolygonStamped(header=header_to_msg(stamp_ns, frame_id),
                          polygon=Polygon(points=[Point32(x=x, y=y, z=0.0) for x, y in points]))


def footprint_from_msg(msg: PolygonStamped, *,
                       frame_id: str | None = MAP_FRAME) -> list[tuple[float, float]]:
    """Return the corners of a footprint polygon."""
    if frame_id is not None:
        check_frame('header', msg.header, frame_id)
    points = [(float(p.x), float(p.y)) for p in msg.polygon.points]
    if len(points) < 3 or not np.all(np.isfinite(points)):
        raise ValueError(f'footprint: expected at least 3 finite corners, got {len(points)}')
    return points
