"""What a turn in place is made of: its steps, and the error when there is none."""

from __future__ import annotations

from dataclasses import dataclass
import math

from hexapod_terrain.grid import Pose2D


Point3 = tuple[float, float, float]


@dataclass(frozen=True)
class TurnStep:
    """One step of a turn in place (map frame; legs in the order R1, L1, R2, L2, R3, L3)."""

    #: Leg indices that swing (sorted); the others carry the body.
    lifted: tuple[int, ...]
    body_before: Pose2D
    #: The body rotates about its centre: x and y as before.
    body_after: Pose2D
    feet_before: tuple[Point3, ...]
    feet_after: tuple[Point3, ...]
    #: Smallest static stability margin of the stance feet during the step, metres.
    margin: float

    @property
    def rotation(self) -> float:
        """Signed body rotation of the step (the short way round), radians."""
        return math.remainder(self.body_after.yaw - self.body_before.yaw, math.tau)


class TurnError(ValueError):
    """No safe, statically stable turn exists (message says why)."""
