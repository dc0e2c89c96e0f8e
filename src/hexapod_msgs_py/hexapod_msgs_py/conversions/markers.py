"""Mines as ``visualization_msgs/MarkerArray``: red cylinders in namespace ``mines``.

The first marker is a DELETEALL, so that a latched array replaces whatever an RViz
display showed before (a new terrain has other mines); then one CYLINDER per mine with
``id`` its position in the list, diameter twice the radius.

>>> msg = mines_to_msg([(1.0, 2.0, 0.1)])
>>> [marker.action for marker in msg.markers] == [Marker.DELETEALL, Marker.ADD]
True
>>> mines_from_msg(msg)
[(1.0, 2.0, 0.1)]
"""

from __future__ import annotations

from collections.abc import Sequence

from geometry_msgs.msg import Point, Pose, Quaternion, Vector3
from std_msgs.msg import ColorRGBA
from visualization_msgs.msg import Marker, MarkerArray

from hexapod_msgs_py.conversions.stamps import check_frame, header_to_msg
from hexapod_msgs_py.domain import Point3
from hexapod_msgs_py.names import MAP_FRAME
from hexapod_msgs_py.validation import check_finite, check_mines, check_positive

#: Marker namespace of the mines.
MINES_NAMESPACE: str = 'mines'
#: Colour of a mine marker: red, slightly transparent so the footholds stay visible.
MINE_COLOR: tuple[float, float, float, float] = (1.0, 0.0, 0.0, 0.8)


def mines_to_msg(mines: Sequence[Point3], *, stamp_ns: int = 0, frame_id: str = MAP_FRAME,
                 height: float = 0.05) -> MarkerArray:
    """Return ``(x, y, radius)`` mines as a DELETEALL marker then one red cylinder each."""
    mines = check_mines(mines)
    height = check_positive('height', height)
    header = header_to_msg(stamp_ns, frame_id)
    markers = [Marker(header=header, ns=MINES_NAMESPACE, id=0, action=Marker.DELETEALL)]
    red, green, blue, alpha = MINE_COLOR
    for index, (x, y, radius) in enumerate(mines):
        markers.append(Marker(
            header=header, ns=MINES_NAMESPACE, id=index, type=Marker.CYLINDER,
            action=Marker.ADD,
            pose=Pose(position=Point(x=x, y=y, z=height / 2.0), orientation=Quaternion(w=1.0)),
            scale=Vector3(x=2.0 * radius, y=2.0 * radius, z=height),
            color=ColorRGBA(r=red, g=green, b=blue, a=alpha)))
    return MarkerArray(markers=markers)


def mines_from_msg(msg: MarkerArray, *, frame_id: str | None = MAP_FRAME) -> list[Point3]:
    """Return the ``(x, y, radius)`` of the mine cylinders of ``msg``, ordered by id.

    Markers of other namespaces and DELETE/DELETEALL markers are skipped.
    """
    found: dict[int, Point3] = {}
    for marker in msg.markers:
        if marker.ns != MINES_NAMESPACE or marker.action != Marker.ADD:
            continue
        field = f'markers (mines id {marker.id})'
        if marker.type != Marker.CYLINDER:
            raise ValueError(f'{field}.type: expected CYLINDER ({Marker.CYLINDER}), '
                             f'got {marker.type!r}')
        if frame_id is not None:
            check_frame(field, marker.header, frame_id)
        if marker.id in found:
            raise ValueError(f'{field}.id: expected a unique id, got {marker.id!r} twice')
        diameter = check_positive(f'{field}.scale.x', marker.scale.x)
        check_finite(f'{field}.scale.y', marker.scale.y)
        found[marker.id] = (marker.pose.position.x, marker.pose.position.y, diameter / 2.0)
    return list(check_mines([found[key] for key in sorted(found)]))
