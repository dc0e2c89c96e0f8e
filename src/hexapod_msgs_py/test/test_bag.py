"""MCAP bags: schema texts, CDR bytes and dict-encoded TF written and read back."""

import math

from nav_msgs.msg import OccupancyGrid
import pytest
from rclpy.serialization import deserialize_message, serialize_message
import yaml

from hexapod_msgs_py import names
from hexapod_msgs_py.bag import bag_topics, BagWriter, ChannelQos, read_bag
from hexapod_msgs_py.conversions import header_to_msg, odometry_to_msg
from hexapod_msgs_py.conversions.transforms import TF_MESSAGE_TYPE, transforms_to_dict
from hexapod_msgs_py.domain import FrameTransform
from hexapod_msgs_py.echo import echo_bag
from hexapod_msgs_py.schemas import field_types, message_definition, msg_text

pytest.importorskip('mcap_ros2')


def test_schema_text_carries_every_dependency_once():
    text = message_definition('nav_msgs/msg/Odometry')
    blocks = [block.splitlines()[1] for block in text.split('=' * 80)[1:]]
    assert text.startswith(msg_text('nav_msgs/msg/Odometry').rstrip('\n'))
    assert len(blocks) == len(set(blocks))
    for needed in ('std_msgs/Header', 'builtin_interfaces/Time', 'geometry_msgs/Pose',
                   'geometry_msgs/Quaternion', 'geometry_msgs/TwistWithCovariance'):
        assert f'MSG: {needed}' in blocks
    # Every type a block uses has its own block.
    defined = {'nav_msgs/msg/Odometry'} | {b.replace('MSG: ', '').replace('/', '/msg/')
                                           for b in blocks}
    for block in text.split('=' * 80):
        package = 'nav_msgs'
        if 'MSG: ' in block:
            header, block = block.strip('\n').split('\n', 1)
            package = header.split('MSG: ')[1].split('/')[0]
        assert set(field_types(block, package)) <= defined


def test_unknown_type_is_refused_by_name():
    with pytest.raises(FileNotFoundError, match='NoSuchType'):
        message_definition('nav_msgs/msg/NoSuchType')
    with pytest.raises(ValueError, match='pkg/msg/Type'):
        message_definition('not a type')


def test_recorded_messages_decode_to_what_was_written(tmp_path):
    grid = OccupancyGrid(header=header_to_msg(1_500_000_000, names.MAP_FRAME))
    grid.info.width, grid.info.height, grid.info.resolution = 3, 2, 0.25
    grid.data = [0, 100, -1, 0, 0, 100]
    odom = odometry_to_msg(1.0, 2.0, 0.5, 0.1, 7, z=0.12)
    transform = FrameTransform('odom', 'base_link', (1.0, 2.0, 0.12),
                               (0.0, 0.0, math.sin(0.25), math.cos(0.25)))
    path = tmp_path / 'walk.mcap'
    with BagWriter(path) as bag:
        bag.add_topic(names.FOOTPRINT_MAP_TOPIC, 'nav_msgs/msg/OccupancyGrid',
                      ChannelQos(durability='transient_local', depth=1))
        bag.add_topic(names.ODOM_TOPIC, 'nav_msgs/msg/Odometry')
        bag.add_topic(names.TF_TOPIC, TF_MESSAGE_TYPE)
        bag.write(names.FOOTPRINT_MAP_TOPIC, serialize_message(grid), log_time_ns=10)
        for t in (20, 30):
            bag.write(names.ODOM_TOPIC, serialize_message(odom), log_time_ns=t)
        bag.write_dict(names.TF_TOPIC, transforms_to_dict([transform], stamp_ns=7),
                       log_time_ns=40)
        assert not path.exists()  # only the finished file gets the name
        with pytest.raises(ValueError, match='not nav_msgs/msg/Odometry'):
            bag.add_topic(names.TF_TOPIC, 'nav_msgs/msg/Odometry')
    assert bag_topics(path) == {names.FOOTPRINT_MAP_TOPIC: ('nav_msgs/msg/OccupancyGrid', 1),
                                names.ODOM_TOPIC: ('nav_msgs/msg/Odometry', 2),
                                names.TF_TOPIC: (TF_MESSAGE_TYPE, 1)}
    from mcap.reader import make_reader
    with open(path, 'rb') as stream:
        channels = {c.topic: c for c in make_reader(stream).get_summary().channels.values()}
    profiles = yaml.safe_load(channels[names.FOOTPRINT_MAP_TOPIC].metadata['offered_qos_profiles'])
    assert profiles[0]['durability'] == 'transient_local' and profiles[0]['depth'] == 1
    assert channels[names.ODOM_TOPIC].message_encoding == 'cdr'
    records = list(read_bag(path))
    assert [r.log_time_ns for r in records] == [10, 20, 30, 40]
    assert deserialize_message(records[0].data, OccupancyGrid) == grid
    assert list(records[0].message.data) == [0, 100, -1, 0, 0, 100]
    assert records[1].message.pose.pose.position.z == 0.12
    assert records[1].message.pose.pose.orientation.z == pytest.approx(math.sin(0.25))
    tf = records[3].message.transforms[0]
    assert (tf.header.frame_id, tf.child_frame_id) == ('odom', 'base_link')
    assert tf.transform.rotation.w == pytest.approx(math.cos(0.25))


def test_echo_bag_prints_like_the_live_echo(tmp_path, capsys):
    import io

    from hexapod_msgs_py.echo import format_message
    odom = odometry_to_msg(1.0, 2.0, 0.5, 0.1, 7)
    path = tmp_path / 'walk.mcap'
    with BagWriter(path) as bag:
        bag.add_topic(names.ODOM_TOPIC, 'nav_msgs/msg/Odometry')
        bag.add_topic(names.TF_TOPIC, TF_MESSAGE_TYPE)
        bag.write(names.ODOM_TOPIC, serialize_message(odom), log_time_ns=1)
        bag.write_dict(names.TF_TOPIC, transforms_to_dict(
            [FrameTransform('map', 'odom', (0.0, 0.0, 0.0), (0.0, 0.0, 0.0, 1.0))], stamp_ns=3),
            log_time_ns=2)
    out = io.StringIO()
    assert echo_bag(str(path), names.ODOM_TOPIC, count=None, out=out) == 0
    assert out.getvalue() == format_message(odom) + '\n---\n'
    out = io.StringIO()
    assert echo_bag(str(path), names.TF_TOPIC, count=1, out=out) == 0
    assert 'child_frame_id: odom' in out.getvalue() and 'nanosec: 3' in out.getvalue()
    assert echo_bag(str(path), '/nope', count=None, out=out) == 2  # bad input: exit 2
    assert 'no topic /nope' in capsys.readouterr().err
    (tmp_path / 'junk.mcap').write_bytes(b'not an mcap file')
    assert echo_bag(str(tmp_path / 'junk.mcap'), names.ODOM_TOPIC, count=None, out=out) == 2
