"""QoS profiles of the workspace's topics, as functions returning ``rclpy.qos.QoSProfile``.

rclpy is imported inside each function, so this module imports where rclpy does not.

* :func:`latched_qos` -- maps, markers, ``/robot_description``: reliable, transient local,
  keep last 1, so that a node started late still receives the one current value.
* :func:`state_qos` -- the publishers of the state of the current stance (leg state,
  footholds, admissible actions): reliable, transient local, keep last 1.  A late or
  restarted subscriber (a learner restarted mid-walk, ``ros2 topic echo --once``) receives
  the current stance and nothing older: what the restart needs, and what a user expects to
  see.  Their subscribers keep 10 (:func:`qos_for_topic`), so that a burst of stances is
  queued, not cut; the replay to a late one is bounded by the publisher's 1.
* :func:`step_qos` -- the events of the step loop (decisions, outcomes): reliable, transient
  local, keep last 10 for the subscribers; their publishers keep only the latest
  (:func:`publisher_qos`), like the state topics, so ``ros2 topic echo --once
  /hexapod/step_outcome`` prints the current ``next_step`` / ``next_stamp_ns`` and not the
  oldest of ten.  The latest outcome names the stance to resume from, which is all a
  restart needs; the launcher's monitor and recorder subscribe before the walk starts.
  Every message carries the stance's stamp and ``step``, so consumers drop what does not
  answer the current stance.
* :func:`sensor_qos` -- ``/hexapod/odom``, ``/hexapod/joint_states`` and
  ``/hexapod/joint_trajectory``: reliable, volatile, keep last 10 (reliable keeps
  ``ros2 topic echo``, rosbag and joint_trajectory_controller defaults compatible).
* :func:`tf_qos` -- ``/tf``: reliable, volatile, keep last 100, as tf2's broadcasters;
  ``/tf_static`` is latched, as tf2's static broadcaster.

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


def state_qos() -> QoSProfile:
    """Return reliable, transient-local, keep-last-1: only the current stance replays."""
    return latched_qos()


def publisher_qos(topic: str) -> QoSProfile:
    """Return the profile the publishers of ``topic`` use (ValueError if unknown).

    The same as :func:`qos_for_topic` except for the state and step topics, whose
    publishers keep only the current stance's message (:func:`state_qos`): a late
    subscriber gets the current value, never a stale one first.
    """
    return state_qos() if topic_spec(topic).qos in ('state', 'step') else qos_for_topic(topic)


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


def tf_qos() -> QoSProfile:
    """Return reliable, volatile, keep-last-100: tf2's ``/tf`` profile."""
    from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy
    return QoSProfile(
        history=HistoryPolicy.KEEP_LAST, depth=100,
        reliability=ReliabilityPolicy.RELIABLE, durability=DurabilityPolicy.VOLATILE)


#: The subscription profile of each kind (a state topic's subscribers queue like the step loop).
_BY_KIND = {'latched': latched_qos, 'state': step_qos, 'step': step_qos, 'sensor': sensor_qos,
            'tf': tf_qos}


def qos_for_topic(topic: str) -> QoSProfile:
    """Return the QoS profile to subscribe to ``topic`` with (ValueError if unknown).

    Publishers use :func:`publisher_qos`, the same profile but for the state topics.
    """
    return _BY_KIND[topic_spec(topic).qos]()
