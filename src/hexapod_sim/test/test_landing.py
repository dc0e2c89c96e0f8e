"""The landing check: a measured foot inside the safety margin is never accepted."""

from __future__ import annotations

import json
import math

from hypothesis import given, settings, strategies as st
import numpy as np
import pytest

from hexapod_learner.tools.audit_sweep import MetricCheck
from hexapod_msgs_py.legs import LEG_NAMES
from hexapod_planner.actions import TRIPOD_A
from hexapod_planner.geometry import Geometry
from hexapod_planner.model import WalkingModel
from hexapod_sim.bringup.summary import footholds_text
from hexapod_sim.bringup.walk_log import StepLog
from hexapod_sim.execution.backends import KinematicBackend
from hexapod_sim.execution.landing import (check_landing, landing_figures, landing_stop,
                                           turn_landing_extras)
from hexapod_sim.execution.walk import decision_from_transition, run_walk
from hexapod_terrain.clearance import Clearance
from hexapod_terrain.grid import Mine
from sim_terrains import flat_terrain

MARGIN = Geometry().safety_margin


class SlippingBackend(KinematicBackend):
    """The kinematic backend, but one leg's foot lands ``slip`` (x, y) off its target once."""

    slip_leg = 0
    slip = (0.0, 0.0)

    def check_landing(self, targets, sensing=None):
        if self.slip is not None:
            self._feet[self.slip_leg, :2] += self.slip
            self.slip = None
        return super().check_landing(targets, sensing)


def mine_beside_r1(gap: float) -> tuple[WalkingModel, tuple[float, float, float]]:
    """Return a model whose R1 tripod target keeps ``gap`` from a known mine disc (+x side).

    The disc is a known mine whose cells are left SAFE: only the metric test sees it.
    """
    flat = WalkingModel(flat_terrain())
    x, y, _ = decision_from_transition(flat, flat.step(flat.initial_state(), TRIPOD_A),
                                       step=0).targets[0]
    terrain = flat_terrain()
    radius = 0.01
    terrain.mines = (Mine(x + Geometry().foot_radius + gap + radius, y, radius),)
    return WalkingModel(terrain), terrain.mines[0]


def test_a_foot_that_lands_1_mm_inside_the_margin_stops_the_walk():
    # The issue's case in miniature: a target just outside the margin (0.0205 m) and a
    # landing error of 1 mm towards the mine put the measured foot at 0.0195 m.
    model, _ = mine_beside_r1(MARGIN + 0.0005)
    backend = SlippingBackend(model)
    backend.slip = (0.001, 0.0)
    first = run_walk(backend, steps=1, reset=False).outcomes[0]
    assert first.executed
    assert first.extras['landing_inside'] == '1'
    assert float(first.extras['landing_gap']) == pytest.approx(MARGIN - 0.0005, abs=1e-6)
    assert first.extras['landing_problem'].startswith('R1 landed foot')
    assert 'below the 0.020 m safety margin' in first.extras['landing_problem']
    assert landing_stop(first.extras).startswith('R1 landed foot')
    # The next step would lift R1 again (tripod A): refused, the walk stops.
    state = backend.model_state()
    decision = decision_from_transition(model, model.step(state, TRIPOD_A), step=1)
    refused = backend.execute(decision)
    assert not refused.executed and refused.refused_by == 'landing'
    assert 'R1 landed foot' in refused.reason


def test_a_foot_that_lands_outside_the_margin_goes_on():
    model, _ = mine_beside_r1(MARGIN + 0.0005)
    backend = SlippingBackend(model)
    backend.slip = (-0.001, 0.0)  # away from the mine
    log = run_walk(backend, steps=2, reset=False)
    assert [o.executed for o in log.outcomes] == [True, True]
    for outcome in log.outcomes:
        assert outcome.extras['landing_inside'] == '0' and not landing_stop(outcome.extras)
    assert float(log.outcomes[0].extras['landing_gap']) >= MARGIN


def test_the_placement_tolerance_keeps_targets_that_far_from_the_margin():
    model, _ = mine_beside_r1(MARGIN + 0.0005)
    tolerant = WalkingModel(model.terrain, Geometry(placement_tolerance=0.001))
    assert model.footholds.clearance.planning_margin == MARGIN
    assert tolerant.footholds.clearance.planning_margin == pytest.approx(MARGIN + 0.001)
    decision = decision_from_transition(model, model.step(model.initial_state(), TRIPOD_A),
                                        step=0)
    x, y, _ = decision.targets[0]
    assert model.footholds.is_foothold(x, y)
    assert not tolerant.footholds.is_foothold(x, y)
    assert 'placement tolerance' in tolerant.footholds.why_not(x, y)
    # A measured foot there still keeps the margin itself.
    assert tolerant.footholds.clearance.landed_ok(np.array([x]), np.array([y]))[0]
    verdict = KinematicBackend(tolerant).check(decision)
    assert not verdict.ok and verdict.check == 'foothold'


