"""Terrain files: the ROS map_server YAML format, with optional hexapod keys for elevation.

A terrain file is a map_server map (``image``, ``resolution``, ``origin``, ``negate``,
``occupied_thresh``, ``free_thresh``, optional ``mode``) that map_server and RViz read as
usual, plus optional keys that only this package reads:

``elevation_image``
    16-bit (or 8-bit) greyscale PNG; elevation = ``elevation_offset + elevation_scale * value``
    metres (defaults 0 m and 0.001 m per unit).
``class_image``
    8-bit PNG of :class:`~hexapod_terrain.grid.CellClass` codes, so that mines, holes and
    obstacles survive a round trip; it must agree with the map image on which cells are
    free, forbidden and unknown.
``mines``
    List of ``[x, y, radius]`` in metres.  Without a class image, forbidden pixels inside a
    mine become MINE (other forbidden pixels OBSTACLE), and free cells inside a listed mine
    become MINE too: a listed mine is never walked on.
``start`` ``[x, y, yaw]``, ``goal_x``, ``name``, ``metadata`` (a mapping of plain values).

Pixels are read as map_server does: greyscale ``p`` (RGB averaged), ``occ = (255 - p) / 255``
(``p / 255`` when ``negate`` is set); ``occ > occupied_thresh`` is forbidden,
``occ < free_thresh`` is SAFE, anything between is UNKNOWN.  In ``scale`` mode a pixel that
is not fully opaque is UNKNOWN; in ``raw`` mode the pixel value is the occupancy percentage
(values above 100 are UNKNOWN) and is cut by the same thresholds.  One deliberate
difference: nav2's trinary mode averages an alpha channel in with the colour, this loader
ignores it, so a semi-transparent RGBA map loads as its colours show it.  Image row 0 is
the top of the map (the highest ``y``), so it becomes the last grid row.
"""

from __future__ import annotations

import math
import os
from pathlib import Path
import platform
import tempfile
from typing import Any, Callable, IO
import urllib.parse

import numpy as np
from PIL import Image, UnidentifiedImageError
import yaml

from .grid import CellClass, disc_mask, Mine, OCCUPANCY_OF_CLASS, Pose2D, Terrain, TerrainError
from .limits import check_cells, check_resolution, MAX_CELLS

REQUIRED_KEYS = ('image', 'resolution', 'origin', 'negate', 'occupied_thresh', 'free_thresh')
MODES = ('trinary', 'scale', 'raw')
#: Pillow modes accepted for the map image; 16-bit modes only for the elevation image.
MAP_IMAGE_MODES = ('L', 'LA', 'RGB', 'RGBA', '1')
ELEVATION_IMAGE_MODES = ('L', 'I;16', 'I;16L', 'I;16B', 'I')
CLASS_IMAGE_MODES = ('L',)
#: Values written by :func:`save_terrain`: map_saver's pixel levels and ROS's classic thresholds.
SAVE_OCCUPIED_THRESH = 0.65
SAVE_FREE_THRESH = 0.196
PIXEL_FREE, PIXEL_UNKNOWN, PIXEL_OCCUPIED = 254, 205, 0
DEFAULT_ELEVATION_SCALE = 0.001
ELEVATION_LEVELS = 65535
#: Largest terrain YAML read (its mine list included); the images have their own limit.
MAX_YAML_BYTES = 16 * 1024 * 1024


def path_from_url(text: str) -> str:
    """Return the local path a ``file://`` URL names (percent-decoded); other text unchanged.

    ``file:///maps/course.yaml`` and ``file://localhost/maps/course.yaml`` name
    ``/maps/course.yaml``; a URL of another host is a TerrainError (nothing is fetched).
    """
    if not text.lower().startswith('file:'):
        return text
    parsed = urllib.parse.urlsplit(text)
    if parsed.netloc not in ('', 'localhost'):
        raise TerrainError(f'{text}: only local file:// URLs are read, not host '
                           f'{parsed.netloc!r}')
    path = urllib.parse.unquote(parsed.path)
    if not path:
        raise TerrainError(f'{text}: the URL names no file')
    return path


def default_terrain_path() -> Path:
    """Return the shipped default terrain: ``mixed_course(seed=7)`` as a map_server YAML."""
    return Path(__file__).resolve().parent / 'data' / 'mixed_course.yaml'


