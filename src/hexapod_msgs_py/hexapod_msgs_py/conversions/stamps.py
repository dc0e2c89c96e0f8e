"""Stamps: integer nanoseconds <-> ``builtin_interfaces/Time``, and headers.

>>> stamp_to_msg(1_500_000_123)
builtin_interfaces.msg.Time(sec=1, nanosec=500000123)
>>> stamp_from_msg(stamp_to_msg(1_500_000_123))
1500000123
"""

from __future__ import annotations

from builtin_interfaces.msg import Time
from std_msgs.msg import Header

from hexapod_msgs_py.validation import check_int, check_stamp_ns, check_str

_NS_PER_S = 10 ** 9


def stamp_to_msg(stamp_ns: int) -> Time:
    """Return ``stamp_ns`` (nanoseconds, >= 0) as a ``builtin_interfaces/Time``."""
    stamp_ns = check_stamp_ns(stamp_ns)
    return Time(sec=stamp_ns // _NS_PER_S, nanosec=stamp_ns % _NS_PER_S)


def stamp_from_msg(stamp: Time) -> int:
    """Return a ``builtin_interfaces/Time`` as integer nanoseconds (>= 0)."""
    sec = check_int('stamp.sec', stamp.sec, minimum=0)
    nanosec = check_int('stamp.nanosec', stamp.nanosec, minimum=0, maximum=_NS_PER_S - 1)
    return sec * _NS_PER_S + nanosec


def header_to_msg(stamp_ns: int, frame_id: str) -> Header:
    """Return a ``std_msgs/Header`` stamped ``stamp_ns`` in frame ``frame_id``."""
    return Header(stamp=stamp_to_msg(stamp_ns), frame_id=check_str('frame_id', frame_id))


def check_frame(field: str, header: Header, expected: str) -> None:
    """Raise ValueError unless ``header.frame_id`` is ``expected``."""
    if header.frame_id != expected:
        raise ValueError(f'{field}: expected frame {expected!r}, got {header.frame_id!r}')
