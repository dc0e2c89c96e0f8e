"""The learner node's core without ROS: table file, parameter changes, services' answers."""

from dataclasses import dataclass
import os
from typing import Any

import pytest

from hexapod_learner.factory import make_policy, save_policy_tables
from hexapod_learner.learner_core import LearnerCore, learning_reply, Reply
from hexapod_learner.node_params import PARAMS
from hexapod_learner.policy import policy_tables, prepare_for, PreparedPolicy
from hexapod_learner.table_store import table_entries
from hexapod_learner.tables import save_tables
from hexapod_msgs_py.domain import LegState
from hexapod_planner.model import Discretisation, WalkingModel
from hexapod_terrain.generators import generate

SPEC = 'minefield:length=2.5,density=2'
GARBAGE = b'HEXQ this is no table file \x00\xff\x10 truncated'


@dataclass
class FakeTerrain:
    """What the core reads of the node's TerrainAssembler."""

    terrain: Any = None
    stamp_ns: int | None = None
    new_walk: bool = False


class Log(list):
    """A ``log(level, text)`` that keeps the lines."""

    def __call__(self, level, text):
        self.append((level, text))

    def texts(self, level):
        return [text for lvl, text in self if lvl == level]


@pytest.fixture(scope='module')
def terrain():
    return generate(SPEC)


def _core(terrain=None, **values):
    log = Log()
    source = FakeTerrain()
    defaults = {p.name: p.default for p in PARAMS}
    core = LearnerCore({**defaults, **values}, source, log=log)
    if terrain is not None:
        source.terrain, source.stamp_ns = terrain, 9
        core.on_terrain()
    return core, log


def _stance(model, *, step=0, stamp_ns=2_000):
    state = model.initial_state()
    p, r = model.leg_state(state)
    pose = model.body_pose(state)
    return LegState(step=step, stamp_ns=stamp_ns, p=p, r=r, feet=model.feet_points(state),
                    body=(pose.x, pose.y, pose.yaw))


def _trained_table(path, terrain, method='tmap'):
    """Write a table file with at least one entry, learnt on ``terrain``'s default model."""
    model = WalkingModel(terrain)
    policy = make_policy(method)
    policy.decide(model, model.initial_state())
    save_policy_tables(path, policy, model)
    return table_entries(policy)


# -- the table file ---------------------------------------------------------------------------

def test_a_corrupt_table_is_refused_left_as_it_is_and_not_saved_over_on_shutdown(
        terrain, tmp_path):
    table = tmp_path / 'corrupt.hexq'
    table.write_bytes(GARBAGE)
    core, log = _core(terrain, method='tmap', table=str(table))
    refused = log.texts('error')
    assert len(refused) == 1 and refused[0].startswith(
        'table file refused, starting with empty tables; the file is left as it is and will '
        'not be overwritten: ')
    assert str(table) in refused[0]
    # It still decides (and learns a T-map entry it could be tempted to save).
    assert core.on_stance(_stance(core.model))
    assert table_entries(core.policy) > 0
    assert core.close() == ''
    assert 'not saving on shutdown: the table file was refused at start' in log.texts('warning')
    assert table.read_bytes() == GARBAGE
    assert [p.name for p in tmp_path.iterdir()] == ['corrupt.hexq']


def test_a_good_table_is_loaded_once_the_terrain_is_in_and_saved_on_shutdown(
        terrain, tmp_path):
    table = tmp_path / 'tables.hexq'
    entries = _trained_table(table, terrain)
    core, log = _core(method='tmap', table=str(table))
    assert log.texts('info') == [f'decision method tmap, learning on; tables from {table} '
                                 '(loaded once the terrain is in)']
    assert table_entries(core.policy) == 0
    core.on_terrain()  # no terrain in the source yet: nothing happens
    assert core.model is None
    core.terrain.terrain, core.terrain.stamp_ns = terrain, 9
    core.on_terrain()
    assert f'loaded {entries} table entries from {table}' in log.texts('info')
    assert table_entries(core.policy) == entries
    assert core.close() == f'saved {entries} table entries to {table} on shutdown'


def test_a_save_is_atomic_a_failed_write_leaves_the_old_table(terrain, tmp_path, monkeypatch):
    table = tmp_path / 'tables.hexq'
    core, log = _core(terrain, method='tmap', table=str(table))
    core.on_stance(_stance(core.model))
    assert core.save_tables() == Reply(True, f'tables saved to {table}')
    before = table.read_bytes()
    core.on_stance(_stance(core.model, step=1, stamp_ns=3_000))

    def disk_fails(fd):
        raise OSError(28, 'No space left on device')

    # The new bytes are written, then the disk fails before they are safely in place.
    monkeypatch.setattr(os, 'fsync', disk_fails)
    reply = core.save_tables()
    assert not reply.success
    assert reply.message.startswith(f'could not save {table}: ')
    assert 'No space left on device' in reply.message
    assert log.texts('error') == [reply.message]
    assert table.read_bytes() == before
    assert [p.name for p in tmp_path.iterdir()] == ['tables.hexq']


# -- services ---------------------------------------------------------------------------------

def test_services_in_the_wrong_state_are_refused_with_the_reason(terrain, tmp_path):
    core, log = _core(method='heuristic')
    assert core.decide_now() == Reply(False, 'no stance to decide for yet')
    assert core.save_tables() == Reply(False, 'no table path set (parameter table)')
    assert log.texts('error') == ['no table path set (parameter table)']

    table = tmp_path / 'tables.hexq'
    core, _ = _core(method='heuristic', table=str(table))
    assert core.save_tables() == Reply(False, 'method heuristic has no tables')
    core, _ = _core(method='tmap', table=str(table))
    assert core.save_tables() == Reply(
        False, 'no terrain yet: the tables are saved with the model they were learnt on')
    assert not table.exists()