# -- loading -----------------------------------------------------------------------------------
def _kind(value: Any) -> str:
    """Describe a value read from a file without echoing its text (numbers are shown).

    A LoadMap request may name any file the node can read; its error reply must not carry
    that file's content back to the caller.
    """
    if isinstance(value, bool):
        return f'the boolean {value}'
    if isinstance(value, (int, float)):
        return repr(value)
    if isinstance(value, str):
        return 'text'
    if isinstance(value, (list, tuple)):
        return f'a list of {len(value)} item(s)'
    if isinstance(value, dict):
        return 'a mapping'
    return 'nothing' if value is None else type(value).__name__


class _Reader:
    """Validates the keys of one terrain YAML; every error names the file."""

    def __init__(self, path: Path, doc: dict) -> None:
        """Keep the file name for messages and the parsed document."""
        self.path = path
        self.doc = doc

    def fail(self, problem: str) -> TerrainError:
        """Return a TerrainError naming the file and the problem."""
        return TerrainError(f'{self.path}: {problem}')

    def require(self, key: str) -> Any:
        """Return a required value."""
        if key not in self.doc or self.doc[key] is None:
            raise self.fail(f'missing key {key!r} (a map_server YAML needs '
                            f'{", ".join(REQUIRED_KEYS)})')
        return self.doc[key]

    def number(self, key: str, value: Any = None, *, default: float | None = None) -> float:
        """Return the key's value, or ``value`` when given, as a finite float."""
        if value is None:
            value = self.doc.get(key, default)
            if value is None:
                value = self.require(key)
        if isinstance(value, str):
            # PyYAML reads YAML 1.1, where '1e-3' is a string; map_server (yaml-cpp) reads it
            # as a number, and so does this loader.
            try:
                value = float(value)
            except ValueError:
                raise self.fail(f'{key}: expected a number, got text') from None
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise self.fail(f'{key}: expected a number, got {_kind(value)}')
        if not math.isfinite(value):
            raise self.fail(f'{key}: expected a finite number, got {value!r}')
        return float(value)

    def numbers(self, key: str, counts: tuple[int, ...]) -> list[float]:
        """Return a list of finite numbers whose length is one of ``counts``."""
        value = self.require(key)
        wanted = ' or '.join(str(count) for count in counts)
        if not isinstance(value, (list, tuple)) or len(value) not in counts:
            raise self.fail(f'{key}: expected a list of {wanted} numbers, got {_kind(value)}')
        return [self.number(f'{key}[{i}]', item) for i, item in enumerate(value)]

    def string(self, key: str) -> str:
        """Return a non-empty string."""
        value = self.require(key)
        if not isinstance(value, str) or not value.strip():
            raise self.fail(f'{key}: expected a non-empty string, got {_kind(value)}')
        return value

    def image_path(self, key: str) -> Path:
        """Return an image path, relative to the YAML's folder unless absolute."""
        path = Path(self.string(key)).expanduser()
        return path if path.is_absolute() else self.path.parent / path

    def image(self, key: str, modes: tuple[str, ...]) -> tuple[Image.Image, Path]:
        """Open the image named by ``key`` and check its Pillow mode."""
        path = self.image_path(key)
        if not path.is_file():
            raise self.fail(f'{key} {path}: no such image file')
        try:
            with Image.open(path) as opened:
                # The header gives the size: refuse a huge image before decoding a pixel.
                width, height = opened.size
                check_cells(width, height, f'{key} {path}')
                opened.load()
                image = opened.copy()
        except Image.DecompressionBombError:
            raise self.fail(f'{key} {path}: the image claims more than the {MAX_CELLS:,} pixels '
                            'this package accepts') from None
        except TerrainError as error:
            raise self.fail(str(error)) from None
        except (UnidentifiedImageError, OSError, ValueError) as error:
            raise self.fail(f'{key} {path}: cannot read the image: {error}') from None
        if image.mode not in modes:
            raise self.fail(f'{key} {path}: unsupported image mode {image.mode!r} '
                            f'(expected one of {", ".join(modes)})')
        return image, path


