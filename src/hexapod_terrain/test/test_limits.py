"""Size limits: huge images, grids, resolutions and feature counts are refused up front."""

from __future__ import annotations

from pathlib import Path
import struct
import time
import zlib

import pytest

from hexapod_terrain.files import load_terrain, MAX_YAML_BYTES
from hexapod_terrain.generators import generate
from hexapod_terrain.grid import TerrainError
from hexapod_terrain.limits import MAX_CELLS, MAX_FEATURES

MAP_KEYS = ('resolution: 0.05\norigin: [0.0, 0.0, 0.0]\nnegate: 0\noccupied_thresh: 0.65\n'
            'free_thresh: 0.196\n')


def png_header(width: int, height: int) -> bytes:
    """Return a PNG that is only a header claiming ``width`` x ``height`` greyscale pixels."""
    def chunk(kind: bytes, data: bytes) -> bytes:
        crc = zlib.crc32(kind + data) & 0xFFFFFFFF
        return struct.pack('>I', len(data)) + kind + data + struct.pack('>I', crc)
    ihdr = struct.pack('>IIBBBBB', width, height, 8, 0, 0, 0, 0)
    return b'\x89PNG\r\n\x1a\n' + chunk(b'IHDR', ihdr) + chunk(b'IEND', b'')


def write_map(folder: Path, width: int, height: int, extra: str = '') -> Path:
    (folder / 'huge.png').write_bytes(png_header(width, height))
    path = folder / 'huge.yaml'
    path.write_text('image: huge.png\n' + MAP_KEYS + extra)
    return path


@pytest.mark.parametrize('width,height', [(100_000, 100_000), (3_000, 3_000)])
def test_an_image_claiming_too_many_pixels_is_refused_before_decoding(tmp_path, width, height):
    # 10^10 pixels trips Pillow's own bomb check, 9 * 10^6 only ours; both are one TerrainError.
    path = write_map(tmp_path, width, height)
    with pytest.raises(TerrainError, match=f'more than the {MAX_CELLS:,}') as caught:
        load_terrain(path)
    assert 'huge.yaml' in str(caught.value) and 'huge.png' in str(caught.value)


def test_an_elevation_image_claiming_too_many_pixels_is_refused(tmp_path):
    from PIL import Image
    import numpy as np
    Image.fromarray(np.full((3, 4), 255, np.uint8)).save(tmp_path / 'small.png')
    (tmp_path / 'z.png').write_bytes(png_header(100_000, 100_000))
    path = tmp_path / 'm.yaml'
    path.write_text('image: small.png\nelevation_image: z.png\n' + MAP_KEYS)
    with pytest.raises(TerrainError, match='elevation_image .*z.png: .*more than'):
        load_terrain(path)


@pytest.mark.parametrize('resolution', ['1.0e-5', '0.0009', '2.5'])
def test_a_map_resolution_outside_the_bounds_is_refused(tmp_path, resolution):
    path = write_map(tmp_path, 4, 3)
    path.write_text(path.read_text().replace('resolution: 0.05', f'resolution: {resolution}'))
    with pytest.raises(TerrainError, match='resolution: .* outside the accepted'):
        load_terrain(path)


def test_a_huge_yaml_is_refused_without_reading_it(tmp_path):
    path = tmp_path / 'big.yaml'
    with open(path, 'wb') as stream:
        stream.truncate(MAX_YAML_BYTES + 1)  # sparse: costs no disk
    with pytest.raises(TerrainError, match='big.yaml: larger than'):
        load_terrain(path)


SECRET = 'hunter2-s3cr3t'


@pytest.mark.parametrize('text', [
    f'user: bob\npassword: {SECRET}\nthis line: : breaks: yaml\n',
    f'- {SECRET}\n- {SECRET}: [\n',
    f'image: x.png\nresolution: {SECRET}\n',
    f'image: x.png\nresolution: 0.05\norigin: {SECRET}\n',
    f'image: x.png\nresolution: 0.05\norigin: [0, 0, {SECRET}]\nnegate: {SECRET}\n',
    f'image: x.png\n{MAP_KEYS}mode: {SECRET}\n',
    f'image: x.png\n{MAP_KEYS}name: [{SECRET}]\n',
    f'image: x.png\n{MAP_KEYS}mines: {SECRET}\n',
    f'image: x.png\n{MAP_KEYS}mines: [{SECRET}]\n',
    f'image: x.png\n{MAP_KEYS}metadata: {SECRET}\n',
])
def test_errors_name_the_file_and_the_problem_never_its_content(tmp_path, text):
    path = tmp_path / 'notes.yaml'
    path.write_text(text)
    with pytest.raises(TerrainError) as caught:
        load_terrain(path)
    message = str(caught.value)
    assert 'notes.yaml' in message
    assert SECRET not in message and 'bob' not in message


def test_a_yaml_error_says_where(tmp_path):
    # The line and column locate the problem for the map's author without quoting it.
    path = tmp_path / 'broken.yaml'
    path.write_text(f'image: x.png\nresolution: 0.05\nkey: : {SECRET}\n')
    with pytest.raises(TerrainError, match=r'broken.yaml: not valid YAML at line 3, column \d+$'):
        load_terrain(path)


def test_binary_content_is_not_echoed(tmp_path):
    path = tmp_path / 'blob.yaml'
    path.write_bytes(b'\xff\xfe' + SECRET.encode() + b'\x00\x81')
    with pytest.raises(TerrainError, match='blob.yaml: not a terrain file') as caught:
        load_terrain(path)
    assert SECRET not in str(caught.value)


@pytest.mark.parametrize('spec,problem', [
    ('flat:length=1e6', 'more than the 4,000,000'),
    ('flat:width=1e6', 'more than the 4,000,000'),
    ('flat:resolution=1e-5', 'resolution: 1e-05 m per cell is outside'),
    ('flat:resolution=3', 'resolution: 3.0 m per cell is outside'),
    ('minefield:density=1e7', f'mines asked for; at most {MAX_FEATURES:,}'),
    ('holes:density=1e6', 'holes and rubble blocks asked for'),
    ('mixed:mine_density_max=1e8', 'mines asked for'),
    ('stones:stone_size=0.002,gap=0,passable=false,resolution=0.002', 'stones asked for'),
])
def test_generator_specs_beyond_the_limits_are_refused_at_once(spec, problem):
    begin = time.monotonic()
    with pytest.raises(ValueError, match=problem):
        generate(spec)
    assert time.monotonic() - begin < 5.0, 'refused only after the work was done'


def test_terrain_gen_refuses_a_huge_image_and_specs_with_one_line(tmp_path, capsys):
    # In process (main(argv)); the tool as a process is test_cli.test_list_and_help's.
    from hexapod_terrain.tools import terrain_gen

    path = write_map(tmp_path, 100_000, 100_000)
    for args in (['--render', str(path), '-o', str(tmp_path / 'v.png')],
                 ['minefield:density=1e7', '-o', str(tmp_path / 'm.yaml')]):
        # Any exception but argparse's exit would escape and fail the test.
        with pytest.raises(SystemExit) as exited:
            terrain_gen.main(args)
        stderr = capsys.readouterr().err
        assert exited.value.code == 2, stderr
        assert 'Traceback' not in stderr
        errors = [line for line in stderr.splitlines() if 'error:' in line]
        assert len(errors) == 1 and ('more than' in errors[0] or 'asked for' in errors[0])
