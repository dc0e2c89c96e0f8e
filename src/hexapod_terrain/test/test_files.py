"""map_server files: hand-drawn maps, round trips and every bad input."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
from PIL import Image
import pytest

from hexapod_terrain.files import default_terrain_path, load_terrain, save_terrain
from hexapod_terrain.files import terrain_files
from hexapod_terrain.grid import CellClass, Mine, Pose2D, Terrain, TerrainError

S, M, H, O, U = (int(c) for c in CellClass)


def test_hand_drawn_map_loads_with_expected_classes_and_orientation(map_writer, tmp_path,
                                                                    hand_pixels):
    path = map_writer(tmp_path, hand_pixels)
    terrain = load_terrain(path)
    assert terrain.classes.shape == (3, 4)
    # Image row 0 is the top of the map: the highest grid row.
    assert terrain.classes[2, 0] == O
    assert terrain.classes[0, 3] == U
    assert terrain.classes[1, 2] == O
    assert (terrain.classes == S).sum() == 9
    assert terrain.resolution == 0.05
    assert terrain.origin == Pose2D(1.0, 2.0, 0.0)
    assert terrain.class_at(1.0 + 0.025, 2.0 + 0.125) == CellClass.OBSTACLE
    assert terrain.name == 'hand'
    assert np.all(terrain.elevation == 0)
    assert terrain.start is None and terrain.goal_x is None


def test_forbidden_pixels_inside_a_listed_mine_are_mines(map_writer, tmp_path, hand_pixels):
    # Cell (row 1, col 2) has its centre at (1.125, 2.075).
    path = map_writer(tmp_path, hand_pixels, mines='[[1.125, 2.075, 0.01]]',
                      start='[1.05, 2.05, 0.0]', goal_x=1.15)
    terrain = load_terrain(path)
    assert terrain.classes[1, 2] == M
    assert terrain.classes[2, 0] == O
    assert terrain.mines == (Mine(1.125, 2.075, 0.01),)
    assert terrain.start == Pose2D(1.05, 2.05, 0.0)
    assert terrain.goal_x == 1.15


def test_a_listed_mine_over_free_pixels_is_still_a_mine(map_writer, tmp_path, hand_pixels):
    path = map_writer(tmp_path, hand_pixels, mines='[[1.075, 2.025, 0.0]]')
    assert load_terrain(path).classes[0, 1] == M


def test_negate_swaps_black_and_white(map_writer, tmp_path, hand_pixels):
    terrain = load_terrain(map_writer(tmp_path, hand_pixels, negate=1))
    assert terrain.classes[2, 0] == S
    assert terrain.classes[0, 0] == O


@pytest.mark.parametrize('mode,convert', [
    ('RGB', lambda g: np.stack([g, g, g], axis=-1)),
    ('RGBA', lambda g: np.stack([g, g, g, np.full_like(g, 40)], axis=-1)),
    ('LA', lambda g: np.stack([g, np.full_like(g, 255)], axis=-1)),
])
def test_colour_is_averaged_and_alpha_ignored_in_trinary(map_writer, tmp_path, hand_pixels,
                                                         mode, convert):
    reference = load_terrain(map_writer(tmp_path, hand_pixels, name='ref')).classes
    terrain = load_terrain(map_writer(tmp_path, convert(hand_pixels), pil_mode=mode))
    np.testing.assert_array_equal(terrain.classes, reference)


def test_rgb_channels_are_averaged(map_writer, tmp_path):
    pixels = np.zeros((1, 2, 3), dtype=np.uint8)
    pixels[0, 0] = (255, 255, 0)    # mean 170: occ 0.33, unknown
    pixels[0, 1] = (255, 255, 240)  # mean 250: free
    terrain = load_terrain(map_writer(tmp_path, pixels))
    assert terrain.classes.tolist() == [[U, S]]


def test_bilevel_images_load(map_writer, tmp_path, hand_pixels):
    Image.fromarray(hand_pixels > 100).convert('1').save(tmp_path / 'bits.png')
    path = map_writer(tmp_path, hand_pixels, image='bits.png')
    terrain = load_terrain(path)
    assert terrain.classes[2, 0] == O
    assert terrain.classes[0, 3] == S  # grey 205 is white in a bilevel image


def test_scale_mode_makes_transparent_pixels_unknown(map_writer, tmp_path):
    pixels = np.zeros((1, 3, 4), dtype=np.uint8)
    pixels[0, 0] = (255, 255, 255, 255)
    pixels[0, 1] = (255, 255, 255, 100)
    pixels[0, 2] = (0, 0, 0, 255)
    terrain = load_terrain(map_writer(tmp_path, pixels, pil_mode='RGBA', mode='scale'))
    assert terrain.classes.tolist() == [[S, U, O]]


def test_raw_mode_reads_occupancy_percentages(map_writer, tmp_path):
    pixels = np.array([[0, 10, 50, 100, 255]], dtype=np.uint8)
    terrain = load_terrain(map_writer(tmp_path, pixels, mode='raw'))
    assert terrain.classes.tolist() == [[S, S, U, O, U]]


def test_elevation_image_is_scaled_and_offset(map_writer, tmp_path, hand_pixels):
    levels = np.arange(12, dtype=np.uint16).reshape(3, 4) * 1000
    Image.fromarray(levels).save(tmp_path / 'z.png')
    path = map_writer(tmp_path, hand_pixels, elevation_image='z.png', elevation_scale=0.0001,
                      elevation_offset=-0.2)
    terrain = load_terrain(path)
    expected = np.flipud(-0.2 + 0.0001 * levels.astype(float)).astype(np.float32)
    np.testing.assert_array_equal(terrain.elevation, expected)


def _terrain(**overrides: object) -> Terrain:
    classes = np.array([[S, M, H], [O, U, S]], dtype=np.uint8)
    values = {'resolution': 0.02, 'origin': Pose2D(0.5, -1.0, 0.3), 'classes': classes,
              'elevation': np.array([[0.0, 0.1, -0.25], [0.25, 0.05, 0.0]]),
              'mines': (Mine(0.53, -0.97, 0.01),), 'start': Pose2D(0.51, -0.99, 0.1),
              'goal_x': 0.55, 'name': 'tiny', 'metadata': {'generator': 'test', 'n': [1, 2]}}
    values.update(overrides)
    return Terrain(**values)


def test_save_then_load_round_trips(tmp_path):
    terrain = _terrain()
    path = save_terrain(terrain, tmp_path / 'out' / 'tiny.yaml')
    assert path == tmp_path / 'out' / 'tiny.yaml'
    loaded = load_terrain(path)
    np.testing.assert_array_equal(loaded.classes, terrain.classes)
    np.testing.assert_allclose(loaded.elevation, terrain.elevation, atol=0.5 / 65535 / 2 + 1e-7)
    assert loaded.mines == terrain.mines
    assert loaded.start == terrain.start and loaded.goal_x == terrain.goal_x
    assert loaded.origin == terrain.origin and loaded.resolution == terrain.resolution
    assert loaded.name == 'tiny' and loaded.metadata == terrain.metadata
    # Only the four files, no temporary leftovers.
    assert sorted(p.name for p in path.parent.iterdir()) == [
        'tiny.yaml', 'tiny_classes.png', 'tiny_elevation.png', 'tiny_map.png']
    assert sorted(terrain_files(path)) == sorted(path.parent.iterdir())


def test_saved_map_image_reads_as_map_server_would(tmp_path):
    path = save_terrain(_terrain(), tmp_path / 'tiny.yaml')
    (tmp_path / 'tiny_classes.png').unlink()
    text = path.read_text().replace('class_image: tiny_classes.png\n', '')
    path.write_text(text)
    loaded = load_terrain(path)
    # Without class codes: free, forbidden (mine where listed, else obstacle), unknown.  The
    # listed mine (r 0.01 m, centre in cell (0, 1) just below row 1 and near column 2) marks
    # every cell its disc touches, not only the cell of its centre.
    assert loaded.classes.tolist() == [[S, M, M], [O, M, M]]


def test_flat_elevation_round_trips_exactly(tmp_path):
    terrain = _terrain(elevation=np.full((2, 3), 0.0123, dtype=np.float32))
    loaded = load_terrain(save_terrain(terrain, tmp_path / 'flat.yaml'))
    np.testing.assert_array_equal(loaded.elevation, terrain.elevation)


def test_half_metre_range_quantises_below_a_millimetre(tmp_path):
    rng = np.random.default_rng(1)
    elevation = rng.uniform(-0.2, 0.3, size=(20, 30)).astype(np.float32)
    terrain = _terrain(classes=np.zeros((20, 30), dtype=np.uint8), elevation=elevation)
    loaded = load_terrain(save_terrain(terrain, tmp_path / 'z.yaml'))
    error = np.abs(loaded.elevation - elevation).max()
    assert error <= 0.5 / 65535
    assert error < 0.001


def test_saving_replaces_an_existing_terrain(tmp_path):
    save_terrain(_terrain(), tmp_path / 't.yaml')
    bigger = _terrain(classes=np.zeros((4, 5), dtype=np.uint8), elevation=np.zeros((4, 5)))
    loaded = load_terrain(save_terrain(bigger, tmp_path / 't.yaml'))
    assert loaded.classes.shape == (4, 5)


def test_unwritable_metadata_is_a_terrain_error(tmp_path):
    with pytest.raises(TerrainError, match='metadata'):
        save_terrain(_terrain(metadata={'thing': object()}), tmp_path / 'm.yaml')
    assert not (tmp_path / 'm.yaml').exists()


def test_default_terrain_ships_and_loads():
    path = default_terrain_path()
    assert path.is_file()
    terrain = load_terrain(path)
    assert terrain.name.startswith('mixed')
    assert terrain.mines and terrain.start is not None and terrain.goal_x is not None


# -- bad input: every case names the file and the problem ------------------------------------
GOOD = {'image': 'hand.png', 'resolution': '0.05', 'origin': '[0.0, 0.0, 0.0]', 'negate': '0',
        'occupied_thresh': '0.65', 'free_thresh': '0.196'}


def _yaml(**changes: str | None) -> str:
    keys = dict(GOOD)
    for key, value in changes.items():
        if value is None:
            keys.pop(key)
        else:
            keys[key] = value
    return ''.join(f'{key}: {value}\n' for key, value in keys.items())


BAD_YAML = [
    ('missing image key', _yaml(image=None), "missing key 'image'"),
    ('missing resolution', _yaml(resolution=None), "missing key 'resolution'"),
    ('missing origin', _yaml(origin=None), "missing key 'origin'"),
    ('missing negate', _yaml(negate=None), "missing key 'negate'"),
    ('missing occupied_thresh', _yaml(occupied_thresh=None), "missing key 'occupied_thresh'"),
    ('missing free_thresh', _yaml(free_thresh=None), "missing key 'free_thresh'"),
    ('resolution text', _yaml(resolution="'abc'"), 'resolution: expected a number'),
    ('resolution inf', _yaml(resolution="'inf'"), 'resolution: expected a finite number'),
    ('resolution zero', _yaml(resolution='0'), 'resolution: must be > 0'),
    ('resolution negative', _yaml(resolution='-0.1'), 'resolution: must be > 0'),
    ('resolution bool', _yaml(resolution='true'), 'resolution: expected a number'),
    ('origin two numbers', _yaml(origin='[0.0, 0.0]'), 'origin: expected a list of 3'),
    ('origin text', _yaml(origin='here'), 'origin: expected a list of 3'),
    ('origin with text', _yaml(origin='[0, 0, x]'), 'origin[2]: expected a number'),
    ('origin nan', _yaml(origin='[0, .nan, 0]'), 'origin[1]: expected a finite number'),
    ('occupied above 1', _yaml(occupied_thresh='1.5'), 'occupied_thresh: must lie in [0, 1]'),
    ('free below 0', _yaml(free_thresh='-0.1'), 'free_thresh: must lie in [0, 1]'),
    ('free above occupied', _yaml(free_thresh='0.7'), 'must be below occupied_thresh'),
    ('free equals occupied', _yaml(free_thresh='0.65'), 'must be below occupied_thresh'),
    ('negate text', _yaml(negate='maybe'), 'negate: expected 0 or 1'),
    ('unknown mode', _yaml(mode='binary'), 'mode: expected one of trinary, scale, raw'),
    ('image not a string', _yaml(image='[1, 2]'), 'image: expected a non-empty string'),
    ('missing image file', _yaml(image='nope.png'), 'no such image file'),
    ('mines not a list', _yaml(mines='3'), 'mines: expected a list'),
    ('mine of two numbers', _yaml(mines='[[1, 2]]'), 'mines[0]: expected [x, y, radius]'),
    ('mine negative radius', _yaml(mines='[[1, 2, -1]]'), 'mines[0]: radius must be >= 0'),
    ('start of one number', _yaml(start='[1]'), 'start: expected a list of 2 or 3'),
    ('goal text', _yaml(goal_x='far'), 'goal_x: expected a number'),
    ('name not text', _yaml(name='[1]'), 'name: expected a string'),
    ('metadata not a mapping', _yaml(metadata='[1]'), 'metadata: expected a mapping'),
    ('elevation scale nan', _yaml(elevation_image='z.png', elevation_scale='.nan'),
     'elevation_scale: expected a finite number'),
    ('elevation overflows', _yaml(elevation_image='z.png', elevation_scale='1.0e+308'),
     'elevation is NaN or infinite'),
    ('elevation image missing', _yaml(elevation_image='gone.png'), 'no such image file'),
    ('elevation size', _yaml(elevation_image='z_small.png'), 'size 2x2 differs'),
    ('class codes out of range', _yaml(class_image='c_bad.png'), 'class code 9 out of range'),
    ('class image size', _yaml(class_image='z_small8.png'), 'size 2x2 differs'),
    ('class image 16 bit', _yaml(class_image='z.png'), "unsupported image mode 'I;16'"),
    ('class image disagrees', _yaml(class_image='c_safe.png'), 'disagrees with the map image'),
    ('palette map image', _yaml(image='p.png'), "unsupported image mode 'P'"),
    ('float map image', _yaml(image='f.tiff'), "unsupported image mode 'F'"),
    ('cmyk map image', _yaml(image='cmyk.jpg'), "unsupported image mode 'CMYK'"),
    ('16-bit map image', _yaml(image='z.png'), "unsupported image mode 'I;16'"),
    ('not an image', _yaml(image='text.png'), 'cannot read the image'),
    ('yaml syntax', 'image: [unclosed\n', 'not valid YAML'),
    ('yaml list', '- image\n- resolution\n', 'expected a YAML mapping'),
    ('yaml empty', '', 'expected a YAML mapping'),
]


@pytest.fixture
def bad_inputs(tmp_path, hand_pixels) -> Path:
    """Return a folder with a good map image and every broken companion image."""
    Image.fromarray(hand_pixels).save(tmp_path / 'hand.png')
    Image.fromarray(np.full((3, 4), 1000, dtype=np.uint16)).save(tmp_path / 'z.png')
    Image.fromarray(np.zeros((2, 2), dtype=np.uint16)).save(tmp_path / 'z_small.png')
    Image.fromarray(np.zeros((2, 2), dtype=np.uint8)).save(tmp_path / 'z_small8.png')
    codes = np.where(hand_pixels == 0, O, S).astype(np.uint8)
    codes[2, 3] = U
    bad = np.flipud(codes).copy()
    bad[1, 1] = 9
    Image.fromarray(bad).save(tmp_path / 'c_bad.png')
    Image.fromarray(np.zeros((3, 4), dtype=np.uint8)).save(tmp_path / 'c_safe.png')
    Image.fromarray(hand_pixels).convert('P').save(tmp_path / 'p.png')
    Image.fromarray(hand_pixels.astype(np.float32)).save(tmp_path / 'f.tiff')
    Image.fromarray(hand_pixels).convert('CMYK').save(tmp_path / 'cmyk.jpg')
    (tmp_path / 'text.png').write_text('not a png')
    return tmp_path


@pytest.mark.parametrize('case,text,problem', BAD_YAML, ids=[c[0] for c in BAD_YAML])
def test_bad_input_names_the_file_and_the_problem(bad_inputs, case, text, problem):
    path = bad_inputs / 'broken_map.yaml'
    path.write_text(text)
    with pytest.raises(TerrainError) as caught:
        load_terrain(path)
    assert problem in str(caught.value)
    assert 'broken_map.yaml' in str(caught.value)


def test_numbers_in_exponent_form_load_as_map_server_reads_them(bad_inputs):
    # YAML 1.1 (PyYAML) reads 1e-4 as a string; yaml-cpp, and this loader, as a number.
    path = bad_inputs / 'exponent.yaml'
    path.write_text(_yaml(resolution='5e-2', elevation_image='z.png', elevation_scale='1e-4'))
    terrain = load_terrain(path)
    assert terrain.resolution == 0.05
    assert np.allclose(terrain.elevation, 0.1)


def test_a_missing_file_is_named(tmp_path):
    with pytest.raises(TerrainError, match='no such terrain file') as caught:
        load_terrain(tmp_path / 'absent.yaml')
    assert 'absent.yaml' in str(caught.value)


def test_image_paths_may_be_absolute(tmp_path, hand_pixels):
    Image.fromarray(hand_pixels).save(tmp_path / 'abs.png')
    folder = tmp_path / 'elsewhere'
    folder.mkdir()
    path = folder / 'abs.yaml'
    path.write_text(_yaml(image=str(tmp_path / 'abs.png')))
    assert load_terrain(path).classes[2, 0] == O


def test_thresholds_follow_map_server_strictly(map_writer, tmp_path):
    # occ = (255 - p) / 255: p = 205 gives 0.19608, just above the classic free_thresh 0.196.
    pixels = np.array([[205, 206, 89, 90]], dtype=np.uint8)
    terrain = load_terrain(map_writer(tmp_path, pixels))
    occ = (255 - pixels[0].astype(float)) / 255
    expected = [O if o > 0.65 else S if o < 0.196 else U for o in occ]
    assert terrain.classes[0].tolist() == expected
    assert math.isclose(occ[0], 50 / 255)


def test_node_parameter_file_names_only_parameters_the_node_declares():
    import yaml

    config = Path(__file__).resolve().parents[1] / 'config' / 'hexapod_terrain.yaml'
    params = yaml.safe_load(config.read_text())['terrain_node']['ros__parameters']
    assert params == {'terrain': '', 'seed': 7, 'start': ''}
    node = pytest.importorskip('hexapod_terrain.terrain_node')
    assert set(params) <= {param.name for param in node.PARAMS}
