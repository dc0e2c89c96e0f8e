"""Step-execution backends behind one interface: kinematic (the model) and PyBullet (physics).

A backend holds one robot on one terrain.  ``reset(state)`` puts it in a model stance;
``execute(decision)`` runs the safety interlock and then one gait decision, and returns a
:class:`~hexapod_sim.execution.outcome.SimOutcome` with what was measured.  Both backends
fill every field of the outcome, so the caller (the sim node, the benchmark, the learner's
checks) never needs to know which one runs:

* :class:`KinematicBackend` applies the decision exactly as the walking model assumes: the
  stance feet stay, the swing feet land on their targets, the body shifts by the predicted
  advance.  No physics, thousands of steps per second.
* :class:`PyBulletBackend` builds the URDF on the terrain's heightfield and drives the legs
  by IK along the swing trajectory while the stance legs carry the body forward, with
  position-controlled joints, lets the robot settle, and measures feet, body, contacts and
  margin from the physics.

Turning in place: ``execute_turn_step(step)`` runs one
:class:`~hexapod_planner.turning.TurnStep` the same way (interlock first, then the swing
legs land on their targets while the body rotates about its centre on the stance legs), and
``set_model(model)`` switches to the next straight segment's walking model keeping the
physical stance, so that :meth:`Backend.model_state` then snaps the stance to that model.

``make_backend('kinematic' | 'pybullet', model, **options)`` picks one by name.

The shared interface lives in :mod:`.backend_base`, the backends in :mod:`.kinematic_backend`
and :mod:`.pybullet_backend`; this module names them and keeps the old imports working.
"""

from __future__ import annotations

from hexapod_planner.model import WalkingModel
from .backend_base import Backend
from .kinematic_backend import KinematicBackend
from .pybullet_backend import PyBulletBackend

__all__ = ['BACKENDS', 'Backend', 'KinematicBackend', 'make_backend', 'PyBulletBackend']

#: Names accepted by :func:`make_backend`.
BACKENDS: tuple[str, ...] = ('kinematic', 'pybullet')


def make_backend(name: str, model: WalkingModel, **options) -> Backend:
    """Return a backend by name ('kinematic' or 'pybullet') with its keyword options."""
    if name == 'kinematic':
        options.pop('gui', None)
        for key in ('step_duration', 'lift_height', 'settle_duration'):
            options.pop(key, None)
        return KinematicBackend(model, **options)
    if name == 'pybullet':
        return PyBulletBackend(model, **options)
    raise ValueError(f'unknown backend {name!r}; expected one of {", ".join(BACKENDS)}')
