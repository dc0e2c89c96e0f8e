"""The hexapod's URDF, generated from the shared geometry.

One ``base_link`` box (the body) and, per leg in the order R1, L1, R2, L2, R3, L3, a chain
``<leg>_coxa_link`` - ``<leg>_femur_link`` - ``<leg>_tibia_link`` on the revolute joints
``<leg>_coxa`` (yaw about z), ``<leg>_femur`` and ``<leg>_tibia`` (pitch), and a
``<leg>_foot_link`` sphere of the foot radius on the fixed joint ``<leg>_foot``.  The 18
revolute joints appear in the order of :data:`hexapod_sim.physics.kinematics.JOINT_NAMES`, which is
also PyBullet's joint index order.  Angle conventions: :mod:`hexapod_sim.physics.kinematics`.

The text is plain URDF (no xacro, no mesh files), so PyBullet, ``check_urdf`` and
``robot_state_publisher`` all read it as it is.
"""

from __future__ import annotations

from dataclasses import dataclass
import math
import os
from pathlib import Path
import tempfile
from xml.etree import ElementTree

from hexapod_msgs_py.legs import LEG_NAMES
from hexapod_planner.geometry import Geometry
from .kinematics import JOINT_KINDS, LegLimits

#: Name of the root link (the body).
BASE_LINK = 'base_link'


@dataclass(frozen=True)
class LinkStyle:
    """Sizes and masses the geometry does not fix: segment radii, foot mass, colours."""

    coxa_radius: float = 0.02
    femur_radius: float = 0.016
    tibia_radius: float = 0.012
    foot_mass: float = 0.02
    #: Joint damping (N m s/rad) and friction (N m), as URDF ``<dynamics>``.
    damping: float = 0.05
    friction: float = 0.0


def link_name(leg: int, part: str) -> str:
    """Return the link name of a leg part ('coxa', 'femur', 'tibia' or 'foot')."""
    return f'{LEG_NAMES[leg]}_{part}_link'


def joint_name(leg: int, part: str) -> str:
    """Return the joint name of a leg part ('coxa', 'femur', 'tibia' or 'foot')."""
    return f'{LEG_NAMES[leg]}_{part}'


def foot_link_names() -> tuple[str, ...]:
    """Return the six foot link names in leg order."""
    return tuple(link_name(leg, 'foot') for leg in range(len(LEG_NAMES)))


def _num(value: float) -> str:
    """Format a number compactly and exactly enough for a URDF attribute."""
    text = f'{value:.9g}'
    return '0' if text == '-0' else text


def _vec(*values: float) -> str:
    return ' '.join(_num(v) for v in values)


def _box_inertia(mass: float, x: float, y: float, z: float) -> tuple[float, float, float]:
    """Return the principal inertias of a solid box."""
    return (mass * (y * y + z * z) / 12, mass * (x * x + z * z) / 12, mass * (x * x + y * y) / 12)


def _rod_inertia(mass: float, radius: float, length: float) -> tuple[float, float, float]:
    """Return the principal inertias of a solid cylinder whose axis is x."""
    across = mass * (3 * radius * radius + length * length) / 12
    return (mass * radius * radius / 2, across, across)


def _inertial(parent: ElementTree.Element, mass: float, inertia: tuple[float, float, float],
              xyz: tuple[float, float, float] = (0.0, 0.0, 0.0)) -> None:
    node = ElementTree.SubElement(parent, 'inertial')
    ElementTree.SubElement(node, 'origin', xyz=_vec(*xyz), rpy='0 0 0')
    ElementTree.SubElement(node, 'mass', value=_num(mass))
    ElementTree.SubElement(node, 'inertia', ixx=_num(inertia[0]), ixy='0', ixz='0',
                           iyy=_num(inertia[1]), iyz='0', izz=_num(inertia[2]))


def _shape(parent: ElementTree.Element, tag: str, geometry: tuple[str, dict[str, str]],
           xyz: tuple[float, float, float], rpy: tuple[float, float, float],
           material: str | None = None) -> None:
    node = ElementTree.SubElement(parent, tag)
    ElementTree.SubElement(node, 'origin', xyz=_vec(*xyz), rpy=_vec(*rpy))
    holder = ElementTree.SubElement(node, 'geometry')
    ElementTree.SubElement(holder, geometry[0], **geometry[1])
    if material is not None:
        ElementTree.SubElement(node, 'material', name=material)