def test_a_broken_measurement_is_never_accepted():
    clearance = Clearance(flat_terrain(), foot_radius=0.02, safety_margin=MARGIN)
    feet = np.array([[1.0, 0.6, 0.0]] * 6)
    feet[3] = (math.nan, 0.6, 0.0)
    report = check_landing(clearance, feet)
    assert report.inside == (3,) and report.problem.startswith(f'{LEG_NAMES[3]} landed foot')


@settings(max_examples=60, deadline=None)
@given(st.lists(st.tuples(st.floats(0.3, 2.7), st.floats(0.15, 1.05)), min_size=6, max_size=6),
       st.lists(st.tuples(st.floats(0.1, 2.9), st.floats(0.05, 1.15), st.floats(0.005, 0.06)),
                min_size=1, max_size=6),
       st.floats(0.0, 0.01))
def test_a_landed_foot_is_never_accepted_inside_the_margin(feet, mines, tolerance):
    terrain = flat_terrain()
    terrain.mines = tuple(Mine(*mine) for mine in mines)
    clearance = Clearance(terrain, foot_radius=0.02, safety_margin=MARGIN,
                          placement_tolerance=tolerance)
    points = np.array([(x, y, 0.0) for x, y in feet])
    report = check_landing(clearance, points)
    independent = MetricCheck(terrain, Geometry())
    for leg, (x, y) in enumerate(feet):
        accepted = leg not in report.inside
        if accepted:
            assert independent.gap(x, y) >= MARGIN - 1e-9
        if independent.gap(x, y) < MARGIN - 1e-9:
            assert not accepted


def test_the_step_log_and_the_summary_report_measured_feet_inside_the_margin():
    from hexapod_msgs_py.domain import GaitDecision, LegState, StepOutcome

    log = StepLog()
    feet = ((0.0, 0.0, 0.0),) * 6
    for step, (gap, inside) in enumerate([('0.025000', '0'), ('0.019360', '1')]):
        log.add_state(LegState(step=step, stamp_ns=step, p=(0,) * 6, r=(0,) * 6, feet=feet,
                               body=(0.1 * step, 0.0, 0.0)))
        log.add_decision(GaitDecision(step=step, stamp_ns=step, lift=(True, False) * 3,
                                      targets=feet, body_advance=0.05, method='heuristic'))
        log.add_outcome(StepOutcome(step=step, stamp_ns=step, executed=True, reason='',
                                    body_advance=0.05, predicted_advance=0.05, margin=0.05,
                                    feet=feet, extras={'landing_gap': gap,
                                                       'landing_inside': inside}))
    summary = log.summary.as_dict()
    assert summary['landing_inside'] == 1
    assert summary['min_landing_gap'] == pytest.approx(0.01936)
    assert log.records[1]['landing'] == {'gap': pytest.approx(0.01936), 'inside': 1,
                                         'replaced': []}
    text = footholds_text(summary)
    assert '0 forbidden footholds' not in text and '1 measured feet INSIDE' in text
    summary['landing_inside'] = 0
    assert footholds_text(summary).startswith('0 forbidden footholds')
    summary['landing_unmeasured'] = 2  # steps without landing figures prove nothing
    assert '0 forbidden footholds' not in footholds_text(summary)


def test_unreadable_landing_figures_never_count_as_none_inside():
    assert landing_figures({'landing_gap': 'x', 'landing_inside': 'many'}) == (None, 1)
    assert landing_figures({'landing_gap': '0.03', 'landing_inside': '0',
                            'turn_landing_gap': '0.021', 'turn_landing_inside': '2'}) == (
        0.021, 2)


def test_every_turn_step_s_feet_go_into_the_extras():
    from hexapod_planner.turning import plan_turn

    terrain = flat_terrain(cols=150, rows=150)
    model = WalkingModel(terrain)
    backend = KinematicBackend(model)
    steps = plan_turn(terrain, model.geometry, backend.body_pose, backend.feet, math.pi / 4)
    outcomes = [backend.execute_turn_step(step) for step in steps]
    extras = turn_landing_extras([(1, steps, outcomes)])
    feet = json.loads(extras['turn_feet'])
    assert len(feet) == len(steps) and all(entry['executed'] for entry in feet)
    assert feet[-1]['feet'][LEG_NAMES[0]] == pytest.approx(list(outcomes[-1].feet[0]), abs=1e-6)
    assert extras['turn_landing_inside'] == '0' and float(extras['turn_landing_gap']) > MARGIN
    assert all(o.extras['landing_inside'] == '0' for o in outcomes)


