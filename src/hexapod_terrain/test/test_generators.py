"""Seeded generators: determinism, the start area, mines, passability and the spec parser."""

from __future__ import annotations

import argparse
import functools
import hashlib
import json

import numpy as np
import pytest

from hexapod_terrain.files import default_terrain_path, load_terrain, save_terrain
from hexapod_terrain.footholds import FOOT_Y, FOOTPRINT_HALF_EXTENT, MAX_FOOTHOLD_SPACING
from hexapod_terrain.footholds import track_reports
from hexapod_terrain.generators import FAMILIES, generate, GENERATORS
from hexapod_terrain.generators import GOAL_BAND, load_terrain_arg, mixed_course
from hexapod_terrain.generators import parse_spec, ROUTE_FAMILIES, START_CLEARANCE
from hexapod_terrain.generators import stepping_stones
from hexapod_terrain.generators.tracks import FootTracks
from hexapod_terrain.grid import CellClass, disc_mask, mark_disc, Mine, Pose2D, Terrain
from hexapod_terrain.tools.terrain_args import add_terrain_arguments, terrain_from_args

NAMES = [name for name in GENERATORS if name not in ROUTE_FAMILIES]
RANDOM_NAMES = [name for name in NAMES if name != 'flat']


@functools.lru_cache(maxsize=None)
def _generated(spec: str, seed: int) -> Terrain:
    """Return ``generate(spec, seed=seed)``, generated once per module (tests only read it)."""
    return generate(spec, seed=seed)


@pytest.fixture(scope='module')
def terrains() -> dict[str, Terrain]:
    """Return every generator's terrain at seed 3 (generated once per module)."""
    return {name: _generated(name, 3) for name in NAMES}


def _same(a: Terrain, b: Terrain) -> bool:
    return (np.array_equal(a.classes, b.classes) and np.array_equal(a.elevation, b.elevation)
            and a.mines == b.mines)


def test_the_generators_are_the_eight_names():
    assert NAMES == ['flat', 'rough', 'minefield', 'holes', 'stones', 'mixed', 'ditches',
                     'clusters']


@pytest.mark.parametrize('name', NAMES)
def test_same_seed_gives_the_same_terrain(terrains, name):
    assert _same(generate(name, seed=3), terrains[name])


# ditches and clusters differ by seed (0, 1, 2 against 3) in
# test_complex_families_are_walkable_and_seeded.
@pytest.mark.parametrize('name', [n for n in RANDOM_NAMES if n not in ('ditches', 'clusters')])
def test_different_seeds_give_different_terrains(terrains, name):
    assert not _same(_generated(name, 4), terrains[name])


@pytest.mark.parametrize('name', NAMES)
def test_terrain_has_name_start_goal_and_default_size(terrains, name):
    terrain = terrains[name]
    length = {'stones': 3.0, 'mixed': 7.2}.get(name, 5.0)
    assert terrain.size_m == pytest.approx((length, 1.2))
    assert terrain.resolution == 0.02
    assert terrain.name.startswith(f'{name}:') and 'seed=3' in terrain.name
    assert terrain.start == Pose2D(0.45, 0.61, 0.0)
    assert terrain.goal_x == pytest.approx(length - 0.45)
    assert terrain.metadata['generator'] == name
    assert terrain.metadata['params']['seed'] == 3


@pytest.mark.parametrize('name', NAMES)
def test_start_area_is_safe_and_flat(terrains, name):
    terrain = terrains[name]
    start = terrain.start_pose()
    half_x = FOOTPRINT_HALF_EXTENT[0] + START_CLEARANCE
    half_y = FOOTPRINT_HALF_EXTENT[1] + START_CLEARANCE
    cols = np.arange(terrain.cols)
    rows = np.arange(terrain.rows)
    # Every cell that overlaps the area, not only those whose centre lies in it.
    eps = 1e-9
    in_x = (cols * 0.02 + 0.02 > start.x - half_x + eps) & (cols * 0.02 < start.x + half_x - eps)
    in_y = (rows * 0.02 + 0.02 > start.y - half_y + eps) & (rows * 0.02 < start.y + half_y - eps)
    area = np.ix_(in_y, in_x)
    assert np.all(terrain.classes[area] == CellClass.SAFE)
    assert np.all(terrain.elevation[area] == 0.0)


