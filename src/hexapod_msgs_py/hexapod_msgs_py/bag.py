"""An MCAP bag of ROS 2 messages: CDR data under ``ros2msg`` schemas, as rosbag2 writes it.

:class:`BagWriter` is the writing side, with no node (the recorder node is
:mod:`hexapod_sim.recording.recorder_node`): a channel per topic, the schema text
of its type (:func:`hexapod_msgs_py.schemas.message_definition`), and each message either
as the CDR bytes a subscription received (``rclpy`` raw subscriptions, or
``rclpy.serialization.serialize_message``) or as a dict that ``mcap_ros2`` encodes with the
schema (for a type whose Python package is not installed, e.g. ``tf2_msgs/msg/TFMessage``).
``mcap_ros2.writer.Writer`` has no way to take bytes that are already CDR (it encodes every
message itself, from a dict or an object), so the channels, schemas and messages go through
``mcap.writer.Writer`` and only dict messages through ``mcap_ros2``'s encoder.
Channels carry the ``offered_qos_profiles`` and ``topic_type_hash`` metadata rosbag2 reads,
so ``ros2 bag play`` re-publishes a latched topic latched, and the file ends with rosbag2's
own ``rosbag2`` metadata record (``serialized_metadata``: the BagMetadata of metadata.yaml,
version 9, with the ``ros_distro``; and ``ROS_DISTRO``), so ``ros2 bag info`` shows the
distro and the topics as for a bag rosbag2 wrote.  The file is written under a temporary name and
renamed on :meth:`BagWriter.close`, so a reader never sees half a bag.

:func:`read_bag` is the reading side: every message decoded with ``mcap_ros2``'s decoder.
"""

from __future__ import annotations

from dataclasses import dataclass
import os
from pathlib import Path
from typing import Any, Iterator

from hexapod_msgs_py.schemas import canonical_type, message_definition

#: Profile, schema and message encodings of a ROS 2 MCAP bag.
PROFILE, SCHEMA_ENCODING, MESSAGE_ENCODING = 'ros2', 'ros2msg', 'cdr'
#: rosbag2's metadata version of Jazzy (``rosbag2_storage::BagMetadata``).
ROSBAG2_METADATA_VERSION = 9
#: The ROS distribution written into the metadata when ``ROS_DISTRO`` is not set (the pip
#: wheels of this workspace are Jazzy's).
DEFAULT_ROS_DISTRO = 'jazzy'


@dataclass(frozen=True)
class ChannelQos:
    """The QoS a topic's publisher offered, in rosbag2's metadata vocabulary."""

    reliability: str = 'reliable'
    durability: str = 'volatile'
    depth: int = 10

    def to_yaml(self) -> str:
        """Return the ``offered_qos_profiles`` metadata value rosbag2 reads."""
        zero = '\n    sec: 0\n    nsec: 0'
        return (f'- history: keep_last\n  depth: {self.depth}\n'
                f'  reliability: {self.reliability}\n  durability: {self.durability}\n'
                f'  deadline:{zero}\n  lifespan:{zero}\n  liveliness: automatic\n'
                f'  liveliness_lease_duration:{zero}\n  avoid_ros_namespace_conventions: false\n')