def _read_document(path: Path) -> dict:
    """Read a YAML file that must hold a mapping."""
    if not path.is_file():
        raise TerrainError(f'{path}: no such terrain file')
    try:
        if path.stat().st_size > MAX_YAML_BYTES:
            raise TerrainError(f'{path}: larger than the {MAX_YAML_BYTES:,} bytes a terrain '
                               'YAML may have')
        doc = yaml.safe_load(path.read_text(encoding='utf-8'))
    except UnicodeDecodeError:
        raise TerrainError(f'{path}: not a terrain file (not UTF-8 text)') from None
    except OSError as error:
        raise TerrainError(f'{path}: cannot read the terrain file: '
                           f'{error.strerror or type(error).__name__}') from None
    except yaml.YAMLError as error:
        raise TerrainError(f'{path}: not valid YAML{yaml_error_place(error)}') from None
    if not isinstance(doc, dict):
        raise TerrainError(f'{path}: expected a YAML mapping of map_server keys, '
                           f'got {type(doc).__name__}')
    return doc


def _pixel_classes(image: Image.Image, *, negate: bool, mode: str, occupied_thresh: float,
                   free_thresh: float) -> np.ndarray:
    """Classify map pixels SAFE / OBSTACLE / UNKNOWN the way map_server thresholds them."""
    if image.mode == '1':
        image = image.convert('L')
    data = np.asarray(image, dtype=np.float64)
    if data.ndim == 2:
        grey, alpha = data, None
    else:
        colour = data[..., :-1] if image.mode in ('LA', 'RGBA') else data
        grey = colour.mean(axis=2)
        alpha = data[..., -1] if image.mode in ('LA', 'RGBA') else None
    shade = grey / 255.0
    if mode == 'raw':
        # The pixel value is the occupancy percentage; the thresholds still cut it in three.
        value = np.rint(grey)
        occ = np.where(value <= 100, value / 100.0, np.nan)
    else:
        occ = shade if negate else 1.0 - shade
    classes = np.full(grey.shape, CellClass.UNKNOWN, dtype=np.uint8)
    with np.errstate(invalid='ignore'):
        classes[occ > occupied_thresh] = CellClass.OBSTACLE
        classes[occ < free_thresh] = CellClass.SAFE
    if mode == 'scale' and alpha is not None:
        classes[alpha < 255] = CellClass.UNKNOWN
    return classes


def _occupancy_kind(classes: np.ndarray) -> np.ndarray:
    """Return 0 free, 1 forbidden, 2 unknown per cell (what the map image can say)."""
    kind = np.full(classes.shape, 1, dtype=np.uint8)
    kind[classes == CellClass.SAFE] = 0
    kind[classes == CellClass.UNKNOWN] = 2
    return kind


def _read_mines(reader: _Reader) -> tuple[Mine, ...]:
    """Return the listed mines."""
    value = reader.doc.get('mines')
    if value is None:
        return ()
    if not isinstance(value, list):
        raise reader.fail(f'mines: expected a list of [x, y, radius], got {_kind(value)}')
    mines = []
    for i, item in enumerate(value):
        if not isinstance(item, (list, tuple)) or len(item) != 3:
            raise reader.fail(f'mines[{i}]: expected [x, y, radius], got {_kind(item)}')
        x, y, radius = (reader.number(f'mines[{i}]', part) for part in item)
        if radius < 0:
            raise reader.fail(f'mines[{i}]: radius must be >= 0, got {radius!r}')
        mines.append(Mine(x, y, radius))
    return tuple(mines)


def _read_elevation(reader: _Reader, shape: tuple[int, int]) -> np.ndarray:
    """Return the elevation grid (rows = y upwards) or zeros without an elevation image."""
    if reader.doc.get('elevation_image') in (None, ''):
        return np.zeros(shape, dtype=np.float32)
    image, path = reader.image('elevation_image', ELEVATION_IMAGE_MODES)
    scale = reader.number('elevation_scale', default=DEFAULT_ELEVATION_SCALE)
    offset = reader.number('elevation_offset', default=0.0)
    values = np.asarray(image, dtype=np.float64)
    if values.shape != shape:
        raise reader.fail(f'elevation_image {path}: size {values.shape[1]}x{values.shape[0]} '
                          f'differs from the map image {shape[1]}x{shape[0]}')
    if image.mode == 'I' and (values.min() < 0 or values.max() > ELEVATION_LEVELS):
        raise reader.fail(f'elevation_image {path}: values must lie in 0..{ELEVATION_LEVELS}')
    with np.errstate(over='ignore', invalid='ignore'):  # reported as NaN/inf just below
        elevation = np.flipud(offset + scale * values).astype(np.float32)
    if not np.all(np.isfinite(elevation)):
        row, col = np.argwhere(~np.isfinite(elevation))[0]
        raise reader.fail(f'elevation_image {path}: elevation is NaN or infinite at cell '
                          f'(row {row}, col {col})')
    return elevation