@pytest.mark.parametrize('name', NAMES)
def test_generated_terrain_round_trips_through_files(tmp_path, terrains, name):
    terrain = terrains[name]
    loaded = load_terrain(save_terrain(terrain, tmp_path / f'{name}.yaml'))
    np.testing.assert_array_equal(loaded.classes, terrain.classes)
    span = float(terrain.elevation.max() - terrain.elevation.min())
    np.testing.assert_allclose(loaded.elevation, terrain.elevation, rtol=0,
                               atol=span / 65535 / 2 + 1e-7)
    assert loaded.mines == terrain.mines
    assert loaded.start == terrain.start and loaded.goal_x == terrain.goal_x
    assert loaded.name == terrain.name and loaded.metadata == terrain.metadata


@pytest.mark.parametrize('name', NAMES)
def test_both_foot_tracks_stay_passable(terrains, name):
    terrain = terrains[name]
    # The ditches cross each track with bands up to a leg workspace (0.20 m) wide by design,
    # beyond the generators' usual spacing limit; the mixed course ends with such a stretch.
    # The mixed course's blocked patch is there to be walked round on a route: without it
    # the straight tracks stay passable.
    limit = 0.20 if name == 'ditches' else MAX_FOOTHOLD_SPACING
    if name == 'mixed':
        terrain = _generated('mixed:block_length=0', 3)
        ditches = next(s for s in terrain.metadata['sections'] if s['name'] == 'ditches')
        for report in track_reports(terrain, goal_x=ditches['x'][0] - 0.4):
            assert report.longest_gap <= MAX_FOOTHOLD_SPACING + 1e-9, (name, report.offset)
        limit = 0.20
    for report in track_reports(terrain):
        assert report.longest_gap <= limit + 1e-9, (name, report.offset)


@pytest.mark.parametrize('name', ['minefield', 'mixed'])
def test_mines_are_recorded_marked_and_keep_off_start_and_goal(terrains, name):
    terrain = terrains[name]
    assert len(terrain.mines) > 0
    union = np.zeros(terrain.classes.shape, dtype=bool)
    start = terrain.start_pose()
    for mine in terrain.mines:
        disc = disc_mask(terrain, mine.x, mine.y, mine.radius)
        assert np.all(terrain.classes[disc] == CellClass.MINE)
        union |= disc
        assert mine.x - mine.radius > start.x + FOOTPRINT_HALF_EXTENT[0] + START_CLEARANCE
        assert abs(mine.x - terrain.goal_line_x()) > GOAL_BAND + mine.radius
    np.testing.assert_array_equal(union, terrain.classes == CellClass.MINE)


def test_minefield_density_sets_the_number_of_mines():
    few = generate('minefield:density=1.0', seed=1)
    many = generate('minefield:density=4.0', seed=1)
    assert len(many.mines) > 2 * len(few.mines)


def test_rough_is_all_safe_with_bounded_smooth_elevation(terrains):
    terrain = terrains['rough']
    assert np.all(terrain.classes == CellClass.SAFE)
    assert 0.02 < np.abs(terrain.elevation).max() <= 0.03 + 1e-6
    # Smooth: neighbouring cells differ by far less than the amplitude.
    assert np.abs(np.diff(terrain.elevation, axis=1)).max() < 0.01


def test_holes_are_sunk_and_rubble_is_raised(terrains):
    terrain = terrains['holes']
    holes = terrain.classes == CellClass.HOLE
    rubble = terrain.classes == CellClass.OBSTACLE
    assert holes.any() and rubble.any()
    assert terrain.elevation[holes].max() < 0
    assert terrain.elevation[rubble].min() > 0
    assert terrain.elevation[holes].min() >= -0.10 - 1e-6


