"""The step-loop values as ``diagnostic_msgs/DiagnosticArray``, both directions.

A DiagnosticArray is a list of named statuses of string key-value pairs, so
``ros2 topic echo`` shows leg names and quantity names without a custom message package.
Every status has ``hardware_id`` ``'hexapod'``; numbers are written with ``repr`` so they
come back bit for bit, booleans as ``'true'``/``'false'``.

=========================== ============================================================
value                       statuses (``name``: keys of ``values``)
=========================== ============================================================
LegState                    per leg ``R1`` .. ``L3``: ``p``, ``r``, ``step`` (and
                            ``foot_x``, ``foot_y``, ``foot_z`` when the state has its
                            feet); ``body``: ``x``, ``y``, ``yaw`` when it has its body
GaitDecision                ``decision``: ``step``, ``method``, ``action``,
                            ``action_index``, ``body_advance``, ``margin``; then per leg:
                            ``lift``, ``target_x``, ``target_y``, ``target_z``
StepOutcome                 ``outcome``: ``step``, ``executed``, ``reason``,
                            ``body_advance``, ``predicted_advance``, ``margin``,
                            ``forbidden_contact``, ``reached_goal``, ``deadlock``,
                            ``extras.<key>`` per extra; then per leg: ``foot_x``,
                            ``foot_y``, ``foot_z``
AdmissibleActions           ``admissible``: ``step``, ``count``; then per action, named
                            by the action (``R1+L2+R3``): ``action_index``,
                            ``predicted_advance``
=========================== ============================================================

Foot, target and body coordinates are in the ``map`` frame whatever ``header.frame_id``.
Levels: a leg with ``p == 0`` (no safe step) is WARN; an outcome is ERROR on a forbidden
contact, WARN when refused or deadlocked, OK otherwise; an empty admissible set is WARN.
Levels are derived, so ``from_msg`` ignores them.  ``from_msg`` refuses unknown, missing
or repeated statuses and keys, and applies the same validation as ``to_msg``.

>>> state = LegState(step=4, stamp_ns=2_000_000_000, p=(0.12,) * 6, r=(0.5,) * 6)
>>> msg = leg_state_to_msg(state)
>>> msg.status[0].name, msg.status[0].message
('R1', 'p=0.120 m r=0.50')
>>> [(kv.key, kv.value) for kv in msg.status[0].values]
[('p', '0.12'), ('r', '0.5'), ('step', '4')]
>>> leg_state_from_msg(msg) == state
True
"""

from __future__ import annotations

from collections.abc import Sequence
import dataclasses
from typing import Any

from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue

from hexapod_msgs_py.conversions.stamps import header_to_msg, stamp_from_msg
from hexapod_msgs_py.domain import AdmissibleActions, GaitDecision, LegState, StepOutcome
from hexapod_msgs_py.legs import action_names, action_to_index, index_to_action, LEG_NAMES
from hexapod_msgs_py.names import BASE_FRAME, HARDWARE_ID, MAP_FRAME
from hexapod_msgs_py.validation import (
    format_bool, format_float, parse_bool, parse_float, parse_int, require_keys,
    validate_admissible_actions, validate_gait_decision, validate_leg_state,
    validate_step_outcome)

#: Name of the summary status of a GaitDecision.
DECISION_STATUS: str = 'decision'
#: Name of the summary status of a StepOutcome.
OUTCOME_STATUS: str = 'outcome'
#: Name of the summary status of an admissible action set.
ADMISSIBLE_STATUS: str = 'admissible'
#: Name of the status with the body pose of a LegState that carries its stance.
BODY_STATUS: str = 'body'
#: Prefix of the keys that carry ``StepOutcome.extras``.
EXTRAS_PREFIX: str = 'extras.'

_FOOT_KEYS = ('foot_x', 'foot_y', 'foot_z')
_BODY_KEYS = ('x', 'y', 'yaw')

_OUTCOME_KEYS = ('step', 'executed', 'reason', 'body_advance', 'predicted_advance', 'margin',
                 'forbidden_contact', 'reached_goal', 'deadlock')
_DECISION_KEYS = ('step', 'method', 'action', 'action_index', 'body_advance', 'margin')


def _status(name: str, level: bytes, message: str, values: Sequence[tuple[str, str]]
            ) -> DiagnosticStatus:
    return DiagnosticStatus(
        level=level, name=name, message=message, hardware_id=HARDWARE_ID,
        values=[KeyValue(key=key, value=value) for key, value in values])


