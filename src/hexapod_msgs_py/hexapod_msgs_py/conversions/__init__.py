"""``to_msg``/``from_msg`` between the domain values and standard ROS messages, no node needed.

One module per kind of message: :mod:`.stamps` (Time, Header), :mod:`.diagnostics`
(LegState, GaitDecision, StepOutcome, admissible actions as DiagnosticArray),
:mod:`.geometry` (footholds as PoseArray, Odometry), :mod:`.grids` (OccupancyGrid and the
32FC1 elevation Image), :mod:`.markers` (mines as MarkerArray), :mod:`.paths` (the route as
Path).  Every ``to_msg`` validates
its input and every ``from_msg`` its message with :mod:`hexapod_msgs_py.validation`,
raising ``ValueError`` that names the field and the value.
"""

from hexapod_msgs_py.conversions.diagnostics import (
    admissible_actions_from_msg, admissible_actions_to_msg, ADMISSIBLE_STATUS,
    DECISION_STATUS, gait_decision_from_msg, gait_decision_to_msg, leg_state_from_msg,
    leg_state_to_msg, OUTCOME_STATUS, step_outcome_from_msg, step_outcome_to_msg)
from hexapod_msgs_py.conversions.geometry import (
    BodyOdometry, footholds_from_msg, footholds_to_msg, odometry_from_msg, odometry_to_msg,
    quaternion_to_yaw, yaw_to_quaternion)
from hexapod_msgs_py.conversions.grids import (
    ELEVATION_ENCODING, elevation_from_msg, elevation_to_msg, GridMap,
    occupancy_grid_from_msg, occupancy_grid_to_msg)
from hexapod_msgs_py.conversions.markers import (
    mines_from_msg, MINES_NAMESPACE, mines_to_msg)
from hexapod_msgs_py.conversions.paths import route_from_msg, route_to_msg
from hexapod_msgs_py.conversions.stamps import header_to_msg, stamp_from_msg, stamp_to_msg

__all__ = [
    'ADMISSIBLE_STATUS', 'admissible_actions_from_msg', 'admissible_actions_to_msg',
    'BodyOdometry', 'DECISION_STATUS', 'ELEVATION_ENCODING', 'elevation_from_msg',
    'elevation_to_msg', 'footholds_from_msg', 'footholds_to_msg', 'gait_decision_from_msg',
    'gait_decision_to_msg', 'GridMap', 'header_to_msg', 'leg_state_from_msg',
    'leg_state_to_msg', 'MINES_NAMESPACE', 'mines_from_msg', 'mines_to_msg',
    'occupancy_grid_from_msg', 'occupancy_grid_to_msg', 'odometry_from_msg', 'odometry_to_msg',
    'OUTCOME_STATUS', 'quaternion_to_yaw', 'route_from_msg', 'route_to_msg',
    'stamp_from_msg', 'stamp_to_msg',
    'step_outcome_from_msg', 'step_outcome_to_msg', 'yaw_to_quaternion',
]
