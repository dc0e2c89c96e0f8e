"""Plain domain values that cross the wire, independent of rclpy.

These are what the cores produce and consume; :mod:`hexapod_msgs_py.conversions` turns
them into standard ROS messages and back.  Every value of the step loop carries ``step``,
the index of the stance it belongs to (the sim counts stances from 0), and ``stamp_ns``,
the time of that stance; a consumer acts on a message only if both match the current stance.
"""

from __future__ import annotations

from dataclasses import dataclass, field

Point3 = tuple[float, float, float]

#: Methods that may make a gait decision; ``ros2 topic echo`` shows the name as it is.
METHODS: tuple[str, ...] = ('heuristic', 'tmap', 'qlearning', 'composed', 'tripod', 'random',
                            'oracle')


@dataclass(frozen=True)
class LegState:
    """The 12-D state of the source for one stance: ``p`` and ``r`` per leg, in leg order.

    ``p[i]``: the largest next step leg ``i`` can make onto a safe foothold, metres (0 if none).
    ``r[i]``: where foot ``i`` sits in its leg workspace, 0 = front limit, 1 = back limit.
    """

    step: int
    stamp_ns: int
    p: tuple[float, ...]
    r: tuple[float, ...]
    #: The stance the state describes: six feet in the ``map`` frame (leg order), or empty.
    feet: tuple[Point3, ...] = ()
    #: The body pose ``(x, y, yaw)`` in the ``map`` frame, or None.
    body: tuple[float, float, float] | None = None


@dataclass(frozen=True)
class GaitDecision:
    """Which legs lift, where they land, and who decided; answers the stance ``step``."""

    step: int
    stamp_ns: int
    lift: tuple[bool, ...]
    #: Target footholds in the ``map`` frame, six points in leg order (a stance leg's is its
    #: current foot position).
    targets: tuple[Point3, ...]
    #: Forward body distance ``l`` the model predicts for the step, metres.
    body_advance: float
    method: str
    #: Predicted minimal static stability margin during the body shift, metres.
    margin: float = 0.0


@dataclass(frozen=True)
class StepOutcome:
    """What happened when the undercarriage executed (or refused) the decision for ``step``."""

    step: int
    stamp_ns: int
    executed: bool
    #: Empty when executed; otherwise why the decision was refused (interlock, stale, ...).
    reason: str
    body_advance: float
    predicted_advance: float
    #: Measured minimal stability margin from actual contacts, metres.
    margin: float
    #: Actual foot positions in the ``map`` frame after the step, leg order.
    feet: tuple[Point3, ...]
    forbidden_contact: bool = False
    reached_goal: bool = False
    deadlock: bool = False
    extras: dict[str, str] = field(default_factory=dict)


@dataclass(frozen=True)
class AdmissibleActions:
    """The actions found safe for the stance ``step``, each with its predicted body advance."""

    step: int
    stamp_ns: int
    #: ``(action_index, predicted_advance)`` pairs: the action index as in
    #: :mod:`hexapod_msgs_py.legs` and the forward body distance ``l`` it would give, metres.
    #: Empty when no action is safe (a deadlock).
    actions: tuple[tuple[int, float], ...]


@dataclass(frozen=True)
class FrameTransform:
    """One TF transform parent -> child: translation (m) and rotation quaternion (x, y, z, w)."""

    parent: str
    child: str
    translation: Point3
    rotation: tuple[float, float, float, float]
