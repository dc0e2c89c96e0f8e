"""Table files: round trip, and truncated, foreign, other-version and other-model files refused."""

import os

import pytest

from hexapod_learner.factory import load_policy_tables, make_policy, save_policy_tables
from hexapod_learner.tables import (bytes_per_entry, CountTable, load_tables, QTable,
                                    save_tables, TableFormatError, TableMismatchError,
                                    TableVersionError)
from hexapod_planner.model import Discretisation
from learner_terrains import flat, model_of

LEVELS = Discretisation()
ACTIONS = (1, 2, 3, 5)


def tables():
    q = QTable(q_init=0.125)
    q.set_entry(12345678, 3, 0.1 + 0.2, 4)  # a float with no short decimal form
    q.set_entry(12345678, 5, -1e-300, 1)
    q.set_entry(3, 1, 2.5, 0)
    t = CountTable()
    t.add(99, 2, 3)
    t.add(99, 1)
    return {'q': q, 'tmap': t}


def test_round_trip_is_exact(tmp_path):
    path = save_tables(tmp_path / 'a.table', tables(), discretisation=LEVELS, actions=ACTIONS,
                       meta={'passes': 7})
    loaded = load_tables(path, discretisation=LEVELS, actions=ACTIONS)
    assert loaded.meta == {'passes': 7}
    q, t = loaded.tables['q'], loaded.tables['tmap']
    assert q.q_init == 0.125 and q.value(12345678, 3) == 0.1 + 0.2
    assert q.count(12345678, 3) == 4 and q.value(12345678, 5) == -1e-300
    assert list(q.rows()) == list(tables()['q'].rows())
    assert t.best(99) == 2 and t.count(99, 1) == 1
    assert not [p for p in os.listdir(tmp_path) if p.endswith('.tmp')]


def test_policy_round_trip_keeps_decisions_and_schedule(tmp_path):
    model = model_of(flat())
    policy = make_policy('q', seed=3)
    from hexapod_learner.episode import run_episode
    for _ in range(3):
        run_episode(model, policy, learn=True)
    save_policy_tables(tmp_path / 'q.table', policy, model)
    other = make_policy('q', seed=3)
    load_policy_tables(tmp_path / 'q.table', other, model)
    assert list(other.table.rows()) == list(policy.table.rows())
    assert other.decisions == policy.decisions


@pytest.mark.parametrize('cut', [10, 200, -5, -1])
def test_truncated_file_is_refused_and_the_loaded_table_is_untouched(tmp_path, cut):
    model = model_of(flat())
    path = tmp_path / 'q.table'
    policy = make_policy('q3')
    policy.table.set_entry(1, 1, 1.0, 1)
    save_policy_tables(path, policy, model)
    data = path.read_bytes()
    bad = tmp_path / 'cut.table'
    bad.write_bytes(data[:cut])
    before = list(policy.table.rows())
    with pytest.raises(TableFormatError, match='cut.table'):
        load_policy_tables(bad, policy, model)
    assert list(policy.table.rows()) == before
    assert path.read_bytes() == data


def test_corrupted_body_is_refused(tmp_path):
    path = save_tables(tmp_path / 'a.table', tables(), discretisation=LEVELS, actions=ACTIONS)
    data = bytearray(path.read_bytes())
    data[data.index(b'0.30000000000000004')] = ord('9')
    path.write_bytes(bytes(data))
    with pytest.raises(TableFormatError, match='checksum'):
        load_tables(path)


def test_foreign_file_is_refused(tmp_path):
    path = tmp_path / 'picture.png'
    path.write_bytes(b'\x89PNG\r\n\x1a\n' + bytes(range(256)))
    with pytest.raises(TableFormatError, match='picture.png.*not a hexapod_learner table'):
        load_tables(path)
    empty = tmp_path / 'empty.table'
    empty.write_bytes(b'')
    with pytest.raises(TableFormatError, match='empty.table'):
        load_tables(empty)


def test_other_version_is_refused(tmp_path):
    path = save_tables(tmp_path / 'a.table', tables(), discretisation=LEVELS, actions=ACTIONS)
    data = path.read_bytes().replace(b'HEXAPOD-LEARNER-TABLES 1\n', b'HEXAPOD-LEARNER-TABLES 2\n')
    path.write_bytes(data)
    with pytest.raises(TableVersionError, match='a.table.*version'):
        load_tables(path)


def test_table_of_another_model_is_refused(tmp_path):
    path = save_tables(tmp_path / 'a.table', tables(), discretisation=LEVELS, actions=ACTIONS)
    with pytest.raises(TableMismatchError, match='p levels'):
        load_tables(path, discretisation=Discretisation(p_levels=6))
    with pytest.raises(TableMismatchError, match='action set'):
        load_tables(path, actions=(1, 2, 3))


def test_missing_file_names_the_file(tmp_path):
    with pytest.raises(ValueError, match='nothere.table'):
        load_tables(tmp_path / 'nothere.table')


def test_failed_write_leaves_the_previous_file(tmp_path, monkeypatch):
    path = save_tables(tmp_path / 'a.table', tables(), discretisation=LEVELS, actions=ACTIONS)
    before = path.read_bytes()

    def broken(*args, **kwargs):
        raise OSError('disk full')

    monkeypatch.setattr(os, 'replace', broken)
    with pytest.raises(OSError, match='disk full'):
        save_tables(path, {'q': QTable()}, discretisation=LEVELS, actions=ACTIONS)
    assert path.read_bytes() == before
    assert sorted(os.listdir(tmp_path)) == ['a.table']


def test_memory_grows_with_entries_only():
    table = QTable()
    assert bytes_per_entry(table) == 0.0
    for key in range(1000):
        table.update(key * 1_000_003, key % 17, 1.0, 0.5)
    small = table.memory_bytes()
    for key in range(1000, 2000):
        table.update(key * 1_000_003, key % 17, 1.0, 0.5)
    assert len(table) == 2000
    # Linear in the entries (a key with one entry is the dearest case: two small dicts).
    assert 1.8 < table.memory_bytes() / small < 2.2
    assert 50 < bytes_per_entry(table) < 1000
    for action in range(17):  # a full row costs far less per entry
        table.update(5, action, 1.0, 0.5)
    dense = QTable()
    for action in range(17):
        dense.update(5, action, 1.0, 0.5)
    assert bytes_per_entry(dense) < 250
