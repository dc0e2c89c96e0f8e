"""Round trips of every conversion (property tests) and refusals of malformed messages."""

import dataclasses
import math

from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
from hypothesis import given, settings, strategies as st
from hypothesis.extra import numpy as hnp
import numpy as np
import pytest

from hexapod_msgs_py import conversions as c
from hexapod_msgs_py.domain import (
    AdmissibleActions, GaitDecision, LegState, METHODS, StepOutcome)
from hexapod_msgs_py.legs import action_names, LEG_NAMES, NUM_ACTION_INDICES
from hexapod_msgs_py.validation import MAX_STAMP_NS

#: Applied per test: loading a profile would change hypothesis for every package's tests.
contract = settings(max_examples=60, deadline=None)

finite = st.floats(min_value=-1e6, max_value=1e6, allow_nan=False, allow_infinity=False)
nonnegative = st.floats(min_value=0.0, max_value=10.0, allow_nan=False)
unit = st.floats(min_value=0.0, max_value=1.0)
steps = st.integers(min_value=0, max_value=2 ** 62)
stamps = st.integers(min_value=0, max_value=MAX_STAMP_NS)
points = st.tuples(finite, finite, finite)
six_points = st.tuples(*[points] * 6)
# Strings as the wire carries them: UTF-8 without NUL.
texts = st.text(st.characters(blacklist_categories=('Cs',), blacklist_characters='\x00'),
                max_size=20)

#: Whether LegState carries its stance (``feet``, ``body``); the conversions follow suit.
HAS_STANCE = {'feet', 'body'} <= {item.name for item in dataclasses.fields(LegState)}
stance_fields = ({'feet': st.one_of(st.just(()), six_points),
                  'body': st.one_of(st.none(), st.tuples(finite, finite, finite))}
                 if HAS_STANCE else {})
leg_states = st.builds(LegState, step=steps, stamp_ns=stamps,
                       p=st.tuples(*[nonnegative] * 6), r=st.tuples(*[unit] * 6),
                       **stance_fields)
decisions = st.builds(GaitDecision, step=steps, stamp_ns=stamps,
                      lift=st.tuples(*[st.booleans()] * 6), targets=six_points,
                      body_advance=finite, method=st.sampled_from(METHODS), margin=finite)
outcomes = st.builds(
    StepOutcome, step=steps, stamp_ns=stamps, executed=st.booleans(), reason=texts,
    body_advance=finite, predicted_advance=finite, margin=finite, feet=six_points,
    forbidden_contact=st.booleans(), reached_goal=st.booleans(), deadlock=st.booleans(),
    extras=st.dictionaries(texts.filter(bool), texts, max_size=4))
admissible_lists = st.lists(
    st.tuples(st.integers(0, NUM_ACTION_INDICES - 1), finite), unique_by=lambda pair: pair[0],
    max_size=8)


def _wire(msg):  # noqa: ANN001, ANN202 -- any message type
    """Return ``msg`` after serialisation to CDR and back, as a subscriber receives it."""
    from rclpy.serialization import deserialize_message, serialize_message
    return deserialize_message(serialize_message(msg), type(msg))


def _values(status: DiagnosticStatus) -> dict[str, str]:
    return {pair.key: pair.value for pair in status.values}


# Round trips ------------------------------------------------------------------------------

@contract
@given(stamps)
def test_stamp_round_trip(stamp_ns: int) -> None:
    assert c.stamp_from_msg(c.stamp_to_msg(stamp_ns)) == stamp_ns


@contract
@given(leg_states)
def test_leg_state_round_trip(state: LegState) -> None:
    msg = c.leg_state_to_msg(state)
    assert c.leg_state_from_msg(msg) == state
    assert c.leg_state_from_msg(_wire(msg)) == state