def _statuses(msg: DiagnosticArray, kind: str) -> dict[str, dict[str, str]]:
    """Return the statuses of ``msg`` as name -> {key: value}; refuses repeated names/keys."""
    result: dict[str, dict[str, str]] = {}
    for status in msg.status:
        if status.name in result:
            raise ValueError(f'{kind}: status {status.name!r} appears twice')
        values: dict[str, str] = {}
        for pair in status.values:
            if pair.key in values:
                raise ValueError(f'{kind}: status {status.name!r} has key {pair.key!r} twice')
            values[pair.key] = pair.value
        result[status.name] = values
    return result


def _require_statuses(kind: str, statuses: dict[str, dict[str, str]],
                      names: Sequence[str], *, allow_others: bool = False,
                      known: Sequence[str] = ()) -> None:
    for name in names:
        if name not in statuses:
            raise ValueError(f'{kind}: missing status {name!r}; has {sorted(statuses)!r}')
    if not allow_others:
        extra = sorted(set(statuses) - set(names) - set(known))
        if extra:
            raise ValueError(f'{kind}: unexpected status {extra[0]!r}')


def _refuse_unknown_keys(field: str, values: dict[str, str], keys: Sequence[str]) -> None:
    extra = sorted(set(values) - set(keys))
    if extra:
        raise ValueError(f'{field}: unexpected value {extra[0]!r}')


def _float(field: str, values: dict[str, str], key: str) -> float:
    return parse_float(f'{field} value {key!r}', values[key])


def _int(field: str, values: dict[str, str], key: str) -> int:
    return parse_int(f'{field} value {key!r}', values[key])


def _bool(field: str, values: dict[str, str], key: str) -> bool:
    return parse_bool(f'{field} value {key!r}', values[key])


def _point(field: str, values: dict[str, str], prefix: str) -> tuple[float, float, float]:
    return (_float(field, values, f'{prefix}_x'), _float(field, values, f'{prefix}_y'),
            _float(field, values, f'{prefix}_z'))


# LegState --------------------------------------------------------------------------------

def _stance_fields() -> set[str]:
    return {item.name for item in dataclasses.fields(LegState)} & {'feet', 'body'}


def leg_state_to_msg(state: LegState, *, frame_id: str = MAP_FRAME) -> DiagnosticArray:
    """Return a LegState as a DiagnosticArray with one status per leg (see module docstring).

    When the state carries its stance, each leg status also has ``foot_x``, ``foot_y``,
    ``foot_z`` and a ``body`` status has ``x``, ``y``, ``yaw`` (map frame).
    """
    state = validate_leg_state(state)
    feet = getattr(state, 'feet', ())
    body = getattr(state, 'body', None)
    statuses = []
    for leg, name in enumerate(LEG_NAMES):
        p, r = state.p[leg], state.r[leg]
        stuck = p == 0.0
        message = f'p={p:.3f} m r={r:.2f}' + (' (no safe step)' if stuck else '')
        values = [('p', format_float(p)), ('r', format_float(r)), ('step', str(state.step))]
        if feet:
            values += [(key, format_float(value)) for key, value in zip(_FOOT_KEYS, feet[leg])]
        statuses.append(_status(
            name, DiagnosticStatus.WARN if stuck else DiagnosticStatus.OK, message, values))
    if body is not None:
        x, y, yaw = body
        statuses.append(_status(
            BODY_STATUS, DiagnosticStatus.OK, f'body at ({x:.3f}, {y:.3f}) yaw={yaw:.3f}',
            [(key, format_float(value)) for key, value in zip(_BODY_KEYS, body)]))
    return DiagnosticArray(header=header_to_msg(state.stamp_ns, frame_id), status=statuses)


