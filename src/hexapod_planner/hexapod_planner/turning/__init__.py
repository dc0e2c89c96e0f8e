"""Turning in place: statically stable steps that turn the body about its centre.

The straight walk keeps each foot on its track, so it cannot change the heading.  A turn is a
sequence of :class:`TurnStep`: a set of legs lifts (at least three stay down, with the
stability margin of the straight walk), the body rotates about its centre while they swing,
and each swing foot lands on a foothold of the same :class:`~.footholds.FootholdMap` the
walking model uses, inside its 2-D leg workspace (:meth:`~.geometry.Geometry.turn_workspace`)
of the body's new pose and within the step height of where it lifted.  The stance feet stay
inside their workspaces during the whole rotation; that is checked exactly over the arc each
stance foot describes in the body frame (a foot can leave a rectangle between two poses that
both hold it), and the stability margin is checked at poses no more than a degree apart
(with the centre of mass at the body centre, as the walking model takes it, a pure rotation
keeps the margin; the poses matter where the interlock starts from a measured pose a few
millimetres off the planned centre).

:func:`plan_turn` searches these steps depth first, greedily (the largest rotation first,
each swing foot where it allows the most further rotation, landing on its final foothold as
soon as that holds for the rest of the turn; then a gentler stride, then steps that only
move feet) and backtracks on a dead end: the short way round with steps of at most
:data:`MAX_ROTATION`, then with steps as large as the workspace allows, then the long way
round; a leg whose workspace holds no foothold over more headings than one step can cross
rules a variant out before its search.  The turn ends in the stance the walking model of the
new heading starts from, so the next straight segment starts from it:
``WalkingModel(terrain, geometry, start=Pose2D(x, y, target_yaw)).initial_state()``.

Modules: :mod:`.steps` (:class:`TurnStep`, :class:`TurnError`), :mod:`.sweep` (frames, the
workspace over the arc, the margin at each pose) and :mod:`.search` (:func:`plan_turn`).
"""

from .search import FULL_ROTATION, MAX_ROTATION, plan_turn, START_TOLERANCE
from .steps import Point3, TurnError, TurnStep
from .sweep import (MARGIN_SAMPLE_ANGLE, MARGIN_SAMPLE_DISTANCE, sweep_excess, to_body, to_map,
                    TOLERANCE, turn_margin, turn_poses, workspace_excess)

__all__ = ['TurnError', 'TurnStep', 'plan_turn', 'sweep_excess', 'to_body', 'to_map',
           'turn_margin', 'turn_poses', 'workspace_excess', 'Point3', 'FULL_ROTATION',
           'MAX_ROTATION', 'START_TOLERANCE', 'MARGIN_SAMPLE_ANGLE', 'MARGIN_SAMPLE_DISTANCE',
           'TOLERANCE']
