"""The walking model's parameters are shared: a run-time change on one node is refused."""

from __future__ import annotations

from hexapod_planner.model_params import model_geometry, MODEL_PARAMS, shared_change_refusal

DEFAULTS = {p.name: p.default for p in MODEL_PARAMS}


def test_a_changed_discretisation_is_refused_with_the_reason_and_an_equal_value_is_no_change():
    reason = shared_change_refusal(DEFAULTS, {'p_levels': 7})
    assert reason.startswith('p_levels: the walking model must be the same in planner_node')
    assert 'shared parameter file' in reason
    assert shared_change_refusal(DEFAULTS, {'p_levels': DEFAULTS['p_levels']}) == ''
    assert shared_change_refusal(DEFAULTS, {'method': 'tmap'}) == ''
    both = shared_change_refusal(DEFAULTS, {'r_levels': 9, 'geometry_file': '/g.yaml'})
    assert both.startswith('geometry_file, r_levels:')


def test_the_placement_tolerance_is_shared_and_replaces_the_geometry_files():
    assert model_geometry(DEFAULTS).placement_tolerance == 0.0  # negative: the file's (0)
    assert model_geometry({**DEFAULTS, 'placement_tolerance': 0.004}).placement_tolerance == 0.004
    reason = shared_change_refusal(DEFAULTS, {'placement_tolerance': 0.004})
    assert reason.startswith('placement_tolerance: the walking model must be the same')
