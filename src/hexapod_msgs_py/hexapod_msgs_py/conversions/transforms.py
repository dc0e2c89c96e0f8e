"""TF transforms as ``tf2_msgs/msg/TFMessage``: a message where tf2_msgs is installed, or a dict.

``tf2_msgs`` is part of a full ROS install but not of the pip-installed interfaces, so
:func:`transforms_to_msg` imports it when called (ImportError where it is absent) and
:func:`transforms_to_dict` gives the same content as plain data, the form an MCAP writer
encodes with the message's schema text (:mod:`hexapod_msgs_py.schemas`).

>>> from hexapod_msgs_py.domain import FrameTransform
>>> t = FrameTransform('odom', 'base_link', (1.0, 2.0, 0.3), (0.0, 0.0, 0.0, 1.0))
>>> d = transforms_to_dict([t], stamp_ns=1_500_000_000)
>>> d['transforms'][0]['header']['stamp'], d['transforms'][0]['child_frame_id']
({'sec': 1, 'nanosec': 500000000}, 'base_link')
"""

from __future__ import annotations

from collections.abc import Sequence
import importlib.util
from typing import Any

from hexapod_msgs_py.domain import FrameTransform
from hexapod_msgs_py.validation import check_finite

#: Interface name of a TF message.
TF_MESSAGE_TYPE = 'tf2_msgs/msg/TFMessage'


def tf_messages_available() -> bool:
    """Return whether the ``tf2_msgs`` Python package can be imported here."""
    return importlib.util.find_spec('tf2_msgs') is not None


def _checked(transform: FrameTransform) -> FrameTransform:
    for axis, value in zip('xyz', transform.translation):
        check_finite(f'{transform.child}.translation.{axis}', value)
    for axis, value in zip('xyzw', transform.rotation):
        check_finite(f'{transform.child}.rotation.{axis}', value)
    if not transform.parent or not transform.child:
        raise ValueError(f'transform: empty frame id in {transform.parent!r} -> '
                         f'{transform.child!r}')
    return transform


def transforms_to_dict(transforms: Sequence[FrameTransform], *, stamp_ns: int) -> dict[str, Any]:
    """Return a TFMessage as nested dicts (field names of the message), every stamp ``stamp_ns``."""  # noqa: E501
    stamp = {'sec': int(stamp_ns // 1_000_000_000), 'nanosec': int(stamp_ns % 1_000_000_000)}
    return {'transforms': [
        {'header': {'stamp': dict(stamp), 'frame_id': t.parent}, 'child_frame_id': t.child,
         'transform': {'translation': dict(zip('xyz', map(float, t.translation))),
                       'rotation': dict(zip('xyzw', map(float, t.rotation)))}}
        for t in map(_checked, transforms)]}


def transforms_to_msg(transforms: Sequence[FrameTransform], *, stamp_ns: int) -> Any:
    """Return a ``tf2_msgs/msg/TFMessage`` (ImportError where tf2_msgs is not installed)."""
    from geometry_msgs.msg import TransformStamped
    from tf2_msgs.msg import TFMessage

    from hexapod_msgs_py.conversions.stamps import header_to_msg
    msg = TFMessage()
    for t in map(_checked, transforms):
        item = TransformStamped(header=header_to_msg(stamp_ns, t.parent), child_frame_id=t.child)
        item.transform.translation.x, item.transform.translation.y, \
            item.transform.translation.z = map(float, t.translation)
        r = item.transform.rotation
        r.x, r.y, r.z, r.w = map(float, t.rotation)
        msg.transforms.append(item)
    return msg