def _runs_of_safe(row: np.ndarray, length: int) -> np.ndarray:
    """Return a mask of the cells that belong to a run of at least ``length`` safe cells."""
    member = np.zeros(row.shape, dtype=bool)
    start = None
    for i, safe in enumerate(list(row) + [False]):
        if safe and start is None:
            start = i
        elif not safe and start is not None:
            if i - start >= length:
                member[start:i] = True
            start = None
    return member


@pytest.mark.parametrize('seed', [0, 1, 2, 3])
def test_stepping_stones_leave_a_stone_in_every_tenth_of_a_metre_of_each_track(seed):
    terrain = stepping_stones(seed=seed)
    start = terrain.start_pose()
    field_start = start.x + FOOTPRINT_HALF_EXTENT[0] + START_CLEARANCE
    field_end = terrain.goal_line_x() + FOOTPRINT_HALF_EXTENT[0]
    window = 5  # 0.10 m
    for offset in (-FOOT_Y, FOOT_Y):
        row = terrain.cell_of(start.x, start.y + offset)[0]
        member = _runs_of_safe(terrain.classes[row] == CellClass.SAFE, 3)
        first, last = int(field_start / 0.02), int(field_end / 0.02)
        for col in range(first, last - window + 1):
            assert member[col:col + window].any(), (offset, col * 0.02)


def test_stepping_stones_are_mostly_holes_and_need_foot_sized_stones():
    terrain = stepping_stones(seed=1)
    field = terrain.classes[:, int(1.0 / 0.02):]
    assert 0.3 < (field == CellClass.HOLE).mean() < 0.8
    with pytest.raises(ValueError, match='stone_size'):
        stepping_stones(stone_size=0.06)
    stepping_stones(stone_size=0.06, passable=False)


def test_mixed_course_goes_from_basic_to_complex(terrains):
    terrain = terrains['mixed']
    sections = {s['name']: s['x'] for s in terrain.metadata['sections']}
    assert list(sections) == ['flat', 'rough', 'minefield', 'rubble_and_holes', 'ditches',
                              'finish']
    assert sections['flat'] == [0.0, 2.0] and sections['minefield'] == [2.8, 4.4]
    cols = (np.arange(terrain.cols) + 0.5) * 0.02
    flat = cols < 2.0
    assert np.all(terrain.classes[:, flat] == CellClass.SAFE)
    assert np.all(terrain.elevation[:, flat] == 0)
    assert all(2.8 <= mine.x <= 4.4 for mine in terrain.mines)
    rubble = (terrain.classes == CellClass.HOLE) | (terrain.classes == CellClass.OBSTACLE)
    assert rubble.any() and cols[rubble.any(axis=0)].min() >= 4.4


def test_mixed_course_ditch_stretch_is_inserted_at_the_old_goal_line():
    base = mixed_course(seed=3, ditch_stretch=0.0)
    course = _generated('mixed', 3)
    cut = int(round(base.goal_line_x() / 0.02))
    # Everything before the old goal line is kept cell for cell; the goal moves on.
    np.testing.assert_array_equal(course.classes[:, :cut], base.classes[:, :cut])
    np.testing.assert_array_equal(course.elevation[:, :cut], base.elevation[:, :cut])
    assert course.goal_line_x() == pytest.approx(base.goal_line_x() + 1.2)
    stretch = course.classes[:, cut:cut + 60]
    assert np.any(stretch == CellClass.HOLE)
    # Both sides are crossed by ditches, staggered: the left side's start elsewhere.
    mid = course.rows // 2
    right_cols = np.flatnonzero((stretch[:mid] == CellClass.HOLE).any(axis=0))
    left_cols = np.flatnonzero((stretch[mid:] == CellClass.HOLE).any(axis=0))
    assert right_cols.size and left_cols.size and right_cols[0] != left_cols[0]
    assert course.metadata['sections'][-2]['name'] == 'ditches'