def test_leg_state_layout_reads_well_in_topic_echo() -> None:
    state = LegState(step=9, stamp_ns=3_000_000_001, p=(0.12, 0.0, 0.1, 0.1, 0.1, 0.1),
                     r=(0.5,) * 6)
    msg = c.leg_state_to_msg(state)
    assert msg.header.frame_id == 'map'  # its feet and body are map coordinates
    assert (msg.header.stamp.sec, msg.header.stamp.nanosec) == (3, 1)
    assert [status.name for status in msg.status] == list(LEG_NAMES)
    first = msg.status[0]
    assert (first.hardware_id, first.message, first.level) == (
        'hexapod', 'p=0.120 m r=0.50', DiagnosticStatus.OK)
    assert _values(first) == {'p': '0.12', 'r': '0.5', 'step': '9'}
    assert msg.status[1].level == DiagnosticStatus.WARN  # p = 0: no safe step


@pytest.mark.skipif(not HAS_STANCE, reason='LegState has no feet/body fields')
def test_leg_state_with_stance_layout() -> None:
    feet = tuple((0.1 * leg, -0.2, 0.0) for leg in range(6))
    state = LegState(step=1, stamp_ns=0, p=(0.1,) * 6, r=(0.5,) * 6,  # type: ignore[call-arg]
                     feet=feet, body=(1.0, 2.0, 0.5))
    msg = c.leg_state_to_msg(state)
    assert [status.name for status in msg.status] == [*LEG_NAMES, 'body']
    assert _values(msg.status[1]) == {'p': '0.1', 'r': '0.5', 'step': '1', 'foot_x': '0.1',
                                      'foot_y': '-0.2', 'foot_z': '0.0'}
    assert _values(msg.status[6]) == {'x': '1.0', 'y': '2.0', 'yaw': '0.5'}
    assert c.leg_state_from_msg(msg) == state
    del msg.status[6]
    del msg.status[0].values[3]
    with pytest.raises(ValueError, match="status 'R1': missing value 'foot_x'"):
        c.leg_state_from_msg(msg)


@contract
@given(decisions)
def test_gait_decision_round_trip(decision: GaitDecision) -> None:
    msg = c.gait_decision_to_msg(decision)
    assert c.gait_decision_from_msg(msg) == decision
    assert c.gait_decision_from_msg(_wire(msg)) == decision


def test_gait_decision_layout() -> None:
    decision = GaitDecision(step=2, stamp_ns=0, lift=(True, False, False, True, True, False),
                            targets=((1.0, 2.0, 0.0),) * 6, body_advance=0.05,
                            method='heuristic', margin=0.03)
    msg = c.gait_decision_to_msg(decision)
    assert msg.header.frame_id == 'map'
    assert [status.name for status in msg.status] == ['decision', *LEG_NAMES]
    assert _values(msg.status[0]) == {
        'step': '2', 'method': 'heuristic', 'action': 'R1+L2+R3', 'action_index': '25',
        'body_advance': '0.05', 'margin': '0.03'}
    assert _values(msg.status[1]) == {'lift': 'true', 'target_x': '1.0', 'target_y': '2.0',
                                      'target_z': '0.0'}
    assert _values(msg.status[2])['lift'] == 'false'


@contract
@given(outcomes)
def test_step_outcome_round_trip(outcome: StepOutcome) -> None:
    msg = c.step_outcome_to_msg(outcome)
    assert c.step_outcome_from_msg(msg) == outcome
    assert c.step_outcome_from_msg(_wire(msg)) == outcome


@pytest.mark.parametrize('changes, level', [
    ({}, DiagnosticStatus.OK),
    ({'reached_goal': True}, DiagnosticStatus.OK),
    ({'executed': False, 'reason': 'stale'}, DiagnosticStatus.WARN),
    ({'deadlock': True}, DiagnosticStatus.WARN),
    ({'forbidden_contact': True}, DiagnosticStatus.ERROR),
    ({'executed': False, 'forbidden_contact': True}, DiagnosticStatus.ERROR),
])
def test_step_outcome_levels(changes: dict, level: bytes) -> None:
    fields = {'step': 1, 'stamp_ns': 0, 'executed': True, 'reason': '', 'body_advance': 0.0,
              'predicted_advance': 0.0, 'margin': 0.0, 'feet': ((0.0, 0.0, 0.0),) * 6,
              'extras': {'seed': '7'}}
    fields.update(changes)
    msg = c.step_outcome_to_msg(StepOutcome(**fields))
    assert msg.status[0].name == 'outcome' and msg.status[0].level == level
    assert _values(msg.status[0])['extras.seed'] == '7'
    assert [status.name for status in msg.status[1:]] == list(LEG_NAMES)
    assert set(_values(msg.status[1])) == {'foot_x', 'foot_y', 'foot_z'}