def _material(robot: ElementTree.Element, name: str,
              rgba: tuple[float, float, float, float]) -> None:
    node = ElementTree.SubElement(robot, 'material', name=name)
    ElementTree.SubElement(node, 'color', rgba=_vec(*rgba))


def urdf_tree(geometry: Geometry, *, limits: LegLimits | None = None,
              style: LinkStyle | None = None, name: str = 'hexapod') -> ElementTree.Element:
    """Return the URDF of a geometry as an XML element tree (root ``<robot>``)."""
    limits = limits or LegLimits()
    style = style or LinkStyle()
    g = geometry
    robot = ElementTree.Element('robot', name=name)
    _material(robot, 'body_grey', (0.55, 0.57, 0.6, 1.0))
    _material(robot, 'leg_dark', (0.2, 0.22, 0.25, 1.0))
    _material(robot, 'foot_orange', (0.95, 0.55, 0.1, 1.0))

    base = ElementTree.SubElement(robot, 'link', name=BASE_LINK)
    box = ('box', {'size': _vec(g.body_length, g.body_width, g.body_thickness)})
    _shape(base, 'visual', box, (0, 0, 0), (0, 0, 0), 'body_grey')
    _shape(base, 'collision', box, (0, 0, 0), (0, 0, 0))
    _inertial(base, g.body_mass, _box_inertia(g.body_mass, g.body_length, g.body_width,
                                              g.body_thickness))

    segments = {'coxa': (g.coxa_length, g.coxa_mass, style.coxa_radius),
                'femur': (g.femur_length, g.femur_mass, style.femur_radius),
                'tibia': (g.tibia_length, g.tibia_mass, style.tibia_radius)}
    # Cylinders stand along z; turning them by +90 degrees about y lays them along the leg's x.
    along_x = (0.0, math.pi / 2, 0.0)
    for leg in range(len(LEG_NAMES)):
        mount_x, mount_y = g.mount_point(leg)
        mount_yaw = g.side(leg) * math.pi / 2
        parent = BASE_LINK
        origin = ((mount_x, mount_y, 0.0), (0.0, 0.0, mount_yaw))
        for kind in JOINT_KINDS:
            length, mass, radius = segments[kind]
            link = ElementTree.SubElement(robot, 'link', name=link_name(leg, kind))
            rod = ('cylinder', {'radius': _num(radius), 'length': _num(length)})
            _shape(link, 'visual', rod, (length / 2, 0, 0), along_x, 'leg_dark')
            _shape(link, 'collision', rod, (length / 2, 0, 0), along_x)
            _inertial(link, mass, _rod_inertia(mass, radius, length), (length / 2, 0.0, 0.0))
            limit = limits.of(kind)
            joint = ElementTree.SubElement(robot, 'joint', name=joint_name(leg, kind),
                                           type='revolute')
            ElementTree.SubElement(joint, 'parent', link=parent)
            ElementTree.SubElement(joint, 'child', link=link_name(leg, kind))
            ElementTree.SubElement(joint, 'origin', xyz=_vec(*origin[0]), rpy=_vec(*origin[1]))
            # Coxa yaws about z; femur and tibia about -y, so that a positive angle lifts.
            ElementTree.SubElement(joint, 'axis', xyz='0 0 1' if kind == 'coxa' else '0 -1 0')
            ElementTree.SubElement(joint, 'limit', lower=_num(limit.lower),
                                   upper=_num(limit.upper), effort=_num(limit.effort),
                                   velocity=_num(limit.velocity))
            ElementTree.SubElement(joint, 'dynamics', damping=_num(style.damping),
                                   friction=_num(style.friction))
            parent = link_name(leg, kind)
            origin = ((length, 0.0, 0.0), (0.0, 0.0, 0.0))
        foot = ElementTree.SubElement(robot, 'link', name=link_name(leg, 'foot'))
        sphere = ('sphere', {'radius': _num(g.foot_radius)})
        _shape(foot, 'visual', sphere, (0, 0, 0), (0, 0, 0), 'foot_orange')
        _shape(foot, 'collision', sphere, (0, 0, 0), (0, 0, 0))
        inertia = 2 * style.foot_mass * g.foot_radius ** 2 / 5
        _inertial(foot, style.foot_mass, (inertia, inertia, inertia))
        joint = ElementTree.SubElement(robot, 'joint', name=joint_name(leg, 'foot'), type='fixed')
        ElementTree.SubElement(joint, 'parent', link=parent)
        ElementTree.SubElement(joint, 'child', link=link_name(leg, 'foot'))
        ElementTree.SubElement(joint, 'origin', xyz=_vec(*origin[0]), rpy='0 0 0')
    return robot


