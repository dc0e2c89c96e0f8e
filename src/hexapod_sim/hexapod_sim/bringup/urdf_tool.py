"""Console script ``hexapod_urdf``: print the URDF of a geometry file (``> hexapod.urdf``)."""

from __future__ import annotations

import argparse
from pathlib import Path
import sys
from typing import Sequence

from hexapod_planner.geometry import GeometryError, load_geometry
from ..physics.urdf import urdf_string


def build_parser() -> argparse.ArgumentParser:
    """Return the command-line parser of ``hexapod_urdf``."""
    parser = argparse.ArgumentParser(
        prog='hexapod_urdf',
        description='Print the hexapod URDF generated from the shared geometry.')
    parser.add_argument('--geometry', default='', metavar='FILE',
                        help='geometry YAML (plain keys or a ROS 2 param file with a geometry '
                             'section); default: the built-in geometry')
    parser.add_argument('-o', '--output', default='', metavar='FILE',
                        help='write to FILE instead of standard output')
    parser.add_argument('--name', default='hexapod', help='robot name in the URDF')
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Print (or write) the URDF; exit status 2 on a bad geometry file."""
    args = build_parser().parse_args(argv)
    try:
        geometry = load_geometry(args.geometry or None)
    except GeometryError as error:
        print(f'hexapod_urdf: {error}', file=sys.stderr)
        return 2
    text = urdf_string(geometry, name=args.name)
    if args.output:
        Path(args.output).write_text(text)
    else:
        sys.stdout.write(text)
    return 0


if __name__ == '__main__':
    sys.exit(main())
