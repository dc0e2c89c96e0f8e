"""The learner and sim nodes, each alone as a process, driven from a test node over real topics.

The test node plays the rest of the graph: it publishes the terrain (latched, as the terrain
node would), the leg states the planner would publish, or the decisions the learner would,
all built from a :class:`~hexapod_planner.model.WalkingModel` of the same generated terrain.
"""

import math

from diagnostic_msgs.msg import DiagnosticArray
from geometry_msgs.msg import PoseArray
import pytest
from rcl_interfaces.srv import SetParameters
from rclpy.parameter import Parameter
from std_msgs.msg import String
from std_srvs.srv import SetBool, Trigger

from hexapod_learner.factory import make_policy, save_policy_tables
from hexapod_learner.tables import load_tables
from hexapod_msgs_py import names
from hexapod_msgs_py.conversions import (footholds_from_msg, gait_decision_from_msg,
                                         gait_decision_to_msg, leg_state_to_msg,
                                         step_outcome_from_msg)
from hexapod_msgs_py.domain import GaitDecision, LegState
from hexapod_msgs_py.legs import index_to_action, LEG_NAMES
from hexapod_msgs_py.qos import qos_for_topic
from hexapod_planner.model import WalkingModel
from hexapod_terrain.generators import generate
from hexapod_terrain.messages import publish_terrain
from rosenv import node_process, wait_for

pytestmark = [pytest.mark.ros, pytest.mark.slow]

SPEC = 'minefield:length=2.5,density=4'
SEED = 4


@pytest.fixture(scope='module')
def terrain():
    """Return the generated terrain every test of this module walks on."""
    return generate(SPEC, seed=SEED)


@pytest.fixture(scope='module')
def model(terrain):
    """Return the walking model of the terrain (the nodes build the same one from topics)."""
    return WalkingModel(terrain)


def _publish_terrain(probe, terrain):
    """Publish the terrain's three latched messages from the test node, as the terrain node."""
    return publish_terrain(probe.node, terrain, stamp_ns=1_000)


def _collect(probe, msg_type, topic, store, convert=None):
    def keep(msg):
        store.append(convert(msg) if convert else msg)
    return probe.node.create_subscription(msg_type, topic, keep, qos_for_topic(topic))


def _call(probe, client, request, timeout=20.0):
    assert client.wait_for_service(timeout_sec=timeout), f'{client.srv_name} never appeared'
    future = client.call_async(request)
    assert wait_for(future.done, probe, timeout), f'{client.srv_name} did not answer'
    return future.result()


def _set_parameter(probe, node_name, name, value):
    client = probe.node.create_client(SetParameters, f'/{node_name}/set_parameters')
    answer = _call(probe, client, SetParameters.Request(
        parameters=[Parameter(name, value=value).to_parameter_msg()]))
    return answer.results[0]


def _leg_state(model, state, *, step, stamp_ns):
    """Return the LegState the planner would publish for a model stance."""
    p, r = model.leg_state(state)
    pose = model.body_pose(state)
    return LegState(step=step, stamp_ns=stamp_ns, p=p, r=r, feet=model.feet_points(state),
                    body=(pose.x, pose.y, pose.yaw))


def _with_value(msg, status_name, key, value):
    """Return ``msg`` with one key-value pair replaced (bypassing the validating conversion)."""
    for status in msg.status:
        if status.name == status_name:
            for pair in status.values:
                if pair.key == key:
                    pair.value = value
                    return msg
    raise KeyError((status_name, key))


def _logged(proc, text):
    return any(text in line for line in proc.lines)


# -- the learner ------------------------------------------------------------------------------