def urdf_string(geometry: Geometry | None = None, *, limits: LegLimits | None = None,
                style: LinkStyle | None = None, name: str = 'hexapod') -> str:
    """Return the URDF text of a geometry (defaults: the shared default geometry)."""
    tree = urdf_tree(geometry or Geometry(), limits=limits, style=style, name=name)
    ElementTree.indent(tree, space='  ')
    return '<?xml version="1.0"?>\n' + ElementTree.tostring(tree, encoding='unicode') + '\n'


def total_mass(geometry: Geometry, *, style: LinkStyle | None = None) -> float:
    """Return the mass of the whole robot as built by :func:`urdf_string`, kg."""
    style = style or LinkStyle()
    leg = geometry.coxa_mass + geometry.femur_mass + geometry.tibia_mass + style.foot_mass
    return geometry.body_mass + len(LEG_NAMES) * leg


def write_urdf(path: str | Path, geometry: Geometry | None = None, **kwargs) -> Path:
    """Write the URDF of a geometry to ``path`` and return the path."""
    path = Path(path)
    path.write_text(urdf_string(geometry, **kwargs))
    return path


class TemporaryUrdf:
    """A context manager holding the URDF in a temporary file (PyBullet loads files only)."""

    def __init__(self, text: str) -> None:
        """Keep the text until the file is made."""
        self.text = text
        self.path: str | None = None

    def __enter__(self) -> str:
        """Write the file and return its path."""
        handle, self.path = tempfile.mkstemp(prefix='hexapod_', suffix='.urdf')
        with os.fdopen(handle, 'w') as stream:
            stream.write(self.text)
        return self.path

    def __exit__(self, *exc: object) -> None:
        """Remove the file."""
        if self.path is not None:
            try:
                os.unlink(self.path)
            except OSError:
                pass


def urdf_problems(text: str) -> list[str]:
    """Return what is structurally wrong with a URDF text (empty when it is a sound tree)."""
    try:
        robot = ElementTree.fromstring(text)
    except ElementTree.ParseError as error:
        return [f'not XML: {error}']
    if robot.tag != 'robot':
        return [f'root element is <{robot.tag}>, expected <robot>']
    problems = []
    links = [link.get('name') for link in robot.findall('link')]
    if len(set(links)) != len(links):
        problems.append('duplicate link names')
    children: dict[str, str] = {}
    joints = robot.findall('joint')
    if len({joint.get('name') for joint in joints}) != len(joints):
        problems.append('duplicate joint names')
    for joint in joints:
        name = joint.get('name')
        parent = joint.find('parent')
        child = joint.find('child')
        if parent is None or child is None:
            problems.append(f'joint {name}: missing parent or child')
            continue
        for end in (parent.get('link'), child.get('link')):
            if end not in links:
                problems.append(f'joint {name}: unknown link {end!r}')
        if child.get('link') in children:
            problems.append(f'link {child.get("link")!r} has two parent joints')
        children[child.get('link')] = parent.get('link')
        if joint.get('type') == 'revolute' and joint.find('limit') is None:
            problems.append(f'joint {name}: revolute without <limit>')
    roots = [link for link in links if link not in children]
    if len(roots) != 1:
        problems.append(f'expected one root link, found {roots}')
    for link in robot.findall('link'):
        inertial = link.find('inertial')
        if inertial is None or float(inertial.find('mass').get('value')) <= 0:
            problems.append(f'link {link.get("name")}: no positive mass')
    return problems
