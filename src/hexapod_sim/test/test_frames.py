"""The TF tree from the URDF: chained up to the map it puts the feet where the kinematics do."""

from __future__ import annotations

import math
import sys
import types

import numpy as np
import pytest

from hexapod_msgs_py import names
from hexapod_msgs_py.conversions.transforms import transforms_to_dict, transforms_to_msg
from hexapod_msgs_py.legs import LEG_NAMES
from hexapod_planner.geometry import Geometry
from hexapod_sim.physics.frames import (body_transform, chain_to_root, quaternion_from_rpy,
                                        stance_transforms, UrdfTree)
from hexapod_sim.physics.kinematics import body_to_map, JOINT_NAMES, LegKinematics, yaw_matrix
from hexapod_sim.physics.urdf import urdf_string


@pytest.fixture(scope='module')
def tree() -> UrdfTree:
    return UrdfTree.parse(urdf_string())


def test_tree_has_every_joint_and_the_map_odom_link(tree):
    assert tuple(j.name for j in tree.moving) == JOINT_NAMES
    static = tree.static_transforms()
    assert (static[0].parent, static[0].child) == (names.MAP_FRAME, names.ODOM_FRAME)
    assert {t.child for t in static[1:]} == {f'{leg}_foot_link' for leg in LEG_NAMES}


def test_feet_from_tf_are_the_forward_kinematics(tree):
    kinematics = LegKinematics(Geometry())
    rng = np.random.default_rng(5)
    for _ in range(20):
        angles = rng.uniform(kinematics.lower, kinematics.upper, size=(6, 3))
        yaw = rng.uniform(-math.pi, math.pi)
        body = rng.uniform(-2, 2, 3)
        rotation = quaternion_from_rpy(0.0, 0.0, yaw)
        transforms = tree.static_transforms() + stance_transforms(
            tree, body_transform(*body, rotation), JOINT_NAMES, angles.ravel())
        expected = body_to_map(kinematics.forward(angles), position=body,
                               rotation=yaw_matrix(yaw))
        for leg, name in enumerate(LEG_NAMES):
            position, _ = chain_to_root(transforms, f'{name}_foot_link')
            np.testing.assert_allclose(position, expected[leg], atol=1e-9)
        position, q = chain_to_root(transforms, names.BASE_FRAME)
        np.testing.assert_allclose(position, body, atol=1e-12)
        np.testing.assert_allclose(abs(np.dot(q, rotation)), 1.0, atol=1e-12)


def test_missing_joint_and_broken_chain_are_refused(tree):
    with pytest.raises(KeyError, match='R1_coxa'):
        tree.joint_transforms({})
    with pytest.raises(ValueError, match='no transform reaches'):
        chain_to_root(tree.static_transforms(), 'R1_foot_link')
    with pytest.raises(ValueError, match='not XML'):
        UrdfTree.parse('<robot')


def test_tf_message_content(tree, monkeypatch):
    """Both forms of a TFMessage carry the same frames and numbers (tf2_msgs stubbed here)."""
    class TFMessage:
        def __init__(self):
            self.transforms = []
    package = types.ModuleType('tf2_msgs')
    package.msg = types.ModuleType('tf2_msgs.msg')
    package.msg.TFMessage = TFMessage
    monkeypatch.setitem(sys.modules, 'tf2_msgs', package)
    monkeypatch.setitem(sys.modules, 'tf2_msgs.msg', package.msg)
    transforms = tree.static_transforms()
    msg = transforms_to_msg(transforms, stamp_ns=3_000_000_007)
    plain = transforms_to_dict(transforms, stamp_ns=3_000_000_007)
    assert len(msg.transforms) == len(plain['transforms']) == len(transforms)
    for item, data, t in zip(msg.transforms, plain['transforms'], transforms):
        assert (item.header.frame_id, item.child_frame_id) == (t.parent, t.child)
        assert (item.header.stamp.sec, item.header.stamp.nanosec) == (3, 7)
        assert data['header']['stamp'] == {'sec': 3, 'nanosec': 7}
        assert item.transform.translation.x == data['transform']['translation']['x']
        assert item.transform.rotation.w == data['transform']['rotation']['w']
    bad = [body_transform(math.nan, 0.0, 0.0, (0.0, 0.0, 0.0, 1.0))]
    with pytest.raises(ValueError, match='base_link.translation.x'):
        transforms_to_dict(bad, stamp_ns=1)
