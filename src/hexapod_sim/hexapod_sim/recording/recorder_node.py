"""The recorder node: every topic of the graph into one MCAP file (``hexapod_record``).

A thin adapter over :class:`hexapod_msgs_py.bag.BagWriter`.  It looks at the graph every
``discovery_period`` seconds and subscribes to each new topic with a raw subscription (the
CDR bytes as they came over the wire, nothing re-encoded) and the reliability and durability
its publishers offer, so the latched maps are recorded even when they were published before
the recorder joined.  Where ``tf2_msgs`` is not installed (the pip environment), no node can
publish ``/tf``; the recorder then writes the same transforms the sim would publish
(:mod:`hexapod_sim.physics.frames`: ``map -> odom -> base_link`` from the odometry, the
legs' links from the URDF on ``/robot_description`` and the joint states) as
``tf2_msgs/msg/TFMessage`` records on ``/tf`` and ``/tf_static``, so Foxglove shows the
robot either way.  The launcher runs it in its own process (``hexapod_launch`` records to
``report/walk.mcap`` unless ``--no-record``); ``ros2 run hexapod_sim hexapod_record`` runs
it alone.
"""

from __future__ import annotations

import threading
import time
from typing import Any, Sequence

from rclpy.node import Node
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
from rclpy.serialization import deserialize_message

from hexapod_msgs_py import names
from hexapod_msgs_py.bag import BagWriter, ChannelQos
from hexapod_msgs_py.conversions.transforms import (TF_MESSAGE_TYPE, tf_messages_available,
                                                    transforms_to_dict)
from hexapod_msgs_py.echo import choose_qos, import_message_type
from hexapod_msgs_py.node_tools import declare_params, Param, param_values, run_node
from ..physics.frames import body_transform, stance_transforms, UrdfTree

PARAMS = (
    Param('path', 'walk.mcap', 'the MCAP file to write (replaced when the recorder stops)'),
    Param('discovery_period', 0.2, 'seconds between two looks for new topics',
          minimum=0.01, maximum=10.0),
)
#: Subscription depth: deep enough that a burst of a step's messages is not cut.
DEPTH = 100


def _channel_qos(profile: QoSProfile, depth: int) -> ChannelQos:
    return ChannelQos(
        reliability='reliable' if profile.reliability == ReliabilityPolicy.RELIABLE
        else 'best_effort',
        durability='transient_local' if profile.durability == DurabilityPolicy.TRANSIENT_LOCAL
        else 'volatile', depth=depth)


def _type_hash(publishers: list) -> str:
    """Return the ``RIHS01_...`` type hash the publishers advertise ('' if none does)."""
    for info in publishers:
        value = str(getattr(info, 'topic_type_hash', '') or '')
        if value.startswith('RIHS'):
            return value
    return ''