def _walk_at_the_planning_margin(tolerance: float, steps: int) -> tuple[list, MetricCheck]:
    """Walk issue 17's PyBullet case in miniature: every target at the bare planning margin.

    On a small flat field, a known mine disc (cells left SAFE: only the metric checks see it)
    stands beside every target of the first ``steps`` greedy steps, on its outer side, with
    a gap of the planning margin plus 0.1 mm: the plan stays the flat field's, and how far
    physics lands a foot off its target decides whether it keeps the margin.  The route of
    dense_minefield seed 5 (this test's walk before) met that case first after 17 steps.
    """
    from hexapod_sim.execution.backends import PyBulletBackend

    geometry = Geometry(placement_tolerance=tolerance)
    terrain = flat_terrain()
    plan = run_walk(KinematicBackend(WalkingModel(terrain, geometry)), steps=steps)
    offset = geometry.foot_radius + MARGIN + tolerance + 0.0001
    radius, middle = 0.01, terrain.start.y
    terrain.mines = tuple(
        Mine(x, y + math.copysign(offset + radius, y - middle), radius)
        for decision in plan.decisions
        for (x, y, _), lifted in zip(decision.targets, decision.lift) if lifted)
    model = WalkingModel(terrain, geometry)
    check = MetricCheck(terrain, geometry)
    # The mines only take candidates away: the same targets, each at the planning margin.
    again = run_walk(KinematicBackend(model), steps=steps)
    assert [d.targets for d in again.decisions] == [d.targets for d in plan.decisions]
    for decision in again.decisions:
        for (x, y, _), lifted in zip(decision.targets, decision.lift):
            if lifted:
                assert check.gap(x, y) == pytest.approx(MARGIN + tolerance + 0.0001, abs=1e-6)
    with PyBulletBackend(model, texture=False) as backend:
        outcomes = run_walk(backend, steps=steps, reset=False).outcomes
    return outcomes, check


@pytest.mark.slow
def test_issue_17_pybullet_feet_inside_the_margin_never_go_on_unnoticed():
    # Targets planned at the bare margin (no tolerance): physics lands feet up to 1 mm off.
    # Every measured foot keeps the margin, or the step says so and nothing more is done.
    outcomes, check = _walk_at_the_planning_margin(0.0, 6)
    executed = [o for o in outcomes if o.executed]
    assert executed
    gaps = [min(check.gap(x, y) for x, y, _ in o.feet) for o in executed]
    assert min(gaps) < MARGIN + 0.001, 'the field must land feet within 1 mm of the margin'
    for index, (outcome, gap) in enumerate(zip(executed, gaps)):
        if gap < MARGIN - 1e-9:
            assert int(outcome.extras['landing_inside']) >= 1
            assert outcome.extras['landing_problem']
            assert index == len(executed) - 1, 'the walk went on after a foot inside the margin'
            assert not outcomes[-1].executed or outcomes[-1] is outcome
        else:
            assert outcome.extras['landing_inside'] == '0'


@pytest.mark.slow
def test_issue_17_pybullet_feet_keep_the_margin_with_the_placement_tolerance():
    outcomes, check = _walk_at_the_planning_margin(0.0045, 6)
    assert len(outcomes) == 6 and all(o.executed for o in outcomes)
    for outcome in outcomes:
        assert min(check.gap(x, y) for x, y, _ in outcome.feet) >= MARGIN
        assert outcome.extras['landing_inside'] == '0'


def test_each_backends_tolerance_is_the_rule_on_its_measured_landing_error():
    from pathlib import Path

    from hexapod_sim.benchmarks.landing_error import tolerance_from
    from hexapod_sim.execution.landing import backend_placement_tolerance

    figures = Path(__file__).resolve().parents[3] / 'docs' / 'figures' / 'landing_error.json'
    summary = json.loads(figures.read_text())['summary']
    assert summary['walked_with_tolerance_m'] == 0.0  # measured at the bare margin
    for backend in ('kinematic', 'pybullet'):
        kinds = summary['backends'][backend]['kinds'].values()
        worst = max(kind['max_m'] for kind in kinds if kind['feet'])
        expected = 0.0 if worst == 0.0 else tolerance_from(worst)
        assert backend_placement_tolerance(backend) == pytest.approx(expected), backend
    with pytest.raises(ValueError, match='backend'):
        backend_placement_tolerance('wheels')
