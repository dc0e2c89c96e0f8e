"""The per-model memo of the policies lives exactly as long as its walking model."""

import gc
import weakref

from hexapod_learner.factory import make_policy
from hexapod_learner.policy import cache_for
from hexapod_planner.model import WalkingModel
from learner_terrains import flat


def test_a_dropped_model_and_its_cache_are_garbage_collected():
    policy = make_policy('heuristic')
    models, caches = [], []
    for _ in range(3):
        model = WalkingModel(flat(cols=60, rows=40))
        state = model.initial_state()
        assert policy.decide(model, state).transition is not None
        cache = cache_for(model)
        assert cache.model is model and cache_for(model) is cache
        models.append(weakref.ref(model))
        caches.append(weakref.ref(cache))
        del model, state, cache
    gc.collect()
    assert [ref() for ref in models] == [None, None, None]
    assert [ref() for ref in caches] == [None, None, None]
