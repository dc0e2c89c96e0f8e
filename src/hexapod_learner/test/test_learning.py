"""Alg. 3 learns faster than Alg. 2 on a fixed seed, and Alg. 2 improves as it cools."""

from hexapod_learner.policies.qlearning import QLearningConfig, QLearningPolicy
from hexapod_learner.policies.stochastic import StochasticConfig, StochasticQPolicy
from hexapod_learner.tools.train import first_pass_reaching, train
from learner_terrains import model_of, random_minefield


def test_alg3_learns_faster_than_alg2_on_a_fixed_seed():
    model = model_of(random_minefield(3, 40, cols=200))
    models = [('field', model)]
    alg2 = train(QLearningPolicy(QLearningConfig(seed=0, temperature_decay=0.995)), models,
                 passes=80)
    alg3 = train(StochasticQPolicy(StochasticConfig(seed=0)), models, passes=20)
    reach2 = first_pass_reaching(alg2, 0.95)
    reach3 = first_pass_reaching(alg3, 0.95)
    assert reach3 is not None
    assert reach2 is None or reach3 < reach2
    # The distance walked while learning: Alg. 3's first passes beat Alg. 2's.
    early2 = sum(r.distance for r in alg2[:10]) / 10
    early3 = sum(r.distance for r in alg3[:10]) / 10
    assert early3 > early2
    # Alg. 2 improves as its temperature falls.
    late2 = sum(r.distance for r in alg2[-10:]) / 10
    assert late2 > early2