def _read_class_image(reader: _Reader, shape: tuple[int, int],
                      from_map: np.ndarray) -> np.ndarray:
    """Return the classes of the class image, checked against what the map image says."""
    image, path = reader.image('class_image', CLASS_IMAGE_MODES)
    codes = np.flipud(np.asarray(image, dtype=np.uint8))
    if codes.shape != shape:
        raise reader.fail(f'class_image {path}: size {codes.shape[1]}x{codes.shape[0]} '
                          f'differs from the map image {shape[1]}x{shape[0]}')
    if codes.max() > max(CellClass):
        row, col = np.argwhere(codes > max(CellClass))[0]
        raise reader.fail(f'class_image {path}: class code {int(codes[row, col])} out of range '
                          f'0..{int(max(CellClass))} at cell (row {row}, col {col})')
    # A hand edit of the map image must not be silently overruled by a stale class image.
    differ = _occupancy_kind(codes) != _occupancy_kind(from_map)
    if differ.any():
        row, col = np.argwhere(differ)[0]
        raise reader.fail(f'class_image {path}: disagrees with the map image at '
                          f'{int(differ.sum())} cell(s), first at (row {row}, col {col}): '
                          f'class {CellClass(int(codes[row, col])).name} but the map says '
                          f'{CellClass(int(from_map[row, col])).name}')
    return codes


def load_terrain(path: str | os.PathLike) -> Terrain:
    """Load a map_server YAML (and its images) as a terrain; TerrainError names any problem."""
    path = Path(path)
    reader = _Reader(path, _read_document(path))
    reader.string('image')
    resolution = reader.number('resolution')
    if resolution <= 0:
        raise reader.fail(f'resolution: must be > 0, got {resolution!r}')
    try:
        check_resolution(resolution, 'resolution')
    except TerrainError as error:
        raise reader.fail(str(error)) from None
    origin = Pose2D(*reader.numbers('origin', (3,)))
    negate_value = reader.require('negate')
    if not isinstance(negate_value, (bool, int)):
        raise reader.fail(f'negate: expected 0 or 1, got {_kind(negate_value)}')
    thresholds = {key: reader.number(key) for key in ('occupied_thresh', 'free_thresh')}
    for key, value in thresholds.items():
        if not 0.0 <= value <= 1.0:
            raise reader.fail(f'{key}: must lie in [0, 1], got {value!r}')
    if thresholds['free_thresh'] >= thresholds['occupied_thresh']:
        raise reader.fail(f'free_thresh ({thresholds["free_thresh"]}) must be below '
                          f'occupied_thresh ({thresholds["occupied_thresh"]})')
    mode = reader.doc.get('mode', 'trinary')
    if mode not in MODES:
        raise reader.fail(f'mode: expected one of {", ".join(MODES)}, got {_kind(mode)}')
    image, _ = reader.image('image', MAP_IMAGE_MODES)
    from_map = np.flipud(_pixel_classes(image, negate=bool(negate_value), mode=mode,
                                        **thresholds))
    shape = from_map.shape
    mines = _read_mines(reader)
    if reader.doc.get('class_image') not in (None, ''):
        classes = _read_class_image(reader, shape, from_map)
    else:
        classes = from_map.copy()
    elevation = _read_elevation(reader, shape)
    start = None
    if reader.doc.get('start') is not None:
        start = Pose2D(*reader.numbers('start', (2, 3)))
    goal_x = None
    if reader.doc.get('goal_x') is not None:
        goal_x = reader.number('goal_x')
    name = reader.doc.get('name', path.stem)
    if not isinstance(name, str):
        raise reader.fail(f'name: expected a string, got {_kind(name)}')
    metadata = reader.doc.get('metadata') or {}
    if not isinstance(metadata, dict):
        raise reader.fail(f'metadata: expected a mapping, got {_kind(metadata)}')
    try:
        terrain = Terrain(resolution=resolution, origin=origin, classes=classes,
                          elevation=elevation, mines=mines, start=start, goal_x=goal_x,
                          name=name, metadata=metadata)
    except TerrainError as error:
        raise reader.fail(str(error)) from None
    if reader.doc.get('class_image') in (None, ''):
        # Without class codes a listed mine is what tells a mine from an obstacle; every cell
        # its disc touches is forbidden (conservative rasterisation).  With class codes the
        # file's classes stand as written, and the listed discs still count as discs in the
        # metric foothold test (hexapod_terrain.clearance).
        terrain.classes = np.array(terrain.classes)
        for mine in mines:
            terrain.classes[disc_mask(terrain, mine.x, mine.y, mine.radius)] = CellClass.MINE
    return terrain


