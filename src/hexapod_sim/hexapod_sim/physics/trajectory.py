"""The motion of one step in plain numpy: body shift and swing-foot trajectories.

A step runs over a phase ``s`` from 0 to 1.  The body moves from its start to its end
position on a minimum-jerk profile (zero velocity and acceleration at both ends) while the
stance feet stay where they are.  Each swing foot lifts straight up to ``lift_height``
above the higher of its old and new footholds during the first ``lift_fraction`` of the
step, travels horizontally, and lowers straight down onto the target during the last
``lift_fraction``: vertical lift-off and touch-down keep the pad from dragging over the
ground next to a foothold, which matters beside a mine.
"""

from __future__ import annotations

from dataclasses import dataclass
import math

import numpy as np


def minimum_jerk(u: np.ndarray | float) -> np.ndarray:
    """Return the minimum-jerk profile ``10u^3 - 15u^4 + 6u^5`` of ``u`` clipped to [0, 1]."""
    u = np.clip(u, 0.0, 1.0)
    return u * u * u * (10.0 + u * (-15.0 + 6.0 * u))


@dataclass(frozen=True)
class StepPlan:
    """Where the body and the feet are at every phase of one step (map frame, metres)."""

    #: Body centre at the start and the end of the step, (3,).
    body_start: np.ndarray
    body_end: np.ndarray
    #: Body yaw at the start and the end of the step, radians.
    yaw_start: float
    yaw_end: float
    #: Ground contact points of the feet at the start and the end, (6, 3).
    feet_start: np.ndarray
    feet_end: np.ndarray
    #: Which legs swing, (6,) bool.
    swing: np.ndarray
    lift_height: float
    #: Share of the step spent lifting, and again lowering, a swing foot.
    lift_fraction: float = 0.2

    def __post_init__(self) -> None:
        """Reject a lift fraction that leaves no time to travel."""
        if not 0.0 < self.lift_fraction < 0.5:
            raise ValueError(f'lift_fraction: expected 0 < f < 0.5, got {self.lift_fraction!r}')

    def body_at(self, phase: float) -> np.ndarray:
        """Return the body centre (3,) at ``phase``."""
        return self.body_start + (self.body_end - self.body_start) * float(minimum_jerk(phase))

    def yaw_at(self, phase: float) -> float:
        """Return the body yaw at ``phase`` (same profile as the shift)."""
        turn = math.remainder(self.yaw_end - self.yaw_start, math.tau)
        return self.yaw_start + turn * float(minimum_jerk(phase))

    def feet_at(self, phase: float) -> np.ndarray:
        """Return the ground contact points (6, 3) the feet should be at at ``phase``."""
        a = self.lift_fraction
        travel = float(minimum_jerk((phase - a) / (1.0 - 2.0 * a)))
        feet = self.feet_start.copy()
        if not self.swing.any():
            return feet
        start, end = self.feet_start[self.swing], self.feet_end[self.swing]
        top = np.maximum(start[:, 2], end[:, 2]) + self.lift_height
        moving = start + (end - start) * travel
        if phase < a:
            moving[:, 2] = start[:, 2] + (top - start[:, 2]) * float(minimum_jerk(phase / a))
        elif phase > 1.0 - a:
            moving[:, 2] = top + (end[:, 2] - top) * float(minimum_jerk((phase - 1.0 + a) / a))
        else:
            moving[:, 2] = top
        feet[self.swing] = moving
        return feet