@contract
@given(steps, stamps, admissible_lists)
def test_admissible_actions_round_trip(step: int, stamp_ns: int, actions: list) -> None:
    msg = c.admissible_actions_to_msg(step, stamp_ns, actions)
    expected = AdmissibleActions(step=step, stamp_ns=stamp_ns, actions=tuple(actions))
    assert c.admissible_actions_from_msg(msg) == expected
    assert c.admissible_actions_from_msg(_wire(msg)) == expected
    assert [status.name for status in msg.status[1:]] == [action_names(i) for i, _ in actions]


def test_empty_admissible_set_is_a_warning() -> None:
    msg = c.admissible_actions_to_msg(4, 0, [])
    assert msg.status[0].level == DiagnosticStatus.WARN
    assert c.admissible_actions_from_msg(msg).actions == ()


@contract
@given(six_points, stamps)
def test_footholds_round_trip(feet: tuple, stamp_ns: int) -> None:
    msg = c.footholds_to_msg(feet, stamp_ns=stamp_ns)
    assert msg.header.frame_id == 'map'
    assert c.stamp_from_msg(msg.header.stamp) == stamp_ns
    assert all(pose.orientation.w == 1.0 for pose in msg.poses)
    assert c.footholds_from_msg(msg) == feet
    assert c.footholds_from_msg(_wire(msg)) == feet


@contract
@given(hnp.arrays(np.int8, hnp.array_shapes(min_dims=2, max_dims=2, max_side=12),
                  elements=st.integers(-1, 100)),
       st.floats(min_value=2.0 ** -10, max_value=10.0, width=32),
       st.tuples(finite, finite, st.floats(min_value=-3.1, max_value=3.1)), stamps)
def test_occupancy_grid_round_trip(cells: np.ndarray, resolution: float, origin: tuple,
                                   stamp_ns: int) -> None:
    msg = c.occupancy_grid_to_msg(cells, resolution=resolution, origin=origin,
                                  stamp_ns=stamp_ns)
    assert (msg.info.height, msg.info.width) == cells.shape
    for received in (msg, _wire(msg)):
        grid = c.occupancy_grid_from_msg(received)
        assert grid.cells.dtype == np.int8 and np.array_equal(grid.cells, cells)
        assert np.float32(grid.resolution) == np.float32(resolution)
        assert grid.origin[:2] == origin[:2]
        assert grid.origin[2] == pytest.approx(origin[2], abs=1e-9)
        assert grid.stamp_ns == stamp_ns


def test_grid_rows_are_y_and_resolution_comes_back_as_written() -> None:
    cells = np.zeros((2, 3), dtype=np.int8)
    cells[1, 0] = 100  # y row 1, x column 0
    msg = _wire(c.occupancy_grid_to_msg(cells, resolution=0.05, origin=(-1.0, -2.0, 0.0)))
    assert list(msg.data) == [0, 0, 0, 100, 0, 0]
    grid = c.occupancy_grid_from_msg(msg)
    assert grid.resolution == 0.05
    assert grid.origin == (-1.0, -2.0, 0.0)


@contract
@given(hnp.arrays(np.float32, hnp.array_shapes(min_dims=2, max_dims=2, max_side=12),
                  elements=st.floats(-100, 100, width=32)), stamps)
def test_elevation_round_trip(heights: np.ndarray, stamp_ns: int) -> None:
    msg = c.elevation_to_msg(heights, stamp_ns=stamp_ns)
    assert (msg.encoding, msg.is_bigendian, msg.step) == ('32FC1', 0, 4 * heights.shape[1])
    assert (msg.height, msg.width) == heights.shape
    for received in (msg, _wire(msg)):
        back = c.elevation_from_msg(received)
        assert back.dtype == np.float32 and np.array_equal(back, heights)


