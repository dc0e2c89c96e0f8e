"""The pure validation layer: canonical types out, ValueError naming field and value."""

import math

import numpy as np
import pytest

from hexapod_msgs_py import validation as v
from hexapod_msgs_py.domain import AdmissibleActions, GaitDecision, LegState, StepOutcome

FEET = ((0.0, 0.0, 0.0),) * 6


def _state(**changes: object) -> LegState:
    fields = {'step': 1, 'stamp_ns': 10, 'p': (0.1,) * 6, 'r': (0.5,) * 6}
    fields.update(changes)
    return LegState(**fields)  # type: ignore[arg-type]


def _decision(**changes: object) -> GaitDecision:
    fields = {'step': 1, 'stamp_ns': 10, 'lift': (True, False) * 3, 'targets': FEET,
              'body_advance': 0.05, 'method': 'tmap', 'margin': 0.02}
    fields.update(changes)
    return GaitDecision(**fields)  # type: ignore[arg-type]


def _outcome(**changes: object) -> StepOutcome:
    fields = {'step': 1, 'stamp_ns': 10, 'executed': True, 'reason': '', 'body_advance': 0.05,
              'predicted_advance': 0.05, 'margin': 0.02, 'feet': FEET}
    fields.update(changes)
    return StepOutcome(**fields)  # type: ignore[arg-type]


def test_canonical_types_from_lists_and_numpy() -> None:
    state = v.validate_leg_state(_state(p=np.full(6, 0.25), r=[np.float32(0.5)] * 6,
                                        step=np.int64(3)))
    assert state.p == (0.25,) * 6 and type(state.p[0]) is float
    assert type(state.step) is int
    decision = v.validate_gait_decision(_decision(lift=np.array([1, 0, 0, 1, 1, 0], bool),
                                                  targets=np.zeros((6, 3))))
    assert decision.lift == (True, False, False, True, True, False)
    assert decision.targets == FEET


@pytest.mark.parametrize('changes, field, value', [
    ({'p': (0.1,) * 5}, 'p', '5'),
    ({'r': (0.5,) * 7}, 'r', '7'),
    ({'r': (0.5, 0.5, 1.5, 0.5, 0.5, 0.5)}, 'r[2] (R2)', '1.5'),
    ({'r': (0.5, -0.01, 0.5, 0.5, 0.5, 0.5)}, 'r[1] (L1)', '-0.01'),
    ({'p': (0.1, 0.1, 0.1, -0.2, 0.1, 0.1)}, 'p[3] (L2)', '-0.2'),
    ({'p': (0.1, 0.1, 0.1, 0.1, math.nan, 0.1)}, 'p[4] (R3)', 'nan'),
    ({'r': (0.5, 0.5, 0.5, 0.5, 0.5, math.inf)}, 'r[5] (L3)', 'inf'),
    ({'step': -1}, 'step', '-1'),
    ({'step': 1.5}, 'step', '1.5'),
    ({'stamp_ns': -5}, 'stamp_ns', '-5'),
    ({'stamp_ns': 2 ** 63}, 'stamp_ns', str(2 ** 63)),
])
def test_leg_state_rejections_name_field_and_value(changes: dict, field: str, value: str
                                                   ) -> None:
    with pytest.raises(ValueError) as caught:
        v.validate_leg_state(_state(**changes))
    assert str(caught.value).startswith(field + ':')
    assert value in str(caught.value)


@pytest.mark.parametrize('changes, field, value', [
    ({'method': 'magic'}, 'method', 'magic'),
    ({'lift': (True,) * 5}, 'lift', '5'),
    ({'lift': (True, False, 2, False, True, False)}, 'lift[2] (R2)', '2'),
    ({'targets': FEET[:5]}, 'targets', '5'),
    ({'targets': FEET[:5] + ((0.0, math.nan, 0.0),)}, 'targets[5] (L3).y', 'nan'),
    ({'targets': FEET[:5] + ((0.0, 0.0),)}, 'targets[5] (L3)', '2'),
    ({'body_advance': math.inf}, 'body_advance', 'inf'),
    ({'margin': 'wide'}, 'margin', 'wide'),
])
def test_gait_decision_rejections(changes: dict, field: str, value: str) -> None:
    with pytest.raises(ValueError) as caught:
        v.validate_gait_decision(_decision(**changes))
    assert str(caught.value).startswith(field + ':')
    assert value in str(caught.value)


@pytest.mark.parametrize('changes, field, value', [
    ({'feet': FEET * 2}, 'feet', '12'),
    ({'executed': 'yes'}, 'executed', 'yes'),
    ({'reason': None}, 'reason', 'None'),
    ({'margin': math.nan}, 'margin', 'nan'),
    ({'extras': {'': 'x'}}, 'extras key', "''"),
    ({'extras': {'seed': 3}}, "extras['seed']", '3'),
])
def test_step_outcome_rejections(changes: dict, field: str, value: str) -> None:
    with pytest.raises(ValueError) as caught:
        v.validate_step_outcome(_outcome(**changes))
    assert str(caught.value).startswith(field + ':')
    assert value in str(caught.value)