def leg_state_from_msg(msg: DiagnosticArray) -> LegState:
    """Return the LegState carried by ``msg``; ValueError naming the bad status or value."""
    kind = 'LegState'
    statuses = _statuses(msg, kind)
    stance = _stance_fields()
    _require_statuses(kind, statuses, LEG_NAMES,
                      known=(BODY_STATUS,) if 'body' in stance else ())
    with_feet = 'feet' in stance and any('foot_x' in statuses[name] for name in LEG_NAMES)
    keys = ('p', 'r', 'step', *(_FOOT_KEYS if with_feet else ()))
    steps, p, r, feet = [], [], [], []
    for name in LEG_NAMES:
        field = f'{kind} status {name!r}'
        values = statuses[name]
        require_keys(field, values, keys)
        _refuse_unknown_keys(field, values, keys)
        p.append(_float(field, values, 'p'))
        r.append(_float(field, values, 'r'))
        steps.append(_int(field, values, 'step'))
        if with_feet:
            feet.append(_point(field, values, 'foot'))
    if len(set(steps)) != 1:
        raise ValueError(f'{kind}: the legs disagree on step: {steps!r}')
    extra: dict[str, Any] = {}
    if with_feet:
        extra['feet'] = tuple(feet)
    if BODY_STATUS in statuses:
        field = f'{kind} status {BODY_STATUS!r}'
        values = statuses[BODY_STATUS]
        require_keys(field, values, _BODY_KEYS)
        _refuse_unknown_keys(field, values, _BODY_KEYS)
        extra['body'] = tuple(_float(field, values, key) for key in _BODY_KEYS)
    return validate_leg_state(LegState(
        step=steps[0], stamp_ns=stamp_from_msg(msg.header.stamp), p=tuple(p), r=tuple(r),
        **extra))


# GaitDecision ----------------------------------------------------------------------------

def gait_decision_to_msg(decision: GaitDecision, *, frame_id: str = MAP_FRAME
                         ) -> DiagnosticArray:
    """Return a GaitDecision as a DiagnosticArray: a ``decision`` status, then one per leg.

    >>> decision = GaitDecision(
    ...     step=7, stamp_ns=0, lift=(True, False, False, True, True, False),
    ...     targets=((0.1, -0.2, 0.0),) * 6, body_advance=0.05, method='qlearning')
    >>> msg = gait_decision_to_msg(decision)
    >>> msg.status[0].message
    'qlearning: R1+L2+R3, l=0.050 m, margin=0.000 m'
    >>> gait_decision_from_msg(msg) == decision
    True
    """
    decision = validate_gait_decision(decision)
    index = action_to_index(decision.lift)
    name = action_names(index)
    statuses = [_status(
        DECISION_STATUS, DiagnosticStatus.OK,
        f'{decision.method}: {name}, l={decision.body_advance:.3f} m, '
        f'margin={decision.margin:.3f} m',
        [('step', str(decision.step)), ('method', decision.method), ('action', name),
         ('action_index', str(index)), ('body_advance', format_float(decision.body_advance)),
         ('margin', format_float(decision.margin))])]
    for leg, leg_name in enumerate(LEG_NAMES):
        x, y, z = decision.targets[leg]
        lifted = decision.lift[leg]
        statuses.append(_status(
            leg_name, DiagnosticStatus.OK,
            f'{"swing to" if lifted else "stance at"} ({x:.3f}, {y:.3f}, {z:.3f})',
            [('lift', format_bool(lifted)), ('target_x', format_float(x)),
             ('target_y', format_float(y)), ('target_z', format_float(z))]))
    return DiagnosticArray(header=header_to_msg(decision.stamp_ns, frame_id), status=statuses)


def gait_decision_from_msg(msg: DiagnosticArray) -> GaitDecision:
    """Return the GaitDecision carried by ``msg``; the action must agree with the lifts."""
    kind = 'GaitDecision'
    statuses = _statuses(msg, kind)
    _require_statuses(kind, statuses, (DECISION_STATUS, *LEG_NAMES))
    field = f'{kind} status {DECISION_STATUS!r}'
    summary = statuses[DECISION_STATUS]
    require_keys(field, summary, _DECISION_KEYS)
    _refuse_unknown_keys(field, summary, _DECISION_KEYS)
    lift, targets = [], []
    leg_keys = ('lift', 'target_x', 'target_y', 'target_z')
    for name in LEG_NAMES:
        leg_field = f'{kind} status {name!r}'
        values = statuses[name]
        require_keys(leg_field, values, leg_keys)
        _refuse_unknown_keys(leg_field, values, leg_keys)
        lift.append(_bool(leg_field, values, 'lift'))
        targets.append(_point(leg_field, values, 'target'))
    index = _int(field, summary, 'action_index')
    if index != action_to_index(lift):
        raise ValueError(f"{field} value 'action_index': expected {action_to_index(lift)} "
                         f'(the lift values of the legs), got {index!r}')
    if summary['action'] != action_names(index):
        raise ValueError(f"{field} value 'action': expected {action_names(index)!r}, "
                         f'got {summary["action"]!r}')
    return validate_gait_decision(GaitDecision(
        step=_int(field, summary, 'step'), stamp_ns=stamp_from_msg(msg.header.stamp),
        lift=tuple(lift), targets=tuple(targets),
        body_advance=_float(field, summary, 'body_advance'), method=summary['method'],
        margin=_float(field, summary, 'margin')))


