"""Monotonic map safety: within a walk epoch a map may add forbidden cells, never clear one."""

from __future__ import annotations

from hypothesis import given, settings, strategies as st
import numpy as np

from hexapod_terrain.grid import CellClass, Mine, Pose2D, Terrain
from hexapod_terrain.map_guard import MapGuard
from hexapod_terrain.messages import terrain_to_msgs, TerrainAssembler

ROWS, COLS = 8, 12


def _terrain(classes: np.ndarray, *, mines=(), start=None) -> Terrain:
    return Terrain(0.05, Pose2D(0.0, 0.0, 0.0), classes, np.zeros(classes.shape, np.float32),
                   mines=tuple(mines), start=start, name='guarded')


def _with_mine_cells(*cells: tuple[int, int]) -> Terrain:
    classes = np.zeros((ROWS, COLS), np.uint8)
    for cell in cells:
        classes[cell] = CellClass.MINE
    return _terrain(classes)


def test_a_map_that_clears_a_mine_is_refused_within_a_walk_and_adopted_after_a_reset():
    guard = MapGuard()
    mined = _with_mine_cells((3, 4), (3, 5))
    assert guard.admit(mined, 100).new_walk
    forged = _with_mine_cells()
    verdict = guard.admit(forged, 100)
    assert verdict.refused and 'make 2 forbidden cell(s) safe' in verdict.refused
    assert 'row 3 col 4' in verdict.refused and not verdict.new_walk
    assert verdict.terrain is mined and guard.terrain is mined
    more = _with_mine_cells((3, 4), (3, 5), (6, 1))
    verdict = guard.admit(more, 100)
    assert not verdict.refused and verdict.changed
    assert guard.terrain.forbidden()[6, 1]
    # A replay of an older epoch is refused; an explicit reset (newer epoch) may clear cells.
    assert 'older' in guard.admit(forged, 50).refused
    verdict = guard.admit(forged, 200)
    assert verdict.new_walk and not verdict.refused and guard.terrain is forged


def test_a_map_equal_in_content_is_no_change_and_a_moved_start_or_grid_is_refused():
    guard = MapGuard()
    guard.admit(_with_mine_cells((1, 1)), 10)
    assert not guard.admit(_with_mine_cells((1, 1)), 10).changed
    moved = _terrain(_with_mine_cells((1, 1)).classes, start=Pose2D(0.2, 0.2, 0.0))
    assert 'start pose' in guard.admit(moved, 10).refused
    wider = _terrain(np.zeros((ROWS, COLS + 1), np.uint8))
    assert 'changes its grid' in guard.admit(wider, 10).refused


def test_the_interlock_guard_keeps_the_union_of_everything_it_has_seen_forbidden():
    guard = MapGuard(union=True)
    guard.admit(_with_mine_cells((2, 2)), 10)
    verdict = guard.admit(_with_mine_cells((5, 5)), 10)  # clears (2, 2), adds (5, 5)
    assert verdict.refused and 'kept' in verdict.refused and verdict.changed
    assert guard.terrain.forbidden()[2, 2] and guard.terrain.forbidden()[5, 5]


@settings(max_examples=60, deadline=None)
@given(st.lists(st.lists(st.tuples(st.integers(0, ROWS - 1), st.integers(0, COLS - 1)),
                         max_size=6), min_size=1, max_size=6),
       st.booleans())
def test_within_one_epoch_no_forbidden_cell_ever_becomes_safe(maps, union):
    guard = MapGuard(union=union)
    seen = np.zeros((ROWS, COLS), bool)
    first = True
    for cells in maps:
        terrain = _with_mine_cells(*cells)
        guard.admit(terrain, 7)
        if first:
            seen |= terrain.forbidden()
            first = False
        adopted = guard.terrain.forbidden()
        # Plain set logic, independent of the guard: what was forbidden stays forbidden.
        assert not np.any(seen & ~adopted)
        if union:
            seen |= terrain.forbidden()
            assert not np.any(seen & ~adopted)
        seen |= adopted


