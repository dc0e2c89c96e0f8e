"""QoS profiles of the workspace's topics, as functions returning ``rclpy.qos.QoSProfile``.

rclpy is imported inside each function, so this module imports where rclpy does not.

* :func:`latched_qos` -- maps, markers, ``/robot_description``: reliable, transient local,
  keep last 1, so that a node started late still receives the one current value.
* :func:`step_qos` -- the step loop (leg state, admissible actions, decisions, outcomes,
  footholds): reliable, transient local, keep last 10.  Transient local so that a node that
  is restarted mid-walk (the learner, say) receives the current stance and resumes; every
  message carries the stance's stamp and ``step``, so consumers drop what does not answer
  the current stance.
* :func:`sensor_qos` -- ``/hexapod/odom`` and ``/hexapod/joint_states``: reliable, volatile,
  keep last 10 (reliable keeps ``ros2 topic echo`` and rosbag defaults compatible).

A volatile subscription matches a transient-local publisher, so a subscriber that does not
care about the latched value can use :func:`step_qos` on any topic; a transient-local
subscription needs a transient-local publisher.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from hexapod_msgs_py.names import topic_spec

if TYPE_CHECKING:
    from rclpy.qos import QoSProfile


def latched_qos() -> QoSProfile:
    """Return reliable, transient-local, keep-last-1: the latched value of a map or model."""
    from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy
    return QoSProfile(
        history=HistoryPolicy.KEEP_LAST, depth=1,
        reliability=ReliabilityPolicy.RELIABLE, durability=DurabilityPolicy.TRANSIENT_LOCAL)


def step_qos() -> QoSProfile:
    """Return reliable, transient-local, keep-last-10: the messages of the step loop."""
    from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy
    return QoSProfile(
        history=HistoryPolicy.KEEP_LAST, depth=10,
        reliability=ReliabilityPolicy.RELIABLE, durability=DurabilityPolicy.TRANSIENT_LOCAL)


def sensor_qos() -> QoSProfile:
    """Return reliable, volatile, keep-last-10: odometry and joint states."""
    from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy
    return QoSProfile(
        history=HistoryPolicy.KEEP_LAST, depth=10,
        reliability=ReliabilityPolicy.RELIABLE, durability=DurabilityPolicy.VOLATILE)


_BY_KIND = {'latched': latched_qos, 'step': step_qos, 'sensor': sensor_qos}


def qos_for_topic(topic: str) -> QoSProfile:
    """Return the QoS profile the wire table prescribes for ``topic`` (ValueError if unknown)."""
    return _BY_KIND[topic_spec(topic).qos]()