# StepOutcome -----------------------------------------------------------------------------

def _outcome_level(outcome: StepOutcome) -> bytes:
    if outcome.forbidden_contact:
        return DiagnosticStatus.ERROR
    if not outcome.executed or outcome.deadlock:
        return DiagnosticStatus.WARN
    return DiagnosticStatus.OK


def _outcome_message(outcome: StepOutcome) -> str:
    head = ('executed' if outcome.executed else f'refused: {outcome.reason or "no reason"}')
    flags = [flag for flag, value in (('FORBIDDEN CONTACT', outcome.forbidden_contact),
                                      ('deadlock', outcome.deadlock),
                                      ('goal reached', outcome.reached_goal)) if value]
    return (f'{head}, l={outcome.body_advance:.3f} m (predicted {outcome.predicted_advance:.3f}'
            f' m), margin={outcome.margin:.3f} m' + ''.join(f', {flag}' for flag in flags))


def step_outcome_to_msg(outcome: StepOutcome, *, frame_id: str = MAP_FRAME) -> DiagnosticArray:
    """Return a StepOutcome as a DiagnosticArray: an ``outcome`` status, then one per leg.

    >>> outcome = StepOutcome(
    ...     step=7, stamp_ns=0, executed=False, reason='interlock', body_advance=0.0,
    ...     predicted_advance=0.05, margin=0.04, feet=((0.0, 0.0, 0.0),) * 6)
    >>> msg = step_outcome_to_msg(outcome)
    >>> msg.status[0].level == DiagnosticStatus.WARN, msg.status[0].message
    (True, 'refused: interlock, l=0.000 m (predicted 0.050 m), margin=0.040 m')
    >>> step_outcome_from_msg(msg) == outcome
    True
    """
    outcome = validate_step_outcome(outcome)
    values = [
        ('step', str(outcome.step)), ('executed', format_bool(outcome.executed)),
        ('reason', outcome.reason), ('body_advance', format_float(outcome.body_advance)),
        ('predicted_advance', format_float(outcome.predicted_advance)),
        ('margin', format_float(outcome.margin)),
        ('forbidden_contact', format_bool(outcome.forbidden_contact)),
        ('reached_goal', format_bool(outcome.reached_goal)),
        ('deadlock', format_bool(outcome.deadlock))]
    values += [(EXTRAS_PREFIX + key, value) for key, value in outcome.extras.items()]
    statuses = [_status(OUTCOME_STATUS, _outcome_level(outcome), _outcome_message(outcome),
                        values)]
    for leg, name in enumerate(LEG_NAMES):
        x, y, z = outcome.feet[leg]
        statuses.append(_status(
            name, DiagnosticStatus.OK, f'foot at ({x:.3f}, {y:.3f}, {z:.3f})',
            [('foot_x', format_float(x)), ('foot_y', format_float(y)),
             ('foot_z', format_float(z))]))
    return DiagnosticArray(header=header_to_msg(outcome.stamp_ns, frame_id), status=statuses)