def test_elevation_reads_big_endian_and_padded_rows() -> None:
    heights = np.arange(6, dtype=np.float32).reshape(2, 3)
    msg = c.elevation_to_msg(heights)
    padded = np.zeros((2, 16), dtype=np.uint8)
    padded[:, :12] = np.frombuffer(heights.astype('>f4').tobytes(), np.uint8).reshape(2, 12)
    msg.is_bigendian, msg.step, msg.data = 1, 16, padded.tobytes()
    assert np.array_equal(c.elevation_from_msg(msg), heights)


@contract
@given(st.lists(st.tuples(finite, finite, st.floats(min_value=1e-3, max_value=5.0)),
                max_size=10))
def test_mines_round_trip(mines: list) -> None:
    msg = c.mines_to_msg(mines)
    assert msg.markers[0].action == msg.markers[0].DELETEALL
    assert all(m.ns == 'mines' and m.type == m.CYLINDER and (m.color.r, m.color.g) == (1.0, 0.0)
               for m in msg.markers[1:])
    assert c.mines_from_msg(msg) == mines
    assert c.mines_from_msg(_wire(msg)) == mines


@contract
@given(finite, finite, st.floats(min_value=-math.pi, max_value=math.pi), finite, stamps)
def test_odometry_round_trip(x: float, y: float, yaw: float, vx: float, stamp_ns: int) -> None:
    msg = c.odometry_to_msg(x, y, yaw, vx, stamp_ns)
    assert (msg.header.frame_id, msg.child_frame_id) == ('odom', 'base_link')
    back = c.odometry_from_msg(_wire(msg))
    assert (back.x, back.y, back.vx, back.stamp_ns) == (x, y, vx, stamp_ns)
    assert math.remainder(back.yaw - yaw, 2 * math.pi) == pytest.approx(0.0, abs=1e-9)
    assert -math.pi < back.yaw <= math.pi


# Refusals ---------------------------------------------------------------------------------

def _leg_state_msg() -> DiagnosticArray:
    return c.leg_state_to_msg(LegState(step=1, stamp_ns=0, p=(0.1,) * 6, r=(0.5,) * 6))


def test_leg_state_msg_with_unknown_leg_is_refused() -> None:
    msg = _leg_state_msg()
    msg.status[5].name = 'R4'
    with pytest.raises(ValueError, match="missing status 'L3'"):
        c.leg_state_from_msg(msg)
    msg.status.append(DiagnosticStatus(name='L3', values=msg.status[0].values))
    with pytest.raises(ValueError, match="unexpected status 'R4'"):
        c.leg_state_from_msg(msg)


@pytest.mark.parametrize('key, text, pattern', [
    ('r', 'abc', r"status 'R2' value 'r': expected a number, got 'abc'"),
    ('r', '1.5', r'^r\[2\] \(R2\): .*1\.5'),
    ('p', 'nan', r"status 'R2' value 'p': expected a finite number, got 'nan'"),
    ('p', '-0.5', r'^p\[2\] \(R2\): .*-0\.5'),
    ('step', '2', r'the legs disagree on step'),
])
def test_leg_state_msg_with_bad_value_is_refused(key: str, text: str, pattern: str) -> None:
    msg = _leg_state_msg()
    for pair in msg.status[2].values:
        if pair.key == key:
            pair.value = text
    with pytest.raises(ValueError, match=pattern):
        c.leg_state_from_msg(msg)


def test_leg_state_msg_missing_or_extra_key_is_refused() -> None:
    msg = _leg_state_msg()
    msg.status[0].values = msg.status[0].values[:1]
    with pytest.raises(ValueError, match="status 'R1': missing value 'r'"):
        c.leg_state_from_msg(msg)
    msg = _leg_state_msg()
    msg.status[0].values.append(KeyValue(key='q', value='1'))
    with pytest.raises(ValueError, match="status 'R1': unexpected value 'q'"):
        c.leg_state_from_msg(msg)
    msg = _leg_state_msg()
    msg.status.append(msg.status[0])
    with pytest.raises(ValueError, match="status 'R1' appears twice"):
        c.leg_state_from_msg(msg)