class RecorderNode(Node):
    """Subscribes to every topic it discovers and writes what arrives into an MCAP file."""

    def __init__(self, **kwargs: Any) -> None:
        """Open the bag and start looking for topics."""
        super().__init__('hexapod_recorder', **kwargs)
        declare_params(self, PARAMS)
        self.values = param_values(self, PARAMS)
        self.lock = threading.Lock()
        self.writer = BagWriter(self.values['path'])
        self.subscriptions_by_topic: dict[str, Any] = {}
        self.skipped: set[str] = set()
        self.synthesize_tf = not tf_messages_available()
        self._tree: UrdfTree | None = None
        #: Odometry and joint states by stance stamp, until both of a stance are in.
        self._stance: dict[int, dict[str, Any]] = {}
        if self.synthesize_tf:
            for topic in (names.TF_TOPIC, names.TF_STATIC_TOPIC):
                self.writer.add_topic(topic, TF_MESSAGE_TYPE, _channel_qos(
                    qos_for_tf(topic), 1 if topic == names.TF_STATIC_TOPIC else DEPTH))
        self.create_timer(self.values['discovery_period'], self._discover)
        self.get_logger().info(f'recording every topic into {self.writer.path}'
                               + (' (TF derived from odometry, URDF and joint states: '
                                  'tf2_msgs is not installed)' if self.synthesize_tf else ''))

    def _discover(self) -> None:
        for topic, types in self.get_topic_names_and_types():
            if topic in self.subscriptions_by_topic or topic in self.skipped:
                continue
            publishers = self.get_publishers_info_by_topic(topic)
            if not publishers:
                continue  # only subscribers so far: wait for a publisher and its QoS
            if len(types) != 1:
                self._skip(topic, f'more than one type ({", ".join(types)})')
                continue
            try:
                message_class = import_message_type(types[0])
                qos, _ = choose_qos([info.qos_profile for info in publishers])
                qos.depth = max(qos.depth, DEPTH)
                with self.lock:
                    self.writer.add_topic(topic, types[0], _channel_qos(qos, min(
                        [p.qos_profile.depth for p in publishers] or [DEPTH])),
                        type_hash=_type_hash(publishers))
            except (ValueError, FileNotFoundError) as error:
                self._skip(topic, str(error))
                continue
            self.subscriptions_by_topic[topic] = self.create_subscription(
                message_class, topic, lambda data, t=topic, c=message_class: self._on(t, c, data),
                qos, raw=True)

    def records(self, topic: str) -> bool:
        """Return whether ``topic`` is subscribed and matched to at least one publisher."""
        subscription = self.subscriptions_by_topic.get(topic)
        return subscription is not None and subscription.get_publisher_count() > 0

    def _skip(self, topic: str, reason: str) -> None:
        self.skipped.add(topic)
        self.get_logger().warning(f'not recording {topic}: {reason}')

    def _on(self, topic: str, message_class: type, data: bytes) -> None:
        now = time.time_ns()
        with self.lock:
            if self.writer.closed:
                return
            self.writer.write(topic, data, log_time_ns=now)
            if self.synthesize_tf:
                self._derive_tf(topic, message_class, data, now)

    def _derive_tf(self, topic: str, message_class: type, data: bytes, now: int) -> None:
        """Write the TF records the sim would publish, from the messages it does publish."""
        if topic == names.ROBOT_DESCRIPTION_TOPIC:
            try:
                self._tree = UrdfTree.parse(deserialize_message(data, message_class).data)
            except ValueError as error:
                self.get_logger().error(f'no TF from {topic}: {error}')
                return
            self.writer.write_dict(names.TF_STATIC_TOPIC, transforms_to_dict(
                self._tree.static_transforms(), stamp_ns=now), log_time_ns=now)
            for stamp in sorted(self._stance):  # stances that came before the URDF
                self._stance_tf(stamp, now)
        elif topic in (names.ODOM_TOPIC, names.JOINT_STATES_TOPIC):
            # The odometry and the joint states of one stance share its stamp; they may
            # arrive in either order.
            msg = deserialize_message(data, message_class)
            stamp = msg.header.stamp.sec * 1_000_000_000 + msg.header.stamp.nanosec
            self._stance.setdefault(stamp, {})[topic] = msg
            for old in sorted(self._stance)[:-8]:
                del self._stance[old]
            self._stance_tf(stamp, now)

    def _stance_tf(self, stamp: int, now: int) -> None:
        """Write the TF of the stance ``stamp`` once its odometry, joints and the URDF are in."""
        pair = self._stance.get(stamp, {})
        if self._tree is None or len(pair) < 2:
            return
        del self._stance[stamp]
        pose, joints = pair[names.ODOM_TOPIC].pose.pose, pair[names.JOINT_STATES_TOPIC]
        body = body_transform(pose.position.x, pose.position.y, pose.position.z,
                              (pose.orientation.x, pose.orientation.y,
                               pose.orientation.z, pose.orientation.w))
        try:
            transforms = stance_transforms(self._tree, body, joints.name, joints.position)
        except KeyError as error:
            self.get_logger().error(f'no TF for a joint state without joint {error}')
            return
        self.writer.write_dict(names.TF_TOPIC, transforms_to_dict(transforms, stamp_ns=stamp),
                               log_time_ns=now)

    def close(self) -> str:
        """Finish the file; log and return a one-line summary of what was recorded."""
        with self.lock:
            if self.writer.closed:
                return ''
            path = self.writer.close()
            counts = dict(self.writer.counts)
        summary = f'recorded {sum(counts.values())} messages on {len(counts)} topics into {path}'
        self.get_logger().info(summary)
        return summary


def attach_recorder(executor: Any, context: Any, path: str) -> RecorderNode:
    """Return a recorder writing ``path``, added to ``executor`` (the launcher's hook)."""
    from rclpy.parameter import Parameter

    node = RecorderNode(context=context, parameter_overrides=[Parameter('path', value=path)])
    executor.add_node(node)
    return node


def qos_for_tf(topic: str) -> QoSProfile:
    """Return the QoS of ``/tf`` or ``/tf_static`` (the wire table's)."""
    from hexapod_msgs_py.qos import qos_for_topic
    return qos_for_topic(topic)


def main(args: Sequence[str] | None = None) -> int:
    """Run the recorder alone (``ros2 run hexapod_sim hexapod_record --ros-args -p path:=...``)."""
    return run_node(RecorderNode, args, name='hexapod_record', description=__doc__, params=PARAMS)


if __name__ == '__main__':
    raise SystemExit(main())
