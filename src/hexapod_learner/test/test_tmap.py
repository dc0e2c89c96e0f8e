"""The T-map (Alg. 1): a miss asks the heuristic and stores, a hit uses the stored action."""

from hexapod_learner.episode import run_episode
from hexapod_learner.policies.heuristic import HeuristicPolicy
from hexapod_learner.policies.tmap import TMapConfig, TMapPolicy
from hexapod_learner.policy import cache_for
from hexapod_learner.tables import CountTable
from learner_terrains import flat, model_of, random_minefield


def test_miss_then_hit_on_the_same_stance():
    model = model_of(flat())
    s0 = model.initial_state()
    policy = TMapPolicy()
    first = policy.decide(model, s0)
    assert first.method == 'heuristic' and first.info['hit'] is False
    assert first.action == HeuristicPolicy().decide(model, s0).action
    key = cache_for(model).key(s0)
    assert policy.table.count(key, first.action) == 1
    second = policy.decide(model, s0)
    assert second.method == 'tmap' and second.info['hit'] is True
    assert second.action == first.action
    assert policy.table.count(key, first.action) == 1  # a hit does not count again
    assert (policy.hits, policy.misses, policy.hit_rate) == (1, 1, 0.5)


def test_most_counted_action_wins_ties_to_lower_index():
    table = CountTable()
    table.add(7, 9)
    table.add(7, 3)
    assert table.best(7) == 3
    table.add(7, 9)
    assert table.best(7) == 9
    assert table.best(8) is None
    assert len(table) == 2 and table.states == 1


def test_stored_action_that_is_not_admissible_is_refused():
    model = model_of(flat())
    s0 = model.initial_state()
    table = CountTable()
    table.add(cache_for(model).key(s0), 63, 5)  # all six legs up: never admissible
    policy = TMapPolicy(table=table)
    decision = policy.decide(model, s0)
    assert decision.method == 'heuristic' and decision.info['refused'] is True
    assert model.admissible(s0, decision.action)
    assert policy.refused == 1 and policy.hits == 0


def test_read_only_table_does_not_store():
    model = model_of(flat())
    policy = TMapPolicy(TMapConfig(learning=False))
    policy.decide(model, model.initial_state())
    assert len(policy.table) == 0


def test_second_walk_hits_and_walks_the_same():
    model = model_of(random_minefield(3, 40))
    policy = TMapPolicy()
    first = run_episode(model, policy, max_steps=30)
    assert policy.hits + policy.misses == first.summary.steps
    second = run_episode(model, policy, max_steps=30)
    assert policy.hit_rate == 1.0
    assert [r.action for r in second.records] == [r.action for r in first.records]
    assert second.summary.methods == {'tmap': second.summary.steps}


def test_lookup_admissible_is_the_message_path():
    policy = TMapPolicy()
    policy.table.add(11, 5)
    assert policy.lookup_admissible(11, {5, 6}) == 5
    assert policy.lookup_admissible(11, {6}) is None
    assert policy.lookup_admissible(12, {5}) is None
    assert (policy.hits, policy.misses, policy.refused) == (1, 2, 1)
