"""Geometry validation, the stability margin, and the stable action set."""

import math

import pytest

from hexapod_msgs_py.legs import action_names, LEG_NAMES, swing_legs
from hexapod_planner.actions import nominal_margin, stable_actions, TRIPOD_A, TRIPOD_B
from hexapod_planner.geometry import Geometry, GeometryError, load_geometry
from hexapod_planner.stability import convex_hull, shift_limit, stability_margin


def test_default_geometry_has_workspaces_in_leg_order():
    g = Geometry()
    backs = [g.workspace(leg)[0] for leg in range(6)]
    assert backs[0] > backs[2] > backs[4]          # front pair ahead of the rear pair
    assert g.side(LEG_NAMES.index('L1')) == 1.0 and g.side(LEG_NAMES.index('R1')) == -1.0
    assert g.workspace(0)[1] - g.workspace(0)[0] == pytest.approx(g.workspace_length)


@pytest.mark.parametrize('field,value', [('workspace_length', 0.0), ('foot_radius', -0.01),
                                         ('stability_margin', float('nan')),
                                         ('mount_x', (0.0, 0.1, -0.1)),
                                         ('safety_margin_cells', 1.5),
                                         ('safety_margin', -0.01)])
def test_bad_geometry_names_the_field(field, value):
    with pytest.raises(GeometryError, match=field):
        Geometry(**{field: value})


def test_geometry_loads_plain_and_ros_param_files(tmp_path):
    plain = tmp_path / 'g.yaml'
    plain.write_text('workspace_length: 0.24\nmount_x: [0.32, 0.0, -0.32]\n')
    assert load_geometry(plain).workspace_length == 0.24
    assert load_geometry(plain).mount_x == (0.32, 0.0, -0.32)
    ros = tmp_path / 'p.yaml'
    ros.write_text('sim_node:\n  ros__parameters:\n    geometry:\n      foot_radius: 0.025\n')
    assert load_geometry(ros).foot_radius == 0.025
    bad = tmp_path / 'bad.yaml'
    bad.write_text('wingspan: 3\n')
    with pytest.raises(GeometryError, match='wingspan'):
        load_geometry(bad)


def test_margin_of_a_square_and_its_shift_limit():
    square = [(-1, -1), (1, -1), (1, 1), (-1, 1), (0, 0)]
    assert len(convex_hull(square)) == 4
    assert stability_margin(square, (0, 0)) == pytest.approx(1.0)
    assert stability_margin(square, (2, 0)) == pytest.approx(-1.0)
    distance, start = shift_limit(square, (0, 0), (1, 0), 0.25)
    assert start == pytest.approx(1.0) and distance == pytest.approx(0.75)
    assert shift_limit(square, (0.9, 0), (1, 0), 0.25)[0] == -1.0
    assert stability_margin([(0, 0), (1, 0)], (0.5, 0)) == -math.inf


def test_stable_action_set_is_computed_from_geometry_and_margin():
    g = Geometry()
    actions = stable_actions(g)
    names = {action_names(a) for a in actions}
    # Every admitted action keeps three legs down with the required margin.
    for a in actions:
        assert len(swing_legs(a)) <= 3
        assert nominal_margin(g, a) >= g.stability_margin
    assert TRIPOD_A in actions and TRIPOD_B in actions
    # Lifting both front legs, both rear legs or two neighbours on one side tips the body.
    for forbidden in ('R1+L1', 'R3+L3', 'R1+R2', 'L2+L3'):
        assert forbidden not in names
    assert len(actions) == 17
    # A stricter margin admits fewer actions; a huge one admits none.
    assert len(stable_actions(g.with_values(stability_margin=0.2))) == 3  # R2, L2, R2+L2
    assert stable_actions(g.with_values(stability_margin=1.0)) == ()