def _decision_msg() -> DiagnosticArray:
    return c.gait_decision_to_msg(GaitDecision(
        step=1, stamp_ns=0, lift=(True, False, False, True, True, False),
        targets=((0.0, 0.0, 0.0),) * 6, body_advance=0.05, method='tmap'))


def test_gait_decision_msg_refusals() -> None:
    msg = _decision_msg()
    msg.status[0].values[1].value = 'gradient_descent'
    with pytest.raises(ValueError, match="^method: .*'gradient_descent'"):
        c.gait_decision_from_msg(msg)
    msg = _decision_msg()
    msg.status[0].values[3].value = '26'
    with pytest.raises(ValueError, match="value 'action_index': expected 25 .*got 26"):
        c.gait_decision_from_msg(msg)
    msg = _decision_msg()
    msg.status[0].values[2].value = 'R1+L1'
    with pytest.raises(ValueError, match="value 'action': expected 'R1\\+L2\\+R3'"):
        c.gait_decision_from_msg(msg)
    msg = _decision_msg()
    msg.status[1].values[0].value = 'maybe'
    with pytest.raises(ValueError, match="status 'R1' value 'lift'.*'maybe'"):
        c.gait_decision_from_msg(msg)
    msg = _decision_msg()
    del msg.status[0]
    with pytest.raises(ValueError, match="missing status 'decision'"):
        c.gait_decision_from_msg(msg)
    with pytest.raises(ValueError, match='^method: .*magic'):
        c.gait_decision_to_msg(GaitDecision(
            step=1, stamp_ns=0, lift=(False,) * 6, targets=((0.0, 0.0, 0.0),) * 6,
            body_advance=0.0, method='magic'))


def test_step_outcome_msg_refusals() -> None:
    outcome = StepOutcome(step=1, stamp_ns=0, executed=True, reason='', body_advance=0.0,
                          predicted_advance=0.0, margin=0.0, feet=((0.0, 0.0, 0.0),) * 6)
    msg = c.step_outcome_to_msg(outcome)
    msg.status[3].values[1].value = 'inf'
    with pytest.raises(ValueError, match="status 'R2' value 'foot_y'.*'inf'"):
        c.step_outcome_from_msg(msg)
    msg = c.step_outcome_to_msg(outcome)
    msg.status[0].values.append(KeyValue(key='surprise', value='1'))
    with pytest.raises(ValueError, match="status 'outcome': unexpected value 'surprise'"):
        c.step_outcome_from_msg(msg)
    with pytest.raises(ValueError, match='^feet: expected 6 items, got 5'):
        c.step_outcome_to_msg(StepOutcome(
            step=1, stamp_ns=0, executed=True, reason='', body_advance=0.0,
            predicted_advance=0.0, margin=0.0, feet=((0.0, 0.0, 0.0),) * 5))


def test_admissible_msg_refusals() -> None:
    msg = c.admissible_actions_to_msg(1, 0, [(25, 0.05)])
    msg.status[1].name = 'R1'
    with pytest.raises(ValueError, match="status 'R1': name disagrees with action_index 25"):
        c.admissible_actions_from_msg(msg)
    msg = c.admissible_actions_to_msg(1, 0, [(25, 0.05)])
    msg.status[0].values[1].value = '2'
    with pytest.raises(ValueError, match="value 'count': expected 1, got 2"):
        c.admissible_actions_from_msg(msg)
    msg = c.admissible_actions_to_msg(1, 0, [(25, 0.05)])
    msg.status[1].values[0].value = '99'
    with pytest.raises(ValueError, match="value 'action_index'.*99"):
        c.admissible_actions_from_msg(msg)
    with pytest.raises(ValueError, match=r'^actions\[0\].action_index: .*-1'):
        c.admissible_actions_to_msg(1, 0, [(-1, 0.0)])