@pytest.mark.parametrize('seed', range(3))
def test_complex_families_are_walkable_and_seeded(terrains, seed):
    from hexapod_terrain.footholds import longest_track_gap

    # The same seed giving the same terrain is test_same_seed_gives_the_same_terrain's (seed 3,
    # the module's fixture); here each seed is generated once and must differ from seed 3.
    found = {}
    for name in ('ditches', 'clusters'):
        found[name] = _generated(name, seed)
        assert not _same(found[name], terrains[name])
        assert longest_track_gap(found[name]) <= 0.20 + 1e-9  # the leg workspace length
    ditches = found['ditches']
    shift = ditches.metadata['shift']
    assert 0.08 <= shift <= 0.16 or 0.24 <= shift <= 0.32
    assert all(0.08 - 1e-9 <= s['x'][1] - s['x'][0] <= 0.10 + 1e-9
               for s in ditches.metadata['stripes'])


def terrain_digest(terrain: Terrain) -> str:
    """Return a short hash of everything a generator decides: cells, elevation, mines, metadata."""
    digest = hashlib.sha256()
    for part in (repr(terrain.classes.shape), terrain.classes.tobytes(),
                 terrain.elevation.tobytes(), repr(terrain.mines),
                 repr((terrain.start, terrain.goal_x, terrain.resolution, terrain.name)),
                 json.dumps(terrain.metadata, sort_keys=True, default=str)):
        digest.update(part if isinstance(part, bytes) else part.encode())
    return digest.hexdigest()[:16]


#: terrain_digest of generate(spec, seed=seed), printed by the generators as they were before
#: the passability check became windowed (commit 97a768a, the whole-map check after every
#: feature), with: ``for (spec, seed) in GENERATED: print((spec, seed),
#: terrain_digest(generate(spec, seed=seed)))`` run in this module's namespace.
GENERATED = {
    ('flat', 3): '581b712da690fed6',
    ('flat', 7): 'a4d460d4037b057d',
    ('rough', 3): '7e9ffc471480b18b',
    ('rough', 7): '47751c2d2f777ca9',
    ('minefield', 3): '0da9c8bfa33aca87',
    ('minefield', 7): '524b81135c6d1056',
    ('holes', 3): 'e00877381f55a106',
    ('holes', 7): 'f0f9fe8835f8d6b5',
    ('stones', 3): '2ff76b7a23a7087d',
    ('stones', 7): 'b4e8be243700aafd',
    ('mixed', 3): '12e16ad0186bee93',
    ('mixed', 7): 'c20ccb05517b8972',
    ('dense_minefield', 3): 'b51de3de556f05fc',
    ('dense_minefield', 7): 'dc9dfd4df83dafbb',
    ('mine_band', 3): '3ffd149847564ab1',
    ('mine_band', 7): 'a51f6dd5e94d200d',
    ('ditches', 3): '847c61b7f287feb8',
    ('ditches', 7): '5521086293495bd7',
    ('clusters', 3): '86955af472d32e0d',
    ('clusters', 7): 'ef815eb3d671bc1f',
    ('ditches', 0): 'c50b0408717219b9',
    ('ditches', 1): 'ca5be8585ab26a95',
    ('ditches', 2): 'f736dec132b65294',
    ('clusters', 0): '9679edf1faf8da81',
    ('clusters', 1): '24ed2bff39562c67',
    ('clusters', 2): '6892e775f3b302b5',
    ('rough', 4): 'be7645955d6966be',
    ('minefield', 4): '85b5564c3bd63aa0',
    ('holes', 4): '2f73b156dc963ff8',
    ('stones', 4): '54626f7ccce6ad53',
    ('mixed', 4): 'bd0e0c19777cd3ad',
    ('mixed:block_length=0', 3): '413b9b32b760a48a',
}