class BagWriter:
    """Writes ROS 2 messages into one MCAP file (see the module docstring)."""

    def __init__(self, path: str | Path) -> None:
        """Open ``<path>.part`` for writing; :meth:`close` renames it to ``path``."""
        from mcap.writer import Writer

        self.path = Path(path)
        self.path.parent.mkdir(parents=True, exist_ok=True)
        self._part = self.path.with_name(self.path.name + '.part')
        self._stream = open(self._part, 'wb')
        self._writer = Writer(self._stream)
        self._writer.start(profile=PROFILE, library='hexapod_msgs_py.bag')
        self._schemas: dict[str, int] = {}
        self._channels: dict[str, tuple[int, str]] = {}
        self._encoders: dict[str, Any] = {}
        self._sequence: dict[str, int] = {}
        self._topics: dict[str, dict[str, Any]] = {}
        self._times: list[int] = []
        #: Messages written per topic.
        self.counts: dict[str, int] = {}
        self.closed = False

    def add_topic(self, topic: str, type_name: str, qos: ChannelQos | None = None, *,
                  type_hash: str = '') -> None:
        """Register a topic's channel and its type's schema (again: ValueError on a new type).

        ``type_hash`` is the type's ``RIHS01_...`` hash as the publisher advertised it
        (rclpy's ``TopicEndpointInfo.topic_type_hash``); '' when it is not known.
        """
        type_name = canonical_type(type_name)
        if topic in self._channels:
            if self._channels[topic][1] != type_name:
                raise ValueError(f'{topic}: recorded as {self._channels[topic][1]}, '
                                 f'not {type_name}')
            return
        if type_name not in self._schemas:
            self._schemas[type_name] = self._writer.register_schema(
                type_name, SCHEMA_ENCODING, message_definition(type_name).encode())
        qos_yaml = (qos or ChannelQos()).to_yaml()
        metadata = {'offered_qos_profiles': qos_yaml, 'topic_type_hash': type_hash}
        channel = self._writer.register_channel(topic, MESSAGE_ENCODING,
                                                self._schemas[type_name], metadata)
        self._channels[topic] = (channel, type_name)
        self._topics[topic] = {'name': topic, 'type': type_name,
                               'serialization_format': MESSAGE_ENCODING,
                               'offered_qos_profiles': qos_yaml,
                               'type_description_hash': type_hash}
        self.counts.setdefault(topic, 0)

    def write(self, topic: str, data: bytes, *, log_time_ns: int,
              publish_time_ns: int | None = None) -> None:
        """Write one CDR-serialized message on a registered topic."""
        if topic not in self._channels:
            raise ValueError(f'{topic}: not registered with add_topic')
        sequence = self._sequence.get(topic, 0)
        self._sequence[topic] = sequence + 1
        self._writer.add_message(
            channel_id=self._channels[topic][0], log_time=int(log_time_ns), data=bytes(data),
            publish_time=int(log_time_ns if publish_time_ns is None else publish_time_ns),
            sequence=sequence)
        self.counts[topic] += 1
        if not self._times:
            self._times = [int(log_time_ns), int(log_time_ns)]
        else:
            self._times = [min(self._times[0], int(log_time_ns)),
                           max(self._times[1], int(log_time_ns))]

    def write_dict(self, topic: str, message: dict[str, Any], *, log_time_ns: int) -> None:
        """Write one message given as nested dicts, CDR-encoded with the topic's schema."""
        from mcap_ros2._dynamic import serialize_dynamic  # the encoder mcap_ros2.writer uses

        type_name = self._channels[topic][1]
        encoder = self._encoders.get(type_name)
        if encoder is None:
            encoder = self._encoders[type_name] = serialize_dynamic(
                type_name, message_definition(type_name))[type_name]
        self.write(topic, encoder(message), log_time_ns=log_time_ns)

    def close(self) -> Path:
        """Finish the file (summary and index) and move it to its name; return the path."""
        if not self.closed:
            self.closed = True
            distro = os.environ.get('ROS_DISTRO') or DEFAULT_ROS_DISTRO
            self._writer.add_metadata('rosbag2', {
                'serialized_metadata': self.rosbag2_metadata(distro), 'ROS_DISTRO': distro})
            self._writer.finish()
            self._stream.close()
            os.replace(self._part, self.path)
        return self.path

    def rosbag2_metadata(self, distro: str = DEFAULT_ROS_DISTRO) -> str:
        """Return rosbag2's metadata of the bag so far (its metadata.yaml content)."""
        import yaml

        start, end = self._times or [0, 0]
        starting = {'nanoseconds_since_epoch': start}
        duration = {'nanoseconds': end - start}
        total = sum(self.counts.values())
        topics = [{'topic_metadata': {**info, 'offered_qos_profiles':
                                      yaml.safe_load(info['offered_qos_profiles'])},
                   'message_count': self.counts.get(topic, 0)}
                  for topic, info in self._topics.items()]
        document = {
            'version': ROSBAG2_METADATA_VERSION, 'storage_identifier': 'mcap',
            'duration': duration, 'starting_time': starting, 'message_count': total,
            'topics_with_message_count': topics, 'compression_format': '',
            'compression_mode': '', 'relative_file_paths': [self.path.name],
            'files': [{'path': self.path.name, 'starting_time': starting,
                       'duration': duration, 'message_count': total}],
            'custom_data': {}, 'ros_distro': distro}
        # rosbag2's MCAP plugin stores the BagMetadata node itself (metadata.yaml wraps the
        # same node in ``rosbag2_bagfile_information``).
        return yaml.safe_dump(document, sort_keys=False)

    def __enter__(self) -> 'BagWriter':
        """Return the writer itself."""
        return self

    def __exit__(self, *exc: object) -> None:
        """Close the file."""
        self.close()


@dataclass(frozen=True)
class BagMessage:
    """One recorded message: topic, type, log time and the decoded message."""

    topic: str
    type_name: str
    log_time_ns: int
    message: Any
    data: bytes


def read_bag(path: str | Path, topics: list[str] | None = None) -> Iterator[BagMessage]:
    """Yield the messages of an MCAP bag in log-time order, decoded by ``mcap_ros2``."""
    from mcap.reader import make_reader
    from mcap_ros2.decoder import DecoderFactory

    with open(path, 'rb') as stream:
        reader = make_reader(stream, decoder_factories=[DecoderFactory()])
        for schema, channel, message, decoded in reader.iter_decoded_messages(
                topics=topics, log_time_order=True):
            yield BagMessage(channel.topic, schema.name if schema else '', message.log_time,
                             decoded, message.data)


def bag_topics(path: str | Path) -> dict[str, tuple[str, int]]:
    """Return ``{topic: (type, message count)}`` from an MCAP bag's summary."""
    from mcap.reader import make_reader

    with open(path, 'rb') as stream:
        summary = make_reader(stream).get_summary()
    if summary is None or summary.statistics is None:
        raise ValueError(f'{path}: an MCAP file without a summary (not closed properly?)')
    counts = summary.statistics.channel_message_counts
    return {channel.topic: (summary.schemas[channel.schema_id].name, counts.get(cid, 0))
            for cid, channel in summary.channels.items()}
