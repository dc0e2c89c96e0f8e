"""The robot geometry shared by the walking model and the simulator.

All lengths are metres in the body frame (REP 103: x forward, y left, z up), origin at the
body centre.  The defaults are sized like a small demining hexapod (0.7 m long, about 8 kg).
Legs are listed in the order R1, L1, R2, L2, R3, L3.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass, fields, replace
import math
from pathlib import Path
from typing import Any, Mapping

from hexapod_msgs_py.legs import LEG_NAMES, NUM_LEGS


class GeometryError(ValueError):
    """A geometry that is not physically sensible; the message names the field."""


@dataclass(frozen=True)
class Geometry:
    """Dimensions and limits of the hexapod, with the walking-model parameters tied to them."""

    #: Body box length (x), width (y) and thickness (z).
    body_length: float = 0.70
    body_width: float = 0.24
    body_thickness: float = 0.06
    body_mass: float = 6.0
    #: Leg mount points (coxa joints) along x for the front, middle and rear pair.
    mount_x: tuple[float, float, float] = (0.30, 0.0, -0.30)
    #: Lateral distance of the mount points from the body's centre line.
    mount_y: float = 0.12
    #: Nominal lateral distance of the feet from the body's centre line.
    foot_y: float = 0.30
    #: Length of each leg workspace (LW) along the walking direction; also dkSmax, the
    #: maximal step a leg makes relative to the body.
    workspace_length: float = 0.20
    #: Offset of the workspace centre from the mount point along x (per pair: front, mid, rear).
    workspace_offset_x: tuple[float, float, float] = (0.0, 0.0, 0.0)
    #: How far a foot may land beside its nominal track, either side.
    lateral_reach: float = 0.04
    #: How far outward beyond its nominal track a foot may stand while the robot turns in
    #: place: the 2-D leg workspace of a turn (:meth:`Geometry.turn_workspace`) spans the
    #: along-track workspace times ``lateral_reach`` inward and this much outward.  The
    #: straight walk never uses it.  hexapod_sim's tests check that the URDF's joints and
    #: limits reach the whole region (IK) with the foot at its standing height give or take
    #: the step height, and lifted by the lift height.
    turn_outer_reach: float = 0.08
    #: Radius of the foot's contact pad.
    foot_radius: float = 0.02
    #: Largest height difference between the old and the new foothold of a swing leg.
    max_step_height: float = 0.06
    #: Largest elevation spread under one foot for the cell to count as a foothold.
    max_foot_roughness: float = 0.03
    #: Leg segments (coxa, femur, tibia) and their masses, for the simulator.
    coxa_length: float = 0.05
    femur_length: float = 0.12
    tibia_length: float = 0.17
    coxa_mass: float = 0.08
    femur_mass: float = 0.12
    tibia_mass: float = 0.10
    #: Body height above the ground when standing.
    standing_height: float = 0.12
    #: Height the swing foot lifts above its path.
    lift_height: float = 0.05
    #: Minimal static stability margin (distance of the centre of mass projection from the
    #: nearest support polygon edge) during the whole body shift.
    stability_margin: float = 0.03
    #: Safety margin in cells around every forbidden cell: the cell grid's pre-filter of the
    #: foothold test (forbidden cells grown by the pad plus this many cells).
    safety_margin_cells: int = 1
    #: Safety margin in metres from the foot pad's edge to every forbidden geometry
    #: (forbidden cells as squares, known mines as discs), at any heading and resolution:
    #: the demining parameter.
    safety_margin: float = 0.02
    #: Placement tolerance in metres: the worst-case distance between where a foot is
    #: placed and where it lands (or slips to while it stands), measured on the backends
    #: (``hexapod_landing_error``, docs/safety.md).  Footholds are planned
    #: ``safety_margin + placement_tolerance`` from every forbidden geometry, so that a
    #: measured foot keeps the whole ``safety_margin``.
    placement_tolerance: float = 0.0

    def __post_init__(self) -> None:
        """Reject non-physical values with a message naming the field."""
        for item in fields(self):
            value = getattr(self, item.name)
            values = value if isinstance(value, tuple) else (value,)
            for number in values:
                if (not isinstance(number, (int, float)) or isinstance(number, bool)
                        or not math.isfinite(number)):
                    raise GeometryError(f'geometry.{item.name}: expected finite numbers, '
                                        f'got {value!r}')
        positive = ('body_length', 'body_width', 'body_thickness', 'body_mass', 'foot_y',
                    'workspace_length', 'foot_radius', 'coxa_length', 'femur_length',
                    'tibia_length', 'coxa_mass', 'femur_mass', 'tibia_mass', 'standing_height')
        for name in positive:
            if getattr(self, name) <= 0:
                raise GeometryError(f'geometry.{name}: must be > 0, got {getattr(self, name)!r}')
        for name in ('lateral_reach', 'turn_outer_reach', 'max_step_height',
                     'max_foot_roughness', 'stability_margin', 'lift_height', 'mount_y',
                     'safety_margin', 'placement_tolerance'):
            if getattr(self, name) < 0:
                raise GeometryError(f'geometry.{name}: must be >= 0, got {getattr(self, name)!r}')
        if len(self.mount_x) != 3 or len(self.workspace_offset_x) != 3:
            raise GeometryError('geometry.mount_x and workspace_offset_x: '
                                'expected 3 values (front, mid, rear)')
        if not self.mount_x[0] > self.mount_x[1] > self.mount_x[2]:
            raise GeometryError('geometry.mount_x: must decrease front to rear, '
                                f'got {self.mount_x!r}')
        if self.foot_y <= self.mount_y:
            raise GeometryError(f'geometry.foot_y: must exceed mount_y ({self.mount_y}), '
                                f'got {self.foot_y}')
        if self.turn_outer_reach < self.lateral_reach:
            raise GeometryError('geometry.turn_outer_reach: must be >= lateral_reach '
                                f'({self.lateral_reach}) so that every straight-walk stance '
                                f'lies in the turn workspace, got {self.turn_outer_reach}')
        if self.foot_y - self.lateral_reach <= self.mount_y:
            raise GeometryError(f'geometry.lateral_reach: the inner edge of the workspace '
                                f'(foot_y - lateral_reach) must lie outside mount_y '
                                f'({self.mount_y}), got {self.lateral_reach}')
        if (int(self.safety_margin_cells) != self.safety_margin_cells
                or self.safety_margin_cells < 0):
            raise GeometryError(f'geometry.safety_margin_cells: expected an integer >= 0, '
                                f'got {self.safety_margin_cells!r}')
        reach = self.femur_length + self.tibia_length
        if math.hypot(self.foot_y - self.mount_y - self.coxa_length,
                      self.standing_height) >= reach:
            raise GeometryError('geometry: the legs cannot reach the nominal foot position '
                                f'(femur + tibia = {reach:.3f} m)')

    # -- per-leg quantities -------------------------------------------------------------------
    def side(self, leg: int) -> float:
        """Return +1 for a left leg, -1 for a right leg (y axis points left)."""
        return 1.0 if LEG_NAMES[leg].startswith('L') else -1.0

    def pair(self, leg: int) -> int:
        """Return 0, 1, 2 for the front, middle and rear pair."""
        return leg // 2

    def mount_point(self, leg: int) -> tuple[float, float]:
        """Return the coxa joint of a leg in the body frame."""
        return self.mount_x[self.pair(leg)], self.side(leg) * self.mount_y

    def workspace(self, leg: int) -> tuple[float, float]:
        """Return the (back, front) limits of a leg's workspace along x in the body frame."""
        centre = self.mount_x[self.pair(leg)] + self.workspace_offset_x[self.pair(leg)]
        half = self.workspace_length / 2
        return centre - half, centre + half

    def turn_workspace(self, leg: int) -> tuple[float, float, float, float]:
        """Return the 2-D leg workspace of a turn as ``(x_min, x_max, y_min, y_max)``, body frame.

        Along the body it is the straight walk's workspace; across it reaches
        ``lateral_reach`` inward of the nominal track and ``turn_outer_reach`` outward.  It
        contains every foot position of the 1-D workspace (the track within
        ``lateral_reach``), so a turn can start from and end in a straight-walk stance.
        """
        back, front = self.workspace(leg)
        inner = self.foot_y - self.lateral_reach
        outer = self.foot_y + self.turn_outer_reach
        if self.side(leg) > 0:
            return back, front, inner, outer
        return back, front, -outer, -inner

    def nominal_foot(self, leg: int) -> tuple[float, float]:
        """Return the foot at its workspace centre on its nominal track, body frame."""
        back, front = self.workspace(leg)
        return (back + front) / 2, self.side(leg) * self.foot_y

    def footprint_half_extent(self) -> tuple[float, float]:
        """Return the half extents (x, y) of the region all feet can occupy, body frame."""
        x = max(max(abs(b), abs(f)) for b, f in (self.workspace(leg) for leg in range(NUM_LEGS)))
        return x + self.foot_radius, self.foot_y + self.lateral_reach + self.foot_radius

    def to_dict(self) -> dict[str, Any]:
        """Return the geometry as plain values (tuples as lists), e.g. for YAML or ROS params."""
        return {key: list(value) if isinstance(value, tuple) else value
                for key, value in asdict(self).items()}

    def with_values(self, **values: Any) -> 'Geometry':
        """Return a copy with some fields replaced (validated)."""
        return replace(self, **_coerce(values))