def test_learner_decides_drops_bad_input_and_obeys_services(ros_probe, ros_domain, tmp_path,
                                                            terrain, model):
    table = tmp_path / 'tables.hexq'
    with node_process('hexapod_learner.learner_node', '-p', 'method:=heuristic',
                      '-p', f'table:={table}', domain_id=ros_domain) as learner:
        decisions = []
        _collect(ros_probe, DiagnosticArray, names.GAIT_DECISION_TOPIC, decisions,
                 gait_decision_from_msg)
        decide_now = ros_probe.node.create_client(Trigger, names.DECIDE_NOW_SERVICE)
        set_learning = ros_probe.node.create_client(SetBool, names.SET_LEARNING_SERVICE)
        save_tables = ros_probe.node.create_client(Trigger, names.SAVE_TABLES_SERVICE)

        # No stance yet: decide-now says so instead of inventing a decision.
        early = _call(ros_probe, decide_now, Trigger.Request())
        assert not early.success and 'no stance' in early.message

        _publish_terrain(ros_probe, terrain)
        states = ros_probe.node.create_publisher(DiagnosticArray, names.LEG_STATE_TOPIC,
                                                 qos_for_topic(names.LEG_STATE_TOPIC))
        # The learner subscribes before the terrain is in, so wait for it to match us.
        assert wait_for(lambda: states.get_subscription_count() > 0, ros_probe)
        state = model.initial_state()

        # Malformed leg states: a NaN p, then only five legs.  Both dropped, node alive.
        nan_msg = _with_value(leg_state_to_msg(_leg_state(model, state, step=3, stamp_ns=4_000)),
                              'R2', 'p', 'nan')
        states.publish(nan_msg)
        # The state topics keep only the latest value: let the first be read before the next.
        assert wait_for(lambda: any('dropped a malformed leg state' in line
                                    for line in learner.lines), ros_probe), learner.lines
        five_legs = leg_state_to_msg(_leg_state(model, state, step=3, stamp_ns=4_500))
        five_legs.status = [s for s in five_legs.status if s.name != 'L3']
        states.publish(five_legs)
        assert wait_for(lambda: sum('dropped a malformed leg state' in line
                                    for line in learner.lines) >= 2, ros_probe), learner.lines
        ros_probe.spin_for(0.5)
        assert decisions == [] and learner.running

        # A valid leg state: the decision answers its step and stamp, names its method and
        # puts every swing foot on a foothold, stance feet where they are.
        states.publish(leg_state_to_msg(_leg_state(model, state, step=3, stamp_ns=5_000)))
        assert wait_for(lambda: decisions, ros_probe), learner.lines
        first = decisions[-1]
        assert (first.step, first.stamp_ns) == (3, 5_000)
        assert first.method == 'heuristic'
        feet = model.feet_points(state)
        assert any(first.lift) and sum(first.lift) <= 3
        for leg, (lifted, target) in enumerate(zip(first.lift, first.targets)):
            assert model.footholds.is_foothold(target[0], target[1]), (LEG_NAMES[leg], target)
            if not lifted:
                assert target == pytest.approx(feet[leg])
        assert first.body_advance > 0.0

        # A run-time parameter change: heuristic -> tmap, no restart.  With learning off, a
        # T-map miss is answered by the heuristic and not stored, so the next one misses too.
        assert _set_parameter(ros_probe, 'learner_node', 'method', 'tmap').successful
        off = _call(ros_probe, set_learning, SetBool.Request(data=False))
        assert off.success, off.message

        def decide_once():
            count = len(decisions)
            answer = _call(ros_probe, decide_now, Trigger.Request())
            assert answer.success, answer.message
            assert wait_for(lambda: len(decisions) > count, ros_probe), learner.lines
            return decisions[-1]

        assert [decide_once().method for _ in range(2)] == ['heuristic', 'heuristic']
        # Learning on: the miss is stored, and the next decision is a T-map hit.
        on = _call(ros_probe, set_learning, SetBool.Request(data=True))
        assert on.success, on.message
        stored, hit = decide_once(), decide_once()
        assert (stored.method, hit.method) == ('heuristic', 'tmap')
        assert hit.lift == stored.lift and (hit.step, hit.stamp_ns) == (3, 5_000)

        # An unknown method is refused and the old one kept.
        refused = _set_parameter(ros_probe, 'learner_node', 'method', 'telepathy')
        assert not refused.successful and 'telepathy' in refused.reason
        assert decide_once().method == 'tmap'

        saved = _call(ros_probe, save_tables, Trigger.Request())
        assert saved.success, saved.message
        assert table.exists()
        loaded = load_tables(table, discretisation=model.discretisation, actions=model.actions)
        assert len(loaded.tables['tmap']) >= 1
        assert learner.running


