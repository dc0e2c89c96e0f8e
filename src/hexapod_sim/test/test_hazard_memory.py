"""The sim's hazard memory: within one walk a hazard once seen is never forgotten."""

from __future__ import annotations

from hypothesis import given, settings, strategies as st
import numpy as np

from hexapod_planner.geometry import Geometry
from hexapod_planner.model import WalkingModel
from hexapod_sim.execution.hazard_memory import hazard_mask, HazardMemory
from hexapod_sim.execution.interlock import SafetyInterlock
from hexapod_sim.execution.walk import decision_from_transition
from hexapod_terrain.clearance import Clearance
from hexapod_terrain.grid import CellClass, Mine
from sim_terrains import flat_terrain, mined_terrain

MARGIN = Geometry().safety_margin
RADIUS = Geometry().foot_radius


def _memory() -> HazardMemory:
    return HazardMemory(foot_radius=RADIUS, safety_margin=MARGIN)


def test_a_free_map_after_a_mined_one_keeps_the_mine_until_a_restart():
    mined = mined_terrain([(1.0, 0.6, 0.04)])
    memory = _memory()
    memory.remember(mined)
    memory.remember(flat_terrain())  # a map that says the mine is gone
    assert memory.why_not(1.0, 0.6) and 'seen earlier in this walk' in memory.why_not(1.0, 0.6)
    assert memory.why_not(1.0, 0.6 + 0.04 + RADIUS + MARGIN / 2)
    # Clear of the mine's cells (squares of 0.02 m around the disc) by more than the margin.
    assert not memory.why_not(1.0, 0.6 + 0.04 + 0.04 + RADIUS + MARGIN * 1.5)
    memory.restart()
    memory.remember(flat_terrain())
    assert memory.cells == 0 and not memory.why_not(1.0, 0.6)


def test_unknown_cells_are_not_remembered_and_may_become_known():
    unknown = flat_terrain()
    unknown.classes[20:40, 60:80] = CellClass.UNKNOWN
    memory = _memory()
    memory.remember(unknown)
    assert memory.cells == 0
    x, y = unknown.cell_center(30, 70)
    assert not memory.why_not(float(x), float(y))


def test_the_interlock_refuses_a_landing_on_a_remembered_mine_that_the_map_lost():
    free = flat_terrain()
    model = WalkingModel(free, Geometry())
    state = model.initial_state()
    moves = [t for t in model.evaluate_all(state) if t.moved]
    interlock = SafetyInterlock(model)
    feet = np.array(model.feet_points(state))
    pose = model.body_pose(state)
    body_xy = np.array([pose.x, pose.y])
    transition = moves[0]
    decision = decision_from_transition(model, transition, step=0)
    leg = int(np.flatnonzero(decision.lift)[0])
    tx, ty, _ = decision.targets[leg]
    assert interlock.check(decision, feet=feet, body_xy=body_xy, yaw=0.0).ok
    memory = _memory()
    memory.remember(mined_terrain([(tx, ty, 0.03)]))
    interlock.hazards = memory
    verdict = interlock.check(decision, feet=feet, body_xy=body_xy, yaw=0.0)
    assert not verdict.ok and verdict.check == 'foothold' and 'seen earlier' in verdict.reason
    assert interlock.for_model(model).hazards is memory


@settings(max_examples=40, deadline=None)
@given(mines=st.lists(st.tuples(st.floats(0.2, 2.8), st.floats(0.1, 1.1), st.floats(0.01, 0.06)),
                      min_size=1, max_size=4),
       later=st.lists(st.tuples(st.floats(0.2, 2.8), st.floats(0.1, 1.1), st.floats(0.01, 0.06)),
                      max_size=3),
       points=st.lists(st.tuples(st.floats(0.0, 3.0), st.floats(0.0, 1.2)), min_size=1,
                       max_size=20))
def test_no_point_the_memory_allows_lies_within_the_margin_of_any_hazard_seen(mines, later,
                                                                              points):
    seen = [mined_terrain(mines), flat_terrain(), mined_terrain(later)]
    memory = _memory()
    for terrain in seen:
        memory.remember(terrain)
    checks = [Clearance(t, foot_radius=RADIUS, safety_margin=MARGIN, edge=False)
              for t in seen if hazard_mask(t).any() or t.mines]
    for x, y in points:
        if not memory.why_not(x, y):
            for check in checks:
                assert check.gap(x, y).item() >= MARGIN - 1e-12


# -- a sensed walk: the sim keeps its own detector's evidence whatever maps say -------------

def _sensing_memory(swept_to: float = 1.5) -> HazardMemory:
    grid = flat_terrain()
    memory = _memory()
    memory.restart_sensing(grid)
    rows, cols = np.mgrid[0:grid.rows, 0:grid.cols]
    memory.remember_sweep((cols + 0.5) * grid.resolution <= swept_to, [])
    return memory


def test_a_sensed_walk_never_lands_on_ground_its_detector_did_not_sweep():
    memory = _sensing_memory(swept_to=1.5)
    assert not memory.why_not(1.2, 0.6)
    assert 'never swept' in memory.why_not(1.8, 0.6)
    # A pad that only overlaps the unswept edge by its radius is refused too.
    assert 'never swept' in memory.why_not(1.5 - RADIUS / 2, 0.6)
    memory.remember(flat_terrain())  # a received map that calls everything safe
    assert memory.why_not(1.8, 0.6)
    memory.restart()  # the walk restarts from the start pose: the evidence of the epoch stays
    assert memory.why_not(1.8, 0.6)
    memory.restart_sensing(flat_terrain())  # a new walk epoch: nothing swept yet
    assert memory.why_not(1.2, 0.6)


def test_no_received_map_makes_the_interlock_land_near_its_own_detection():
    memory = _sensing_memory()
    memory.remember_sweep(np.zeros((60, 150), bool), [Mine(1.0, 0.6, 0.02)])
    for terrain in (flat_terrain(), mined_terrain([(0.5, 0.3, 0.02)])):
        memory.remember(terrain)  # maps without the detection
        memory.restart()
    assert 'seen earlier' in memory.why_not(1.0 + 0.02 + RADIUS + MARGIN / 2, 0.6)
    assert not memory.why_not(1.0 + 0.02 + RADIUS + MARGIN * 1.5, 0.6)


@settings(max_examples=40, deadline=None)
@given(reports=st.lists(st.tuples(st.floats(0.2, 1.4), st.floats(0.1, 1.1),
                                  st.floats(0.0, 0.05)), max_size=4),
       points=st.lists(st.tuples(st.floats(0.0, 3.0), st.floats(0.0, 1.2)), min_size=1,
                       max_size=20))
def test_no_point_a_sensed_memory_allows_is_unswept_or_near_its_own_report(reports, points):
    memory = _sensing_memory(swept_to=1.5)
    memory.remember_sweep(np.zeros((60, 150), bool), [Mine(*r) for r in reports])
    memory.remember(flat_terrain())
    for x, y in points:
        if memory.why_not(x, y):
            continue
        assert x + RADIUS <= 1.5 + 1e-9  # the pad lies on swept cells (squares up to 1.5 m)
        for mx, my, radius in reports:
            assert np.hypot(x - mx, y - my) - radius - RADIUS >= MARGIN - 1e-9