def yaml_error_place(error: Exception) -> str:
    """Return ' at line L, column C' of a PyYAML error, or '' when it names no place.

    PyYAML's own message spans lines and quotes the offending text: a one-line error names
    where the problem is, never what the file says.
    """
    mark = getattr(error, 'problem_mark', None)
    return f' at line {mark.line + 1}, column {mark.column + 1}' if mark else ''


# -- saving ------------------------------------------------------------------------------------
def machine_description() -> str:
    """Return a short description of this machine for a figure file: platform, cores, memory, load.

    Every tool that writes a docs figure file stamps it with this line, so that a reader sees
    what each figure was measured on (the load too: a loaded machine slows every timing).
    """
    memory = ''
    try:
        memory = f', {os.sysconf("SC_PHYS_PAGES") * os.sysconf("SC_PAGE_SIZE") / 2 ** 30:.0f} GB'
    except (ValueError, OSError, AttributeError):
        pass
    load = ''
    try:
        load = f', load {os.getloadavg()[0]:.1f}'
    except (OSError, AttributeError):
        pass
    return f'{platform.system()} {platform.machine()}, {os.cpu_count()} cores{memory}{load}'


def atomic_write(path: str | Path, write: Callable[[IO[bytes]], None], *,
                 mode: int | None = 0o644) -> Path:
    """Write a file through a temporary file in the same folder and rename it into place.

    ``write`` fills the open binary stream; it is flushed and synced before the rename, so a
    reader sees the old file or the whole new one, never a part.  ``mode`` sets the file's
    permissions (None keeps the temporary file's private 0600).  Returns the path.
    """
    path = Path(path)
    handle, temp = tempfile.mkstemp(dir=path.parent, prefix=f'.{path.name}.', suffix='.tmp')
    try:
        with os.fdopen(handle, 'wb') as stream:
            write(stream)
            stream.flush()
            os.fsync(stream.fileno())
        if mode is not None:
            os.chmod(temp, mode)
        os.replace(temp, path)
    except BaseException:
        Path(temp).unlink(missing_ok=True)
        raise
    return path


def write_text_atomic(path: str | Path, text: str, *, mode: int | None = 0o644) -> Path:
    """Write UTF-8 text to a file atomically (see :func:`atomic_write`)."""
    return atomic_write(path, lambda stream: stream.write(text.encode('utf-8')), mode=mode)


def _write_png(path: Path, image: Image.Image) -> None:
    """Write an image as PNG, atomically."""
    # A map is for everyone on the machine to read (atomic_write's default mode).
    atomic_write(path, lambda stream: image.save(stream, format='PNG'))


def _plain(value: Any, where: str) -> Any:
    """Return ``value`` as plain YAML types (tuples as lists, numpy scalars as numbers)."""
    if isinstance(value, dict):
        return {str(key): _plain(item, f'{where}.{key}') for key, item in value.items()}
    if isinstance(value, (list, tuple)):
        return [_plain(item, f'{where}[{i}]') for i, item in enumerate(value)]
    if isinstance(value, np.generic):
        return value.item()
    if value is None or isinstance(value, (bool, int, float, str)):
        return value
    raise TerrainError(f'{where}: cannot be written to YAML: {value!r}')


