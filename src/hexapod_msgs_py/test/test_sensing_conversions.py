"""Detections, depth samples and the swept footprint as standard messages."""

from __future__ import annotations

import numpy as np
import pytest

from hexapod_msgs_py.conversions.sensing import (depth_from_msg, depth_to_msg,
                                                 detections_from_msg, detections_to_msg,
                                                 footprint_from_msg, footprint_to_msg)


def test_detections_round_trip_in_float32():
    reports = [(1.0, 0.5, 0.0, 0.03, 0.98), (2.25, -0.5, 0.01, 0.02, 0.5)]
    back = detections_from_msg(detections_to_msg(reports, stamp_ns=3))
    assert np.allclose(back, reports, atol=1e-6)
    assert detections_from_msg(detections_to_msg([], stamp_ns=3)) == []


def test_depth_round_trip():
    x, y, z = np.arange(4.0), np.ones(4), np.linspace(-0.1, 0.1, 4)
    got = depth_from_msg(depth_to_msg(x, y, z, stamp_ns=1))
    assert all(np.allclose(a, b, atol=1e-6) for a, b in zip(got, (x, y, z)))


def test_malformed_clouds_are_refused_with_the_field_named():
    msg = detections_to_msg([(1.0, 0.5, 0.0, 0.03, 0.98)], stamp_ns=3)
    msg.data = bytes(msg.data)[:-4]
    with pytest.raises(ValueError, match='data'):
        detections_from_msg(msg)
    with pytest.raises(ValueError, match='fields'):
        detections_from_msg(depth_to_msg([1.0], [2.0], [3.0], stamp_ns=1))
    with pytest.raises(ValueError, match='NaN'):
        detections_to_msg([(float('nan'), 0.5, 0.0, 0.03, 0.98)], stamp_ns=3)
    with pytest.raises(ValueError, match='confidence'):
        detections_from_msg(detections_to_msg([(1.0, 0.5, 0.0, 0.03, 1.5)], stamp_ns=3))
    with pytest.raises(ValueError, match='frame'):
        detections_from_msg(detections_to_msg([], stamp_ns=3, frame_id='odom'))


def test_footprint_round_trip_and_refusal():
    corners = [(0.0, 0.0), (1.0, 0.0), (1.0, 1.0), (0.0, 1.0)]
    assert footprint_from_msg(footprint_to_msg(corners, stamp_ns=2)) == corners
    with pytest.raises(ValueError):
        footprint_to_msg([(0.0, 0.0), (1.0, 0.0)], stamp_ns=2)
