"""The shipped Foxglove layout and RViz config name real topics with the QoS they are offered."""

import json
from pathlib import Path
import re

from rclpy.qos import DurabilityPolicy
import yaml

from hexapod_msgs_py import names
from hexapod_msgs_py.conversions import step_outcome_to_msg
from hexapod_msgs_py.domain import StepOutcome
from hexapod_msgs_py.qos import qos_for_topic

CONFIG = Path(__file__).resolve().parents[1] / 'src' / 'hexapod_sim' / 'config'
TOPICS = {spec.name for spec in names.TOPICS}


def _outcome_keys() -> set[str]:
    msg = step_outcome_to_msg(StepOutcome(
        step=0, stamp_ns=1, executed=True, reason='', body_advance=0.1, predicted_advance=0.1,
        margin=0.04, feet=((0.0, 0.0, 0.0),) * 6))
    return {pair.key for pair in msg.status[0].values}


def test_foxglove_layout_shows_the_walk():
    layout = json.loads((CONFIG / 'foxglove_layout.json').read_text())
    panels = layout['configById']
    three_d = panels['3D!hexapod']
    for topic in (names.FOOTPRINT_MAP_TOPIC, names.MARKERS_TOPIC, names.FOOTHOLDS_TOPIC,
                  names.MINE_PROBABILITY_TOPIC, names.DETECTIONS_TOPIC,
                  names.SCAN_FOOTPRINT_TOPIC):
        assert three_d['topics'][topic]['visible']
    assert set(three_d['topics']) <= TOPICS
    urdf = [layer for layer in three_d['layers'].values() if layer['layerId'] == 'foxglove.Urdf']
    assert urdf and urdf[0]['topic'] == names.ROBOT_DESCRIPTION_TOPIC
    assert three_d['followTf'] == names.BASE_FRAME
    # The plots read numbers the layout's script makes from the step outcome's keys.
    (script,) = layout['userNodes'].values()
    source = script['sourceCode']
    assert f'inputs = ["{names.STEP_OUTCOME_TOPIC}"]' in source
    output = re.search(r'output = "([^"]+)"', source).group(1)
    read = set(re.findall(r'value\("(\w+)"\)', source))
    assert read <= _outcome_keys(), read - _outcome_keys()
    plotted = [path['value'] for key, panel in panels.items() if key.startswith('Plot!')
               for path in panel['paths']]
    assert any(p.endswith('.margin') for p in plotted)
    assert any(p.endswith('.body_advance') for p in plotted)
    for path in plotted:
        topic, field = path.split('.', 1)
        assert topic == output and field in read or topic in TOPICS, path

    def leaves(node):
        return [node] if isinstance(node, str) else [
            leaf for part in (node['first'], node['second']) for leaf in leaves(part)]
    assert set(leaves(layout['layout'])) == set(panels)


def test_rviz_config_subscribes_with_the_offered_qos():
    config = yaml.safe_load((CONFIG / 'hexapod.rviz').read_text())
    manager = config['Visualization Manager']
    assert manager['Global Options']['Fixed Frame'] == names.MAP_FRAME
    seen = set()
    for display in manager['Displays']:
        for key in ('Topic', 'Description Topic'):
            if key in display:
                topic = display[key]['Value']
                seen.add((display['Class'].split('/')[-1], topic))
                assert topic in TOPICS, topic
                latched = qos_for_topic(topic).durability == DurabilityPolicy.TRANSIENT_LOCAL
                assert display[key]['Durability Policy'] == (
                    'Transient Local' if latched else 'Volatile'), topic
                assert display[key]['Reliability Policy'] == 'Reliable'
    assert seen == {('Map', names.FOOTPRINT_MAP_TOPIC), ('Map', names.MINE_PROBABILITY_TOPIC),
                    ('MarkerArray', names.MARKERS_TOPIC),
                    ('RobotModel', names.ROBOT_DESCRIPTION_TOPIC),
                    ('PoseArray', names.FOOTHOLDS_TOPIC), ('Odometry', names.ODOM_TOPIC),
                    ('Path', names.ROUTE_TOPIC), ('PointCloud2', names.DETECTIONS_TOPIC),
                    ('Polygon', names.SCAN_FOOTPRINT_TOPIC)}