def elevation_encoding(elevation: np.ndarray) -> tuple[float, float]:
    """Return ``(scale, offset)`` mapping the elevation range onto 0..65535, exact at both ends."""
    low, high = float(np.min(elevation)), float(np.max(elevation))
    if high <= low:
        # A flat terrain: every value is the offset, so it is stored without error.
        return DEFAULT_ELEVATION_SCALE, low
    return (high - low) / ELEVATION_LEVELS, low


def _image_names(yaml_path: Path) -> dict[str, Path]:
    """Return the images :func:`save_terrain` writes beside ``yaml_path``, by YAML key."""
    # '_map.png' rather than map_saver's '<stem>.png' leaves '<stem>.png' free for a preview.
    stem = yaml_path.stem
    return {'image': yaml_path.with_name(f'{stem}_map.png'),
            'elevation_image': yaml_path.with_name(f'{stem}_elevation.png'),
            'class_image': yaml_path.with_name(f'{stem}_classes.png')}


def terrain_files(yaml_path: str | os.PathLike) -> list[Path]:
    """Return the YAML and the images a terrain file uses (or that saving it would write)."""
    yaml_path = Path(yaml_path)
    images = _image_names(yaml_path)
    if yaml_path.is_file():
        try:
            doc = _read_document(yaml_path)
        except TerrainError:
            doc = {}
        for key in images:
            if isinstance(doc.get(key), str) and doc[key].strip():
                images[key] = _Reader(yaml_path, doc).image_path(key)
    return [yaml_path, *images.values()]


def save_terrain(terrain: Terrain, yaml_path: str | os.PathLike) -> Path:
    """Write a terrain as map_server YAML + map, elevation and class PNGs; return the YAML path.

    The images go beside the YAML as ``<stem>_map.png``, ``<stem>_elevation.png`` and
    ``<stem>_classes.png``; each file is written to a temporary name and renamed into place.
    """
    yaml_path = Path(yaml_path)
    yaml_path.parent.mkdir(parents=True, exist_ok=True)
    names = {key: path.name for key, path in _image_names(yaml_path).items()}
    metadata = _plain(dict(terrain.metadata), f'{yaml_path}: metadata')
    lookup = np.zeros(max(CellClass) + 1, dtype=np.uint8)
    for cls, value in OCCUPANCY_OF_CLASS.items():
        lookup[cls] = {0: PIXEL_FREE, 100: PIXEL_OCCUPIED, -1: PIXEL_UNKNOWN}[value]
    scale, offset = elevation_encoding(terrain.elevation)
    levels = np.rint((terrain.elevation.astype(np.float64) - offset) / scale)
    levels = np.clip(levels, 0, ELEVATION_LEVELS).astype(np.uint16)
    doc: dict[str, Any] = {
        'image': names['image'],
        'mode': 'trinary',
        'resolution': float(terrain.resolution),
        'origin': [float(terrain.origin.x), float(terrain.origin.y), float(terrain.origin.yaw)],
        'negate': 0,
        'occupied_thresh': SAVE_OCCUPIED_THRESH,
        'free_thresh': SAVE_FREE_THRESH,
        'elevation_image': names['elevation_image'],
        'elevation_scale': scale,
        'elevation_offset': offset,
        'class_image': names['class_image'],
        'mines': [[float(m.x), float(m.y), float(m.radius)] for m in terrain.mines],
        'name': str(terrain.name),
    }
    if terrain.start is not None:
        doc['start'] = [float(terrain.start.x), float(terrain.start.y), float(terrain.start.yaw)]
    if terrain.goal_x is not None:
        doc['goal_x'] = float(terrain.goal_x)
    if metadata:
        doc['metadata'] = metadata
    text = ('# Terrain map in the ROS map_server format; the elevation_*, class_image, mines,\n'
            '# start, goal_x, name and metadata keys are read by hexapod_terrain only.\n'
            + yaml.safe_dump(doc, sort_keys=False, default_flow_style=None, width=99))
    # Images first, so that the YAML never names an image that is not there yet.
    images = {'image': lookup[terrain.classes], 'elevation_image': levels,
              'class_image': terrain.classes}
    for key, grid in images.items():
        picture = Image.fromarray(np.ascontiguousarray(np.flipud(grid)))
        _write_png(yaml_path.parent / names[key], picture)
    write_text_atomic(yaml_path, text)
    return yaml_path