def test_learner_refuses_a_corrupt_table_and_leaves_it_untouched(ros_probe, ros_domain,
                                                                 tmp_path, terrain, model):
    table = tmp_path / 'corrupt.hexq'
    garbage = b'HEXQ this is no table file \x00\xff\x10 truncated'
    table.write_bytes(garbage)
    with node_process('hexapod_learner.learner_node', '-p', 'method:=tmap',
                      '-p', f'table:={table}', domain_id=ros_domain) as learner:
        decisions = []
        _collect(ros_probe, DiagnosticArray, names.GAIT_DECISION_TOPIC, decisions)
        _publish_terrain(ros_probe, terrain)
        assert wait_for(lambda: _logged(learner, 'table file refused'), ros_probe), learner.lines
        # It still works (with empty tables), and learns something it could be tempted to save.
        states = ros_probe.node.create_publisher(DiagnosticArray, names.LEG_STATE_TOPIC,
                                                 qos_for_topic(names.LEG_STATE_TOPIC))
        states.publish(leg_state_to_msg(_leg_state(model, model.initial_state(), step=0,
                                                   stamp_ns=2_000)))
        assert wait_for(lambda: decisions, ros_probe), learner.lines
        assert learner.running
    assert learner.returncode == 0, learner.lines
    assert _logged(learner, 'not saving on shutdown'), learner.lines
    assert table.read_bytes() == garbage
    assert [p.name for p in tmp_path.iterdir()] == ['corrupt.hexq']  # no stray temporary file


def test_learner_decides_an_early_stance_with_its_loaded_table(ros_probe, ros_domain, tmp_path,
                                                               terrain, model):
    # A T-map whose only entry is the start stance: a hit is decided by 'tmap', a miss by
    # the heuristic.  The leg state comes before the terrain (as it may after a restart,
    # when both are replayed from the latched history): the table must be in by then.
    table = tmp_path / 'tables.hexq'
    policy = make_policy('tmap')
    state = model.initial_state()
    policy.decide(model, state)
    save_policy_tables(table, policy, model)
    with node_process('hexapod_learner.learner_node', '-p', 'method:=tmap',
                      '-p', 'learning:=false', '-p', f'table:={table}',
                      domain_id=ros_domain) as learner:
        decisions = []
        _collect(ros_probe, DiagnosticArray, names.GAIT_DECISION_TOPIC, decisions,
                 gait_decision_from_msg)
        states = ros_probe.node.create_publisher(DiagnosticArray, names.LEG_STATE_TOPIC,
                                                 qos_for_topic(names.LEG_STATE_TOPIC))
        assert wait_for(lambda: states.get_subscription_count() > 0, ros_probe)
        states.publish(leg_state_to_msg(_leg_state(model, state, step=0, stamp_ns=2_000)))
        ros_probe.spin_for(1.0)
        assert decisions == []  # no terrain yet
        _publish_terrain(ros_probe, terrain)
        assert wait_for(lambda: decisions, ros_probe), learner.lines
        assert decisions[0].method == 'tmap', learner.lines
        # The log line travels through the process's stdout pipe: give it time to arrive.
        assert wait_for(lambda: _logged(learner, 'loaded 1 table entries'), ros_probe, 10)


# -- the sim ----------------------------------------------------------------------------------