def _coerce(values: Mapping[str, Any]) -> dict[str, Any]:
    """Turn lists into tuples and reject unknown keys."""
    known = {item.name for item in fields(Geometry)}
    unknown = sorted(set(values) - known)
    if unknown:
        raise GeometryError(f'geometry: unknown key(s) {", ".join(unknown)}; '
                            f'known: {", ".join(sorted(known))}')
    return {key: tuple(value) if isinstance(value, list) else value
            for key, value in values.items()}


def geometry_from_mapping(values: Mapping[str, Any]) -> Geometry:
    """Build a geometry from defaults overridden by a mapping (unknown keys are an error)."""
    return Geometry(**_coerce(values))


def load_geometry(path: str | Path | None) -> Geometry:
    """Load a geometry YAML file: plain keys, or a ROS param file with a ``geometry`` section.

    ``None`` or an empty path gives the defaults.
    """
    if path is None or str(path) == '':
        return Geometry()
    import yaml

    path = Path(path)
    try:
        data = yaml.safe_load(path.read_text()) or {}
    except (OSError, yaml.YAMLError) as error:
        raise GeometryError(f'{path}: cannot read geometry file: {error}') from None
    if not isinstance(data, dict):
        raise GeometryError(f'{path}: expected a mapping of geometry keys')
    # Accept a ROS 2 parameter file: {node: {ros__parameters: {geometry: {...}}}}.
    for section in data.values():
        if isinstance(section, dict) and 'ros__parameters' in section:
            data = section['ros__parameters'].get('geometry', {})
            break
    data = data.get('geometry', data)
    try:
        return geometry_from_mapping(data)
    except (GeometryError, TypeError) as error:
        raise GeometryError(f'{path}: {error}') from None