def test_footholds_refusals() -> None:
    with pytest.raises(ValueError, match='^footholds: expected 6 items, got 5'):
        c.footholds_to_msg([(0.0, 0.0, 0.0)] * 5, stamp_ns=0)
    with pytest.raises(ValueError, match=r'^footholds\[1\] \(L1\).z: .*nan'):
        c.footholds_to_msg([(0.0, 0.0, 0.0), (0.0, 0.0, math.nan)] + [(0.0, 0.0, 0.0)] * 4,
                           stamp_ns=0)
    msg = c.footholds_to_msg([(0.0, 0.0, 0.0)] * 6, stamp_ns=0)
    msg.poses = msg.poses[:4]
    with pytest.raises(ValueError, match='^footholds: expected 6 items, got 4'):
        c.footholds_from_msg(msg)
    msg = c.footholds_to_msg([(0.0, 0.0, 0.0)] * 6, stamp_ns=0, frame_id='odom')
    with pytest.raises(ValueError, match="expected frame 'map', got 'odom'"):
        c.footholds_from_msg(msg)
    assert len(c.footholds_from_msg(msg, frame_id=None)) == 6


def test_grid_and_image_refusals() -> None:
    with pytest.raises(ValueError, match='^resolution: .*0.0'):
        c.occupancy_grid_to_msg(np.zeros((2, 2), np.int8), resolution=0.0)
    with pytest.raises(ValueError, match=r'^origin.yaw: .*nan'):
        c.occupancy_grid_to_msg(np.zeros((2, 2), np.int8), resolution=1.0,
                                origin=(0.0, 0.0, math.nan))
    msg = c.occupancy_grid_to_msg(np.zeros((2, 2), np.int8), resolution=1.0)
    msg.info.width = 3
    with pytest.raises(ValueError, match='^data: expected width\\*height'):
        c.occupancy_grid_from_msg(msg)
    msg = c.occupancy_grid_to_msg(np.zeros((2, 2), np.int8), resolution=1.0)
    msg.data[3] = -7
    with pytest.raises(ValueError, match=r'^data\[1, 1\]: .*-7'):
        c.occupancy_grid_from_msg(msg)
    with pytest.raises(ValueError, match=r'^heights\[0, 1\]: .*nan'):
        c.elevation_to_msg(np.array([[0.0, np.nan]], dtype=np.float32))
    image = c.elevation_to_msg(np.zeros((2, 2), np.float32))
    image.encoding = 'mono8'
    with pytest.raises(ValueError, match="^encoding: expected '32FC1', got 'mono8'"):
        c.elevation_from_msg(image)
    image = c.elevation_to_msg(np.zeros((2, 2), np.float32))
    image.data = image.data[:-4]
    with pytest.raises(ValueError, match='^data: expected step\\*height = 16 bytes, got 12'):
        c.elevation_from_msg(image)
    image = c.elevation_to_msg(np.zeros((1, 1), np.float32))
    image.data = np.array([np.nan], '<f4').tobytes()
    with pytest.raises(ValueError, match=r'^data\[0, 0\]: .*nan'):
        c.elevation_from_msg(image)


def test_odometry_and_stamp_refusals() -> None:
    with pytest.raises(ValueError, match='^vx: .*inf'):
        c.odometry_to_msg(0.0, 0.0, 0.0, math.inf, 0)
    with pytest.raises(ValueError, match='^stamp_ns: .*-1'):
        c.stamp_to_msg(-1)
    time = c.stamp_to_msg(0)
    time.sec = -3
    with pytest.raises(ValueError, match='^stamp.sec: .*-3'):
        c.stamp_from_msg(time)
    msg = c.odometry_to_msg(0.0, 0.0, 0.0, 0.0, 0)
    msg.pose.pose.orientation.w = 0.0
    with pytest.raises(ValueError, match='^orientation: expected a non-zero quaternion'):
        c.odometry_from_msg(msg)


def test_mines_refusals() -> None:
    with pytest.raises(ValueError, match=r'^mines\[0\].radius: .*-1'):
        c.mines_to_msg([(0.0, 0.0, -1.0)])
    msg = c.mines_to_msg([(0.0, 0.0, 1.0)])
    msg.markers[1].type = msg.markers[1].SPHERE
    with pytest.raises(ValueError, match=r'type: expected CYLINDER'):
        c.mines_from_msg(msg)