def test_the_generators_still_make_the_terrains_they_made_before():
    assert {spec.split(':')[0] for spec, _ in GENERATED} == set(FAMILIES)
    for (spec, seed), expected in GENERATED.items():
        assert terrain_digest(_generated(spec, seed)) == expected, (spec, seed)


def test_the_windowed_track_check_decides_as_the_whole_map_does():
    # Features added one by one near the tracks (mines, a hole, a raised patch, a mine
    # removed again); after each, the windowed decisions must be the whole map's.
    terrain = _generated('clusters', 3).with_overrides()
    tracks = FootTracks(terrain)
    rng = np.random.default_rng(5)
    start = terrain.start_pose()
    for step in range(24):
        x = float(rng.uniform(1.0, terrain.size_m[0]))
        y = start.y + float(rng.choice([-FOOT_Y, FOOT_Y]) + rng.uniform(-0.08, 0.08))
        radius = float(rng.uniform(0.01, 0.06))
        if step % 6 == 4:
            mark_disc(terrain, x, y, radius, CellClass.HOLE)
        elif step % 6 == 5:
            terrain.elevation[disc_mask(terrain, x, y, radius)] += np.float32(0.05)
        elif step % 8 == 7:
            terrain.mines = terrain.mines[1:]  # its cells stay MINE: only the disc goes
        else:
            terrain.mines = terrain.mines + (Mine(x, y, radius),)
            mark_disc(terrain, x, y, radius, CellClass.MINE)
        # The last time with the goal line moved: the tracks are sampled again.
        if step == 23:
            terrain.goal_x -= 0.5
        windowed = tracks.reports()
        whole = track_reports(terrain)
        assert len(windowed) == len(whole) == 2
        for ours, theirs in zip(windowed, whole):
            np.testing.assert_array_equal(ours.foothold_s, theirs.foothold_s)
            assert (ours.longest_gap, ours.gap_start) == (theirs.longest_gap, theirs.gap_start)
        # Some changes are kept, some dropped, as the generators do.
        if step % 3:
            tracks.keep()


def test_ditch_spec_ranges_are_checked():
    generate('ditches:near_shift=0.1:0.1,far_shift=0.1:0.1', seed=1)
    with pytest.raises(ValueError, match='near_shift'):
        generate('ditches:near_shift=0.2:0.1', seed=1)
    with pytest.raises(ValueError, match='width_max'):
        generate('ditches:width_max=0.5', seed=1)


def test_mixed_course_mines_get_denser_along_the_minefield():
    mines = [mine for seed in range(8) for mine in _generated('mixed', seed).mines]
    early = sum(mine.x < 3.6 for mine in mines)
    # Density rising linearly from 2 to 8 per m^2 puts 35 % of the mines in the first half.
    assert 0.2 < early / len(mines) < 0.45


def test_shipped_default_is_mixed_course_seed_7():
    shipped = load_terrain(default_terrain_path())
    fresh = _generated('mixed', 7)
    np.testing.assert_array_equal(shipped.classes, fresh.classes)
    np.testing.assert_allclose(shipped.elevation, fresh.elevation, atol=1e-5)
    assert shipped.mines == fresh.mines and shipped.name == fresh.name


# -- specs ------------------------------------------------------------------------------------
def test_spec_parameters_are_typed_and_named():
    assert parse_spec('minefield:seed=3,density=2.0,radius=0.04') == (
        'minefield', {'seed': 3, 'density': 2.0, 'radius': 0.04})
    assert parse_spec(' Flat : length = 3 ') == ('flat', {'length': 3.0})
    assert parse_spec('stones:passable=false') == ('stones', {'passable': False})
    terrain = generate('flat:length=3')
    assert terrain.size_m[0] == pytest.approx(3.0)
    assert terrain.name == 'flat:length=3.0,seed=7'
    # The name is itself a spec that regenerates the terrain.
    assert _same(generate(terrain.name), terrain)


def test_the_spec_seed_wins_over_the_keyword():
    assert _same(generate('minefield:seed=3', seed=9), generate('minefield', seed=3))
    assert _same(generate('minefield', seed=None), generate('minefield', seed=7))