def step_outcome_from_msg(msg: DiagnosticArray) -> StepOutcome:
    """Return the StepOutcome carried by ``msg``; ValueError naming the bad status or value."""
    kind = 'StepOutcome'
    statuses = _statuses(msg, kind)
    _require_statuses(kind, statuses, (OUTCOME_STATUS, *LEG_NAMES))
    field = f'{kind} status {OUTCOME_STATUS!r}'
    summary = statuses[OUTCOME_STATUS]
    require_keys(field, summary, _OUTCOME_KEYS)
    extras = {key[len(EXTRAS_PREFIX):]: value for key, value in summary.items()
              if key.startswith(EXTRAS_PREFIX)}
    _refuse_unknown_keys(field, summary,
                         _OUTCOME_KEYS + tuple(EXTRAS_PREFIX + key for key in extras))
    feet = []
    leg_keys = ('foot_x', 'foot_y', 'foot_z')
    for name in LEG_NAMES:
        leg_field = f'{kind} status {name!r}'
        values = statuses[name]
        require_keys(leg_field, values, leg_keys)
        _refuse_unknown_keys(leg_field, values, leg_keys)
        feet.append(_point(leg_field, values, 'foot'))
    return validate_step_outcome(StepOutcome(
        step=_int(field, summary, 'step'), stamp_ns=stamp_from_msg(msg.header.stamp),
        executed=_bool(field, summary, 'executed'), reason=summary['reason'],
        body_advance=_float(field, summary, 'body_advance'),
        predicted_advance=_float(field, summary, 'predicted_advance'),
        margin=_float(field, summary, 'margin'), feet=tuple(feet),
        forbidden_contact=_bool(field, summary, 'forbidden_contact'),
        reached_goal=_bool(field, summary, 'reached_goal'),
        deadlock=_bool(field, summary, 'deadlock'), extras=extras))


# Admissible actions ----------------------------------------------------------------------

def admissible_actions_to_msg(step: int, stamp_ns: int,
                              actions: Sequence[tuple[int, float]], *,
                              frame_id: str = BASE_FRAME) -> DiagnosticArray:
    """Return the admissible set of stance ``step`` as an ``admissible`` status plus one each.

    ``actions`` are ``(action_index, predicted_advance)`` pairs, kept in the given order.

    >>> msg = admissible_actions_to_msg(3, 0, [(25, 0.05), (38, 0.04)])
    >>> [status.name for status in msg.status]
    ['admissible', 'R1+L2+R3', 'L1+R2+L3']
    >>> admissible_actions_from_msg(msg).actions
    ((25, 0.05), (38, 0.04))
    """
    value = validate_admissible_actions(
        AdmissibleActions(step=step, stamp_ns=stamp_ns, actions=tuple(actions)))
    count = len(value.actions)
    statuses = [_status(
        ADMISSIBLE_STATUS, DiagnosticStatus.OK if count else DiagnosticStatus.WARN,
        f'{count} admissible actions' if count else 'no admissible action (deadlock)',
        [('step', str(value.step)), ('count', str(count))])]
    for index, advance in value.actions:
        statuses.append(_status(
            action_names(index), DiagnosticStatus.OK, f'l={advance:.3f} m',
            [('action_index', str(index)), ('predicted_advance', format_float(advance))]))
    return DiagnosticArray(header=header_to_msg(value.stamp_ns, frame_id), status=statuses)


def admissible_actions_from_msg(msg: DiagnosticArray) -> AdmissibleActions:
    """Return the admissible set carried by ``msg``, actions in message order."""
    kind = 'AdmissibleActions'
    statuses = _statuses(msg, kind)
    _require_statuses(kind, statuses, (ADMISSIBLE_STATUS,), allow_others=True)
    field = f'{kind} status {ADMISSIBLE_STATUS!r}'
    summary = statuses[ADMISSIBLE_STATUS]
    require_keys(field, summary, ('step', 'count'))
    _refuse_unknown_keys(field, summary, ('step', 'count'))
    actions = []
    for status in msg.status:
        if status.name == ADMISSIBLE_STATUS:
            continue
        action_field = f'{kind} status {status.name!r}'
        values = statuses[status.name]
        require_keys(action_field, values, ('action_index', 'predicted_advance'))
        _refuse_unknown_keys(action_field, values, ('action_index', 'predicted_advance'))
        index = _int(action_field, values, 'action_index')
        _check_action_index(action_field, index)
        if status.name != action_names(index):
            raise ValueError(f'{action_field}: name disagrees with action_index {index}, '
                             f'expected {action_names(index)!r}')
        actions.append((index, _float(action_field, values, 'predicted_advance')))
    count = _int(field, summary, 'count')
    if count != len(actions):
        raise ValueError(f"{field} value 'count': expected {len(actions)}, got {count!r}")
    return validate_admissible_actions(AdmissibleActions(
        step=_int(field, summary, 'step'), stamp_ns=stamp_from_msg(msg.header.stamp),
        actions=tuple(actions)))


def _check_action_index(field: str, index: int) -> None:
    try:
        index_to_action(index)
    except ValueError as error:
        raise ValueError(f"{field} value 'action_index': {error}") from None
