"""``hexapod_terrain_gen``: write generated terrains as map_server files, or render any terrain.

Examples::

    hexapod_terrain_gen minefield:density=2 --seed 3 -o maps/minefield.yaml --png mf.png
    hexapod_terrain_gen --render maps/minefield.yaml -o view.png
    hexapod_terrain_gen --list
"""

from __future__ import annotations

import argparse
from pathlib import Path
import sys
from typing import Sequence

from hexapod_msgs_py.arguments import finite_float, output_file, seed
from .terrain_args import pose_argument
from ..files import save_terrain, terrain_files
from ..generators import describe_generators, load_terrain_arg
from ..grid import Terrain
from ..walk_bounds import check_walk


def build_parser() -> argparse.ArgumentParser:
    """Return the argument parser of the tool."""
    parser = argparse.ArgumentParser(
        prog='hexapod_terrain_gen',
        description='Generate a terrain (map_server YAML + PNGs) from a generator spec, or '
                    'render a terrain file to a top-down PNG.',
        epilog="Specs: NAME or NAME:key=value,... e.g. 'minefield:density=2.0,radius=0.04'; "
               'see --list.  Exit status 2 on bad input.')
    parser.add_argument('spec', nargs='?', metavar='SPEC',
                        help='generator spec (or a terrain .yaml to re-save with overrides)')
    parser.add_argument('-o', '--output', type=output_file, metavar='OUT',
                        help='output: the terrain .yaml to write, or the PNG with --render '
                             '(in a folder that exists)')
    parser.add_argument('--render', metavar='FILE_OR_SPEC',
                        help='render this terrain file (or spec) to the PNG given by -o')
    parser.add_argument('--png', type=output_file, metavar='PREVIEW.png',
                        help='also write a top-down preview with the complexity profile (in a '
                             'folder that exists)')
    parser.add_argument('--list', action='store_true',
                        help='list the generators and their parameters, then exit')
    parser.add_argument('--seed', type=seed, default=None, help='generator seed')
    parser.add_argument('--start', type=pose_argument, metavar='X,Y[,YAW]', default=None,
                        help='start pose in the map frame (stored in the file)')
    parser.add_argument('--goal-x', type=finite_float, metavar='X', default=None,
                        help='goal line x in the map frame (stored in the file)')
    return parser


def list_generators() -> str:
    """Return the ``--list`` text: one block per generator with its parameters."""
    lines = []
    for name, summary, params in describe_generators():
        lines.append(f'{name}: {summary}')
        lines.append('    ' + ', '.join(f'{key}={value}' for key, value in params.items()))
    return '\n'.join(lines)


def _render(terrain: Terrain, path: Path, *, complexity: bool) -> Path:
    """Render lazily: matplotlib is only imported when a picture is asked for."""
    from ..render import render_topdown

    return render_topdown(terrain, path, show_complexity=complexity)


def _check_not_overwriting(parser: argparse.ArgumentParser, picture: Path,
                           terrains: Sequence[str | Path | None]) -> None:
    """Refuse to draw a picture over a terrain's own YAML or images."""
    target = picture.resolve()
    for terrain in terrains:
        if terrain is None or not str(terrain).lower().endswith(('.yaml', '.yml')):
            continue
        for used in terrain_files(terrain):
            if used.resolve() == target:
                parser.error(f'{picture} is a file of the terrain {terrain}; '
                             'choose another name for the picture')


def main(argv: Sequence[str] | None = None) -> int:
    """Run the tool; returns the exit status (argparse exits with 2 on bad input)."""
    parser = build_parser()
    args = parser.parse_args(argv)
    if args.list:
        print(list_generators())
        return 0
    source = args.render if args.render is not None else args.spec
    if args.render is not None and args.spec is not None:
        parser.error('give either SPEC or --render FILE, not both')
    if source is None:
        parser.error('nothing to do: give a SPEC, --render FILE or --list')
    if args.output is None and (args.render is not None or args.png is None):
        parser.error('-o/--output is required' + (' with --render' if args.render else ''))
    if args.render is not None and args.output.suffix.lower() != '.png':
        parser.error(f'-o {args.output}: --render writes a PNG; name it .png')
    for picture in (args.png, args.output if args.render is not None else None):
        if picture is not None:
            _check_not_overwriting(parser, picture, [source, args.output])
    try:
        terrain = load_terrain_arg(source, start=args.start, goal_x=args.goal_x, seed=args.seed)
        if args.start is not None or args.goal_x is not None:
            check_walk(terrain)  # an override stored in the file must make sense
        if args.render is not None:
            print(_render(terrain, args.output, complexity=args.png is None))
            if args.png is not None:
                print(_render(terrain, args.png, complexity=True))
            return 0
        if args.output is not None:
            if args.output.suffix.lower() not in ('.yaml', '.yml'):
                parser.error(f'-o {args.output}: a terrain file must end in .yaml')
            print(save_terrain(terrain, args.output))
        if args.png is not None:
            print(_render(terrain, args.png, complexity=True))
    except (ValueError, OSError) as error:  # TerrainError is a ValueError
        parser.error(str(error))
    return 0


if __name__ == '__main__':
    sys.exit(main())
