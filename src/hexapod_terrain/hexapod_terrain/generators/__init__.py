"""Seeded terrain generators, one module per family, the registry and the spec parser.

Every generator is a pure function of its keyword arguments: the same ``seed`` gives the same
terrain (numpy ``Generator``).  Each returns a terrain of ``length`` (x) by ``width`` (y)
metres with its origin at (0, 0), the start pose 0.45 m inside the left edge at mid-width
facing +x, and the goal line 0.45 m inside the right edge.  The robot's whole footprint
around the start pose, plus :data:`START_CLEARANCE`, is SAFE and flat; no feature touches
the band of :data:`GOAL_BAND` either side of the goal line.

With ``passable`` set (the default), a feature that would leave a stretch longer than
:data:`~hexapod_terrain.footholds.MAX_FOOTHOLD_SPACING` without a foothold on one of the
two foot tracks of a straight walk is drawn again elsewhere, so that the walking model can
cross the terrain; the metadata records how many were moved.

Specs, as given to ``--terrain`` or ``hexapod_terrain_gen``: ``'minefield'``,
``'minefield:seed=3,density=2.0,radius=0.04'``, ``'mixed'``, ``'flat:length=3'``.  A seed in
the spec wins over the ``seed`` keyword of :func:`generate` (it is the more specific one).

Modules: :mod:`.registry` (``GENERATORS`` by spec name), :mod:`.spec` (``parse_spec``,
``generate``, ``load_terrain_arg``), :mod:`.canvas` and :mod:`.features` (what the families
share), and one module per family or kind: :mod:`.basic` (flat, rough, minefield, holes),
:mod:`.stones`, :mod:`.mixed` (the default course), :mod:`.routes` (dense_minefield,
mine_band), :mod:`.ditches`, :mod:`.clusters`.  The tools' ``--terrain`` options live in
:mod:`hexapod_terrain.tools.terrain_args`; the names below stay importable from here.
"""

from __future__ import annotations

from typing import Any

# The family modules register themselves on import.
from .basic import flat, holes, minefield, rough
from .canvas import (ATTEMPTS_PER_FEATURE, DEFAULT_LENGTH, DEFAULT_RESOLUTION, DEFAULT_SEED,
                     DEFAULT_WIDTH, EDGE_INSET, GOAL_BAND, ROUGH_RAMP, START_CLEARANCE)
from .clusters import track_mine_clusters
from .ditches import staggered_ditches
from .mixed import MIXED_BLOCK_AT, mixed_course, MIXED_DITCH_STRETCH, MIXED_SECTION_ENDS
from .registry import describe_generators, Generator, generator_parameters, GENERATORS
from .routes import dense_minefield, mine_band, ROUTE_FAMILIES
from .spec import generate, load_terrain_arg, parse_spec
from .stones import stepping_stones
from ..files import default_terrain_path

#: The families in the order --list shows them and the safety audit's sweep takes them.
FAMILIES = ('flat', 'rough', 'minefield', 'holes', 'stones', 'mixed', 'dense_minefield',
            'mine_band', 'ditches', 'clusters')
assert set(FAMILIES) == set(GENERATORS), 'a family module is not listed in FAMILIES'
GENERATORS.update({name: GENERATORS.pop(name) for name in FAMILIES})

#: The tools' options, importable from here as before (looked up on first use: the tools
#: module imports this package).
_TOOL_OPTIONS = ('add_terrain_arguments', 'pose_argument', 'terrain_from_args')

__all__ = [
    'ATTEMPTS_PER_FEATURE', 'DEFAULT_LENGTH', 'DEFAULT_RESOLUTION', 'DEFAULT_SEED',
    'DEFAULT_WIDTH', 'EDGE_INSET', 'GOAL_BAND', 'ROUGH_RAMP', 'START_CLEARANCE',
    'MIXED_BLOCK_AT', 'MIXED_DITCH_STRETCH', 'MIXED_SECTION_ENDS', 'ROUTE_FAMILIES',
    'FAMILIES', 'Generator', 'GENERATORS', 'describe_generators', 'generator_parameters',
    'generate', 'load_terrain_arg', 'parse_spec', 'default_terrain_path',
    'flat', 'rough', 'minefield', 'holes', 'stepping_stones', 'mixed_course',
    'dense_minefield', 'mine_band', 'staggered_ditches', 'track_mine_clusters',
    *_TOOL_OPTIONS,
]


def __getattr__(name: str) -> Any:
    """Return one of the tools' terrain options, which live in the tools' own module."""
    if name in _TOOL_OPTIONS:
        from ..tools import terrain_args
        return getattr(terrain_args, name)
    raise AttributeError(f'module {__name__!r} has no attribute {name!r}')
