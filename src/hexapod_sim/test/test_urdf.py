"""The generated URDF: sound XML, 18 revolute joints in the documented order, FK matches."""

from __future__ import annotations

import math
from xml.etree import ElementTree

import numpy as np
import pybullet
from pybullet_utils.bullet_client import BulletClient
import pytest

from hexapod_planner.geometry import Geometry
from hexapod_sim.bringup import urdf_tool
from hexapod_sim.physics.kinematics import JOINT_NAMES, LegKinematics, LegLimits
from hexapod_sim.physics.urdf import foot_link_names, TemporaryUrdf, total_mass, urdf_problems
from hexapod_sim.physics.urdf import urdf_string


def test_documented_joint_order():
    assert len(JOINT_NAMES) == 18
    assert JOINT_NAMES[:4] == ('R1_coxa', 'R1_femur', 'R1_tibia', 'L1_coxa')
    assert JOINT_NAMES[-1] == 'L3_tibia'


def test_urdf_is_a_sound_tree():
    text = urdf_string(Geometry())
    assert urdf_problems(text) == []
    robot = ElementTree.fromstring(text)
    links = {link.get('name') for link in robot.findall('link')}
    assert len(links) == 1 + 6 * 4
    joints = robot.findall('joint')
    revolute = [j.get('name') for j in joints if j.get('type') == 'revolute']
    assert tuple(revolute) == JOINT_NAMES
    assert sum(j.get('type') == 'fixed' for j in joints) == 6
    for joint in joints:
        assert joint.find('parent').get('link') in links
        assert joint.find('child').get('link') in links
    for joint in (j for j in joints if j.get('type') == 'revolute'):
        limit = joint.find('limit')
        assert float(limit.get('lower')) < float(limit.get('upper'))
        assert float(limit.get('effort')) > 0 and float(limit.get('velocity')) > 0
    for link in robot.findall('link'):
        inertia = link.find('inertial/inertia')
        assert all(float(inertia.get(k)) > 0 for k in ('ixx', 'iyy', 'izz'))


def test_urdf_problems_catches_a_broken_tree():
    text = urdf_string(Geometry()).replace('<parent link="R1_coxa_link"', '<parent link="nowhere"')
    assert any('unknown link' in problem for problem in urdf_problems(text))
    assert urdf_problems('<robot') != []


def test_urdf_loads_in_pybullet_with_18_revolute_joints_in_order():
    geometry = Geometry()
    client = BulletClient(connection_mode=pybullet.DIRECT)
    try:
        with TemporaryUrdf(urdf_string(geometry)) as path:
            body = client.loadURDF(path, flags=pybullet.URDF_USE_INERTIA_FROM_FILE)
        infos = [client.getJointInfo(body, j) for j in range(client.getNumJoints(body))]
        revolute = [info[1].decode() for info in infos if info[2] == pybullet.JOINT_REVOLUTE]
        assert tuple(revolute) == JOINT_NAMES
        limits = LegLimits()
        for info in infos:
            if info[2] == pybullet.JOINT_REVOLUTE:
                kind = info[1].decode().split('_')[1]
                assert info[8] == pytest.approx(limits.of(kind).lower, abs=1e-6)
                assert info[9] == pytest.approx(limits.of(kind).upper, abs=1e-6)
        feet = [info[12].decode() for info in infos if info[2] == pybullet.JOINT_FIXED]
        assert tuple(feet) == foot_link_names()
        mass = sum(client.getDynamicsInfo(body, link)[0] for link in range(-1, len(infos)))
        assert mass == pytest.approx(total_mass(geometry))
    finally:
        client.disconnect()


def test_kinematics_match_pybullet_link_states():
    geometry = Geometry()
    kinematics = LegKinematics(geometry)
    rng = np.random.default_rng(1)
    client = BulletClient(connection_mode=pybullet.DIRECT)
    try:
        with TemporaryUrdf(urdf_string(geometry)) as path:
            body = client.loadURDF(path, useFixedBase=True)
        index = {client.getJointInfo(body, j)[1].decode(): j
                 for j in range(client.getNumJoints(body))}
        low, high = kinematics.lower, kinematics.upper
        for _ in range(5):
            angles = rng.uniform(low, high, size=(6, 3))
            for name, angle in zip(JOINT_NAMES, angles.ravel()):
                client.resetJointState(body, index[name], float(angle))
            feet = [index[name.replace('_link', '')] for name in foot_link_names()]
            measured = np.array([client.getLinkState(body, j, computeForwardKinematics=True)[4]
                                 for j in feet])
            assert np.allclose(measured, kinematics.forward(angles), atol=1e-6)
    finally:
        client.disconnect()


def test_hexapod_urdf_prints_and_writes(capsys, tmp_path):
    assert urdf_tool.main([]) == 0
    printed = capsys.readouterr().out
    assert printed.startswith('<?xml') and urdf_problems(printed) == []
    geometry_file = tmp_path / 'geometry.yaml'
    geometry_file.write_text('sim_node:\n  ros__parameters:\n    geometry:\n'
                             '      tibia_length: 0.2\n')
    out = tmp_path / 'hexapod.urdf'
    assert urdf_tool.main(['--geometry', str(geometry_file), '-o', str(out)]) == 0
    assert 'length="0.2"' in out.read_text()
    assert urdf_tool.main(['--geometry', str(tmp_path / 'missing.yaml')]) == 2


def test_masses_and_inertias_follow_the_geometry():
    heavy = Geometry().with_values(body_mass=9.0)
    robot = ElementTree.fromstring(urdf_string(heavy))
    base = robot.find("link[@name='base_link']")
    assert float(base.find('inertial/mass').get('value')) == 9.0
    izz = float(base.find('inertial/inertia').get('izz'))
    assert izz == pytest.approx(9.0 * (0.70 ** 2 + 0.24 ** 2) / 12)
    assert math.isclose(total_mass(heavy) - total_mass(Geometry()), 3.0)