@pytest.mark.parametrize('spec,problem', [
    ('forest', "unknown terrain generator 'forest'"),
    ('minefield:dens=2', "minefield: unknown parameter 'dens'; accepted: density"),
    ('minefield:density=lots', "minefield: density: expected a number, got 'lots'"),
    ('minefield:seed=1.5', "seed: expected an integer, got '1.5'"),
    ('minefield:density', "expected key=value, got 'density'"),
    ('minefield:density=1,density=2', "parameter 'density' given twice"),
    ('minefield:density=-1', 'minefield: density: expected a number >= 0'),
    ('stones:passable=perhaps', 'passable: expected true or false'),
    ('flat:width=0.5', 'width: the robot and its start clearance need'),
    ('flat:length=0', 'length: expected a number > 0'),
    ('holes:radius_min=0.2,radius_max=0.1', 'radius_max (0.1) must be >= radius_min (0.2)'),
    ('rough:amplitude=nan', 'amplitude: expected a finite number'),
])
def test_bad_specs_raise_a_clear_value_error(spec, problem):
    with pytest.raises(ValueError) as caught:
        generate(spec)
    assert problem in str(caught.value)


def test_load_terrain_arg_takes_files_specs_and_overrides(tmp_path):
    path = save_terrain(generate('flat:length=2'), tmp_path / 'f.yaml')
    from_file = load_terrain_arg(str(path), seed=99)
    assert from_file.size_m[0] == pytest.approx(2.0)
    moved = load_terrain_arg('flat:length=2', start=Pose2D(0.5, 0.5, 0.1), goal_x=1.5)
    assert moved.start == Pose2D(0.5, 0.5, 0.1) and moved.goal_x == 1.5
    assert load_terrain_arg('').name == load_terrain(default_terrain_path()).name
    with pytest.raises(ValueError, match='no such terrain file'):
        load_terrain_arg(str(tmp_path / 'missing.yaml'))


def test_terrain_arguments_parse_into_a_terrain():
    parser = add_terrain_arguments(argparse.ArgumentParser())
    args = parser.parse_args(['--terrain', 'minefield:density=2', '--seed', '5',
                              '--start', '0.5,0.6', '--goal-x', '3.0'])
    terrain = terrain_from_args(args, parser=parser)
    assert terrain.name == 'minefield:density=2.0,seed=5'
    assert terrain.start == Pose2D(0.5, 0.6, 0.0) and terrain.goal_x == 3.0
    default = terrain_from_args(parser.parse_args([]))
    assert default.name == 'mixed:seed=7'


def test_bad_terrain_arguments_exit_with_status_2(capsys):
    parser = add_terrain_arguments(argparse.ArgumentParser(prog='tool'))
    with pytest.raises(SystemExit) as caught:
        terrain_from_args(parser.parse_args(['--terrain', 'lava']), parser=parser)
    assert caught.value.code == 2
    assert "unknown terrain generator 'lava'" in capsys.readouterr().err
    with pytest.raises(SystemExit):
        parser.parse_args(['--start', 'here'])
    assert '--start' in capsys.readouterr().err
    with pytest.raises(ValueError):
        terrain_from_args(parser.parse_args(['--terrain', 'lava']))


def test_the_old_import_paths_still_work():
    from hexapod_terrain import generators
    from hexapod_terrain.tools import terrain_args
    assert generators.terrain_from_args is terrain_args.terrain_from_args
    assert generators.add_terrain_arguments is terrain_args.add_terrain_arguments
    assert generators.pose_argument is terrain_args.pose_argument
    with pytest.raises(AttributeError, match='no attribute'):
        generators.no_such_name  # noqa: B018 (the lookup itself is the test)


def test_the_registry_keeps_the_families_in_their_order():
    assert list(GENERATORS) == ['flat', 'rough', 'minefield', 'holes', 'stones', 'mixed',
                                'dense_minefield', 'mine_band', 'ditches', 'clusters']