def test_sim_publishes_the_stance_and_executes_only_safe_current_decisions(
        ros_probe, ros_domain, terrain, model):
    with node_process('hexapod_sim.sim_node', '-p', 'backend:=kinematic',
                      domain_id=ros_domain) as sim:
        outcomes, footholds = [], []
        _collect(ros_probe, DiagnosticArray, names.STEP_OUTCOME_TOPIC, outcomes,
                 step_outcome_from_msg)
        _collect(ros_probe, PoseArray, names.FOOTHOLDS_TOPIC, footholds,
                 lambda msg: (msg.header.stamp, footholds_from_msg(msg)))
        _publish_terrain(ros_probe, terrain)

        # The initial stance: a reset outcome naming step 0 and its stamp, and the footholds.
        assert wait_for(lambda: outcomes and footholds, ros_probe, 30), sim.lines
        reset = outcomes[-1]
        assert not reset.executed and reset.reason.startswith('reset')
        assert reset.extras['next_step'] == '0'
        stamp = int(reset.extras['next_stamp_ns'])
        assert reset.stamp_ns == stamp > 0
        state = model.initial_state()
        start_feet = model.feet_points(state)
        for actual, expected in zip(footholds[-1][1], start_feet):
            assert actual == pytest.approx(expected, abs=1e-6)
        assert float(reset.extras['body_x']) == pytest.approx(model.body_pose(state).x)

        # robot_description is latched: a subscriber that comes late still gets the URDF.
        descriptions = []
        _collect(ros_probe, String, names.ROBOT_DESCRIPTION_TOPIC, descriptions)
        assert wait_for(lambda: descriptions, ros_probe), sim.lines
        assert '<robot' in descriptions[-1].data and 'r1_foot' in descriptions[-1].data.lower()

        best = max(model.evaluate_all(state), key=lambda t: t.advance)
        valid = GaitDecision(step=0, stamp_ns=stamp, lift=index_to_action(best.action),
                             targets=model.feet_points(best.next_state),
                             body_advance=best.advance, method='heuristic', margin=best.margin)
        decisions = ros_probe.node.create_publisher(DiagnosticArray, names.GAIT_DECISION_TOPIC,
                                                    qos_for_topic(names.GAIT_DECISION_TOPIC))
        assert wait_for(lambda: decisions.get_subscription_count() > 0, ros_probe)

        # Stale: the right step with another stamp, and another step with the right stamp.
        seen = len(outcomes)
        decisions.publish(gait_decision_to_msg(_replace(valid, stamp_ns=stamp - 1)))
        decisions.publish(gait_decision_to_msg(_replace(valid, step=5)))
        assert wait_for(lambda: sum('dropped a stale gait decision' in line
                                    for line in sim.lines) >= 2, ros_probe), sim.lines
        ros_probe.spin_for(0.5)
        assert len(outcomes) == seen and sim.running

        # A swing foot onto a mine: the interlock refuses it, with the reason, and nothing moves.
        mine = terrain.mines[0]
        swing = valid.lift.index(True)
        targets = list(valid.targets)
        targets[swing] = (mine.x, mine.y, float(terrain.elevation_at(mine.x, mine.y)))
        feet_seen = len(footholds)
        decisions.publish(gait_decision_to_msg(_replace(valid, targets=tuple(targets))))
        assert wait_for(lambda: len(outcomes) > seen, ros_probe), sim.lines
        refused = outcomes[-1]
        assert not refused.executed
        assert refused.reason.startswith('interlock') and 'mine' in refused.reason
        assert LEG_NAMES[swing] in refused.reason
        assert (refused.step, refused.stamp_ns) == (0, stamp)
        assert refused.extras['next_step'] == '0' and refused.extras['next_stamp_ns'] == str(stamp)
        assert not refused.forbidden_contact
        for actual, expected in zip(refused.feet, start_feet):
            assert actual == pytest.approx(expected, abs=1e-6)
        ros_probe.spin_for(0.3)
        assert len(footholds) == feet_seen  # no new stance

        # The valid decision for the current stance is executed and the next stance published.
        decisions.publish(gait_decision_to_msg(valid))
        assert wait_for(lambda: len(outcomes) > seen + 1 and len(footholds) > feet_seen,
                        ros_probe), sim.lines
        done = outcomes[-1]
        assert done.executed and done.reason == '' and (done.step, done.stamp_ns) == (0, stamp)
        assert done.body_advance == pytest.approx(best.advance)
        assert done.extras['next_step'] == '1'
        next_stamp = int(done.extras['next_stamp_ns'])
        assert next_stamp > stamp
        stamp_msg, feet = footholds[-1]
        assert stamp_msg.sec * 1_000_000_000 + stamp_msg.nanosec == next_stamp
        for actual, expected in zip(feet, model.feet_points(best.next_state)):
            assert actual == pytest.approx(expected, abs=1e-6)
        for actual in done.feet:
            assert model.footholds.is_foothold(actual[0], actual[1])
        assert not math.isnan(done.margin) and sim.running


def _replace(decision, **changes):
    import dataclasses
    return dataclasses.replace(decision, **changes)