def test_decide_now_answers_the_current_stance(terrain):
    core, _ = _core(terrain, method='heuristic', auto_decide=False)
    assert core.on_stance(_stance(core.model, step=0)) == []
    reply = core.decide_now()
    assert reply.success and reply.message == 'decided for stance 0'
    assert [(d.step, d.stamp_ns, d.method) for d in reply.decisions] == [(0, 2_000, 'heuristic')]


def test_learning_reply_says_what_was_switched_or_why_not():
    assert learning_reply(True, True, '') == Reply(True, 'learning on')
    assert learning_reply(False, True, '') == Reply(True, 'learning off')
    assert learning_reply(True, False, 'busy') == Reply(False, 'busy')


# -- parameters -------------------------------------------------------------------------------

def test_a_table_path_set_at_run_time_is_checked_then_loaded(terrain, tmp_path):
    core, log = _core(terrain, method='tmap')
    notes = tmp_path / 'notes.txt'
    notes.write_text('password: hunter2\n')
    reason = core.check_params({'table': str(notes)})
    assert 'notes.txt' in reason and 'not a hexapod_learner table file' in reason
    assert 'is a folder' in core.check_params({'table': str(tmp_path)})
    other = tmp_path / 'other.hexq'
    save_tables(other, {}, discretisation=Discretisation(3, 3), actions=core.model.actions)
    assert 'p levels' in core.check_params({'table': str(other)})
    assert notes.read_text() == 'password: hunter2\n'

    good = tmp_path / 'trained.hexq'
    entries = _trained_table(good, terrain)
    assert core.check_params({'table': str(good)}) == ''
    assert core.set_params({'table': str(good)}) == []
    assert table_entries(core.policy) == entries
    assert f'loaded {entries} table entries from {good}' in log.texts('info')
    assert core.save_tables() == Reply(True, f'tables saved to {good}')


def test_a_bad_method_or_geometry_is_refused_and_nothing_changes(terrain, tmp_path):
    core, _ = _core(terrain, method='tmap')
    policy = core.policy
    assert 'telepathy' in core.check_params({'method': 'telepathy'})
    assert core.check_params({'geometry_file': str(tmp_path / 'missing.yaml')})
    assert core.policy is policy and core.config.method == 'tmap'


def test_a_change_of_method_keeps_the_tables(terrain):
    core, log = _core(terrain, method='tmap')
    core.on_stance(_stance(core.model))
    tmap = dict(policy_tables(core.policy))['tmap']
    assert len(tmap) > 0
    assert core.check_params({'method': 'composed'}) == ''
    core.set_params({'method': 'composed'})
    assert core.policy.name == 'composed' and core.config.method == 'composed'
    assert len(policy_tables(core.policy)['tmap']) == len(tmap)
    assert 'decision method composed, learning True' in log.texts('info')


def test_switching_auto_decide_on_answers_the_waiting_stance(terrain):
    core, _ = _core(terrain, method='heuristic', auto_decide=False)
    assert core.on_stance(_stance(core.model)) == []
    decisions = core.set_params({'auto_decide': True})
    assert [d.step for d in decisions] == [0]
    assert core.set_params({'auto_decide': True}) == []  # already answered


def test_a_model_parameter_rebuilds_the_model_and_decides_again(terrain):
    core, _ = _core(terrain, method='heuristic')
    core.on_stance(_stance(core.model))
    old = core.model
    decisions = core.set_params({'reward_exponent': 2.0})
    assert core.model is not old and core.model.reward_exponent == 2.0
    assert [d.step for d in decisions] == [0]


# -- the step loop ----------------------------------------------------------------------------

def test_an_old_stance_is_ignored(terrain):
    core, _ = _core(terrain, method='heuristic')
    assert len(core.on_stance(_stance(core.model, stamp_ns=2_000))) == 1
    assert core.on_stance(_stance(core.model, stamp_ns=2_000)) == []
    assert core.on_stance(_stance(core.model, stamp_ns=1_000)) == []
    assert core.loop.decisions == 1


def test_a_stance_before_the_terrain_is_decided_with_the_loaded_table(terrain, tmp_path):
    table = tmp_path / 'tables.hexq'
    _trained_table(table, terrain)
    core, _ = _core(method='tmap', learning=False, table=str(table))
    model = WalkingModel(terrain)
    assert core.on_stance(_stance(model)) == []  # no terrain yet
    core.terrain.terrain, core.terrain.stamp_ns = terrain, 1
    assert [d.method for d in core.on_terrain()] == ['tmap']


# -- the optional prepare protocol ------------------------------------------------------------

def test_a_policy_that_prepares_is_prepared_when_the_terrain_is_in(terrain):
    assert isinstance(make_policy('composed'), PreparedPolicy)
    assert not isinstance(make_policy('heuristic'), PreparedPolicy)
    prepare_for(make_policy('heuristic'), WalkingModel(terrain))  # nothing to prepare: no-op
    core, _ = _core(terrain, method='composed')
    # The complexity profile is built before any decision was asked for.
    assert core.loop.decisions == 0
    assert core.policy.complexity._memo.get(core.model) is not None


def test_the_learner_core_refuses_a_run_time_change_of_the_shared_model():
    from hexapod_learner.learner_core import LearnerCore
    from hexapod_learner.node_params import PARAMS
    from hexapod_terrain.messages import TerrainAssembler
    values = {p.name: p.default for p in PARAMS}
    core = LearnerCore(values, TerrainAssembler())
    assert 'p_levels: the walking model' in core.check_params({'p_levels': 7})
    assert core.check_params({'p_levels': values['p_levels']}) == ''
