"""The measured outcome of one step, the same dataclass for every backend.

:class:`SimOutcome` holds everything a backend measured; :meth:`SimOutcome.to_step_outcome`
maps it onto the wire contract :class:`hexapod_msgs_py.domain.StepOutcome`, putting the
fields that contract has no slot for into its ``extras`` (string values, as on the wire).
"""

from __future__ import annotations

from dataclasses import dataclass, field
import json
import math

from hexapod_msgs_py.domain import Point3, StepOutcome

Cell = tuple[int, int]


@dataclass(frozen=True)
class SimOutcome:
    """What happened when a backend executed (or refused) one gait decision."""

    #: The stance index and stamp of the decision answered.
    step: int
    stamp_ns: int
    executed: bool
    #: Empty when executed; otherwise why the decision was refused.
    reason: str
    #: Measured forward body distance along the walking direction, metres.
    body_advance: float
    #: The decision's (the model's) predicted body advance, metres.
    predicted_advance: float
    #: Smallest stability margin measured from the actual contacts during the step, metres.
    margin: float
    #: The model's predicted smallest margin of the stance feet during the shift, metres.
    predicted_margin: float
    #: Actual foot ground-contact points after the step, map frame, leg order.
    feet: tuple[Point3, ...]
    #: Body centre after the step (map frame) and its roll, pitch, yaw (radians).
    body_position: Point3
    body_rpy: Point3
    #: Body displacement during the step, map frame, metres.
    body_displacement: Point3
    #: Per leg, the (row, col) cells the foot touched during the step.
    touched_cells: tuple[tuple[Cell, ...], ...]
    #: Whether any foot, leg or the body touched a mine or a non-SAFE cell.
    forbidden_contact: bool = False
    mine_contact: bool = False
    #: Whether any link other than a foot touched the ground (belly or shin contact).
    body_contact: bool = False
    #: Readable descriptions of the forbidden, mine and body contacts.
    contact_events: tuple[str, ...] = ()
    #: IK or joint-limit failures met while driving the legs.
    ik_failures: tuple[str, ...] = ()
    #: Per leg, the horizontal distance of the foot from its target after the step, metres.
    foot_errors: tuple[float, ...] = ()
    reached_goal: bool = False
    deadlock: bool = False
    #: Which check refused the decision ('' when executed), see the interlock.
    refused_by: str = ''
    #: Simulated and wall-clock seconds the step took.
    sim_time: float = 0.0
    wall_time: float = 0.0
    backend: str = ''
    extras: dict[str, str] = field(default_factory=dict)

    @property
    def advance_error(self) -> float:
        """Measured minus predicted body advance, metres (0 when not executed)."""
        return self.body_advance - self.predicted_advance if self.executed else 0.0

    def to_step_outcome(self) -> StepOutcome:
        """Return the wire contract value, with the sim-only fields in ``extras``."""
        extras = {
            'backend': self.backend,
            'advance_error': _fmt(self.advance_error),
            'predicted_margin': _fmt(self.predicted_margin),
            'body_position': _fmt_point(self.body_position),
            'body_rpy': _fmt_point(self.body_rpy),
            'body_displacement': _fmt_point(self.body_displacement),
            'mine_contact': str(self.mine_contact).lower(),
            'body_contact': str(self.body_contact).lower(),
            'touched_cells': json.dumps([[list(cell) for cell in cells]
                                         for cells in self.touched_cells]),
            'sim_time': _fmt(self.sim_time),
            'wall_time': _fmt(self.wall_time),
        }
        if self.contact_events:
            extras['contact_events'] = '; '.join(self.contact_events)
        if self.ik_failures:
            extras['ik_failures'] = '; '.join(self.ik_failures)
        if self.foot_errors:
            extras['foot_errors'] = ','.join(_fmt(e) for e in self.foot_errors)
        if self.refused_by:
            extras['refused_by'] = self.refused_by
        extras.update(self.extras)
        return StepOutcome(step=self.step, stamp_ns=self.stamp_ns, executed=self.executed,
                           reason=self.reason, body_advance=self.body_advance,
                           predicted_advance=self.predicted_advance, margin=self.margin,
                           feet=self.feet, forbidden_contact=self.forbidden_contact,
                           reached_goal=self.reached_goal, deadlock=self.deadlock,
                           extras=extras)


def _fmt(value: float) -> str:
    return str(float(value)) if not math.isfinite(value) else f'{value:.6f}'


def _fmt_point(point: Point3) -> str:
    return ','.join(_fmt(v) for v in point)
