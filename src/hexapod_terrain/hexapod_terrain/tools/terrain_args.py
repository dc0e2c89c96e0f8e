"""The ``--terrain``, ``--seed``, ``--start`` and ``--goal-x`` options every tool shares."""

from __future__ import annotations

import argparse

from hexapod_msgs_py.arguments import finite_float
from ..generators import GENERATORS, load_terrain_arg
from ..grid import Pose2D, Terrain


def pose_argument(text: str) -> Pose2D:
    """Parse ``X,Y[,YAW]`` for argparse (an ArgumentTypeError carries the reason)."""
    try:
        return Pose2D.parse(text)
    except ValueError as error:
        # argparse names the option itself.
        raise argparse.ArgumentTypeError(str(error).removeprefix('--start: ')) from None


def add_terrain_arguments(parser: argparse.ArgumentParser, *,
                          default: str = '') -> argparse.ArgumentParser:
    """Add ``--terrain``, ``--seed``, ``--start`` and ``--goal-x`` to a tool's parser."""
    group = parser.add_argument_group('terrain')
    group.add_argument('--terrain', metavar='FILE_OR_SPEC', default=default,
                       help='map_server YAML file or generator spec such as '
                            "'minefield:density=2' (generators: "
                            f"{', '.join(GENERATORS)}); default: the shipped mixed course")
    group.add_argument('--seed', type=int, default=None,
                       help='seed of a generated terrain (a seed in the spec wins)')
    group.add_argument('--start', type=pose_argument, default=None, metavar='X,Y[,YAW]',
                       help="start pose in the map frame, overriding the terrain's")
    group.add_argument('--goal-x', type=finite_float, default=None, metavar='X',
                       help="goal line x in the map frame, overriding the terrain's")
    return parser


def terrain_from_args(args: argparse.Namespace, *,
                      parser: argparse.ArgumentParser | None = None) -> Terrain:
    """Return the terrain of parsed ``add_terrain_arguments`` options (errors via ``parser``)."""
    try:
        return load_terrain_arg(args.terrain or '', start=args.start, goal_x=args.goal_x,
                                seed=args.seed)
    except ValueError as error:  # TerrainError is a ValueError
        if parser is None:
            raise
        parser.error(str(error))
        raise  # parser.error exits; this keeps type checkers content