@pytest.mark.parametrize('actions, field, value', [
    (((64, 0.1),), 'actions[0].action_index', '64'),
    (((25, 0.1), (25, 0.2)), 'actions[1].action_index', '25'),
    (((25, math.nan),), 'actions[0].predicted_advance', 'nan'),
    (((25,),), 'actions[0]', '1'),
])
def test_admissible_rejections(actions: tuple, field: str, value: str) -> None:
    with pytest.raises(ValueError) as caught:
        v.validate_admissible_actions(AdmissibleActions(step=1, stamp_ns=0, actions=actions))
    assert str(caught.value).startswith(field + ':')
    assert value in str(caught.value)


def test_leg_name_and_method_checks() -> None:
    assert v.check_leg_name('L2') == 3
    with pytest.raises(ValueError, match=r"^leg: .*'R4'"):
        v.check_leg_name('R4')
    assert v.check_method('qlearning') == 'qlearning'
    with pytest.raises(ValueError, match=r"^method: .*'Q'"):
        v.check_method('Q')


def test_grid_and_elevation_checks() -> None:
    cells = v.check_occupancy('cells', [[0, 100], [-1, 5]])
    assert cells.dtype == np.int8 and cells.flags['C_CONTIGUOUS']
    with pytest.raises(ValueError, match=r'^cells\[1, 0\]: .*101'):
        v.check_occupancy('cells', np.array([[0, 0], [101, 0]], dtype=np.int16))
    with pytest.raises(ValueError, match=r'^cells\[0, 1\]: .*-2'):
        v.check_occupancy('cells', np.array([[0, -2]], dtype=np.int8))
    with pytest.raises(ValueError, match='^cells: .*dtype float'):
        v.check_occupancy('cells', np.zeros((2, 2)))
    with pytest.raises(ValueError, match='^cells: .*shape'):
        v.check_occupancy('cells', np.zeros(4, dtype=np.int8))
    heights = np.zeros((2, 3))
    heights[1, 2] = np.nan
    with pytest.raises(ValueError, match=r'^heights\[1, 2\]: .*nan'):
        v.check_elevation('heights', heights)
    with pytest.raises(ValueError, match=r'^heights\[0, 0\]: .*1e\+39'):
        v.check_elevation('heights', np.full((1, 1), 1e39))


def test_mines_checks() -> None:
    assert v.check_mines([(1, 2, 0.1)]) == ((1.0, 2.0, 0.1),)
    with pytest.raises(ValueError, match=r'^mines\[1\].radius: .*0'):
        v.check_mines([(1, 2, 0.1), (0, 0, 0)])
    with pytest.raises(ValueError, match=r'^mines\[0\]: expected 3 items'):
        v.check_mines([(1, 2)])


def test_parse_helpers() -> None:
    assert v.parse_float('f', v.format_float(0.1 + 0.2)) == 0.1 + 0.2
    assert v.parse_bool('b', 'True') is True and v.parse_bool('b', 'false') is False
    with pytest.raises(ValueError, match="^b: .*'maybe'"):
        v.parse_bool('b', 'maybe')
    with pytest.raises(ValueError, match="^f: .*'nan'"):
        v.parse_float('f', 'nan')
    with pytest.raises(ValueError, match="^i: .*'1.5'"):
        v.parse_int('i', '1.5')


@pytest.mark.skipif(not {'feet', 'body'} <= set(LegState.__dataclass_fields__),
                    reason='LegState has no feet/body fields')
def test_leg_state_stance_fields() -> None:
    state = v.validate_leg_state(_state(feet=np.zeros((6, 3)), body=[1, 2, 0]))
    assert state.feet == FEET and state.body == (1.0, 2.0, 0.0)
    assert v.validate_leg_state(_state(feet=[], body=None)).feet == ()
    with pytest.raises(ValueError, match='^feet: expected 6 items, got 3'):
        v.validate_leg_state(_state(feet=FEET[:3]))
    with pytest.raises(ValueError, match='^body.yaw: .*nan'):
        v.validate_leg_state(_state(body=(0.0, 0.0, math.nan)))


def test_a_stamp_far_ahead_of_the_receivers_clock_is_refused_with_the_field():
    from hexapod_msgs_py.validation import check_stamp_not_ahead, MAX_STAMP_AHEAD_NS
    now = 1_700_000_000 * 10 ** 9
    assert check_stamp_not_ahead(now + MAX_STAMP_AHEAD_NS, now) == now + MAX_STAMP_AHEAD_NS
    with pytest.raises(ValueError, match='leg state header.stamp: .* ahead'):
        check_stamp_not_ahead((2 ** 31 - 1) * 10 ** 9, now, 'leg state header.stamp')