def test_the_assembler_refuses_a_forged_all_free_map_under_a_newer_stamp():
    assembler = TerrainAssembler()
    mined = _with_mine_cells((3, 4))
    mined.mines = (Mine(*mined.cell_center(3, 4), 0.01),)
    for kind, msg in zip(('grid', 'elevation', 'markers'), terrain_to_msgs(mined, stamp_ns=1_000)):
        terrain = assembler.add(kind, msg)
    assert terrain is not None and assembler.new_walk and assembler.epoch_ns == 1_000
    forged = terrain_to_msgs(_with_mine_cells(), stamp_ns=5_000, epoch_ns=1_000)
    results = [assembler.add(kind, msg) for kind, msg in zip(('grid', 'elevation', 'markers'),
                                                             forged)]
    assert results[-1] is None and 'forbidden cell(s) safe' in assembler.refusal
    assert assembler.terrain.forbidden()[3, 4] and assembler.stamp_ns == 5_000
    reset = terrain_to_msgs(_with_mine_cells(), stamp_ns=6_000, epoch_ns=6_000)
    results = [assembler.add(kind, msg) for kind, msg in zip(('grid', 'elevation', 'markers'),
                                                             reset)]
    assert results[-1] is not None and assembler.new_walk and not assembler.refusal
    assert not assembler.terrain.forbidden().any()


# -- a sensed walk: unknown ground may become known, a known hazard never becomes safe ------

def _sensed(unknown=(), mines=()) -> Terrain:
    classes = np.zeros((ROWS, COLS), np.uint8)
    for cell in unknown:
        classes[cell] = CellClass.UNKNOWN
    for cell in mines:
        classes[cell] = CellClass.MINE
    return _terrain(classes)


def test_a_sensed_map_may_free_unknown_ground_but_not_a_known_mine_cell():
    everything_unknown = [(r, c) for r in range(ROWS) for c in range(COLS)]
    for union in (False, True):
        guard = MapGuard(union=union, sensed=True)
        assert guard.admit(_sensed(unknown=everything_unknown), 10).new_walk
        swept = _sensed(unknown=everything_unknown[COLS:], mines=[(0, 3)])
        verdict = guard.admit(swept, 10)
        assert not verdict.refused and verdict.changed
        assert not guard.terrain.forbidden()[0, 0]
        assert guard.terrain.classes[0, 3] == CellClass.MINE
        # A forged map of the same epoch that frees the known mine cell is refused ...
        forged = _sensed()
        verdict = guard.admit(forged, 10)
        assert 'known hazard cell(s) not a hazard' in verdict.refused
        assert 'row 0 col 3' in verdict.refused
        assert guard.terrain.classes[0, 3] == CellClass.MINE
        # ... as is one that only turns it back into unknown ground.
        assert guard.admit(_sensed(unknown=[(0, 3)]), 10).refused
        assert guard.terrain.classes[0, 3] == CellClass.MINE
    # The known-map rule is unchanged: an unknown cell stays forbidden.
    guard = MapGuard()
    guard.admit(_sensed(unknown=[(1, 1)]), 10)
    assert 'forbidden cell(s) safe' in guard.admit(_sensed(), 10).refused


@settings(max_examples=60, deadline=None)
@given(st.lists(st.lists(st.tuples(st.integers(0, ROWS - 1), st.integers(0, COLS - 1),
                                   st.sampled_from([CellClass.UNKNOWN, CellClass.MINE,
                                                    CellClass.HOLE])),
                         max_size=8), min_size=1, max_size=6),
       st.booleans())
def test_in_a_sensed_walk_no_known_hazard_ever_stops_being_one(maps, union):
    guard = MapGuard(union=union, sensed=True)
    hazards = np.zeros((ROWS, COLS), bool)
    for cells in maps:
        classes = np.zeros((ROWS, COLS), np.uint8)
        for row, col, cls in cells:
            classes[row, col] = cls
        guard.admit(_terrain(classes), 7)
        adopted = np.isin(guard.terrain.classes, [CellClass.MINE, CellClass.HOLE,
                                                  CellClass.OBSTACLE])
        assert not np.any(hazards & ~adopted)
        hazards |= adopted
