"""The fast stance evaluations against the reference path, transition by transition.

:meth:`WalkingModel.evaluate_all`, on both fast paths (the compiled kernel of stance_kernel
and the pure-Python plans of stance_eval), must give the transitions
:meth:`WalkingModel.reference_evaluate_all` (step by step, today's code) gives: the same
actions, successor stances, advances, rewards, stability margins and foot progress, compared
with ``==`` (floats equal to the bit, up to the sign of a zero), on random terrains (mines,
elevation steps), geometries, stop distances and stances.
"""

import math
import os
import subprocess
import sys

from hypothesis import given, HealthCheck, settings, strategies as st
import numpy as np
import pytest

from hexapod_planner import jit
from hexapod_planner.geometry import Geometry
from hexapod_planner.model import InadmissibleAction, WalkingModel, WalkState
from hexapod_terrain.grid import TerrainError
from planner_terrains import flat, random_minefield

geometries = st.builds(
    lambda front, ws, foot_y, margin, cells, metres, radius, reach, height: Geometry(
        mount_x=(front, 0.0, -front), workspace_length=ws, foot_y=foot_y, stability_margin=margin,
        safety_margin_cells=cells, safety_margin=metres, foot_radius=radius, lateral_reach=reach,
        max_step_height=height),
    front=st.floats(0.22, 0.34), ws=st.floats(0.10, 0.28), foot_y=st.floats(0.22, 0.34),
    margin=st.floats(0.0, 0.06), cells=st.integers(0, 2), metres=st.floats(0.0, 0.04),
    radius=st.floats(0.008, 0.04), reach=st.floats(0.0, 0.06), height=st.floats(0.01, 0.1))


def terrain_of(seed: int, mines: int, steps: bool):
    """Return a random minefield, with random elevation blocks when ``steps``."""
    rng = np.random.default_rng(seed)
    terrain = random_minefield(rng, mines, cols=160, rows=56)
    if steps:
        for _ in range(6):
            col, row = int(rng.integers(40, 150)), int(rng.integers(0, 50))
            terrain.elevation[row:row + 8, col:col + 6] += np.float32(rng.uniform(0.0, 0.12))
    return terrain


def pure_twin(model: WalkingModel) -> WalkingModel:
    """Return the model's twin on the pure-Python fast path (stance_eval's plans)."""
    return WalkingModel(model.terrain, model.geometry, stop_distance=model.stop_distance,
                        footholds=model.footholds, compiled=False)


def both(model_fast: WalkingModel, model_ref: WalkingModel, state: WalkState,
         model_pure: WalkingModel):
    """Return what the fast and the reference path answer: transitions, or the error class.

    ``model_fast`` is the compiled path (where numba is on); ``model_pure``, on the
    pure-Python fast path, must answer as the reference does, which is checked here.
    """
    answers = []
    for model, evaluate in ((model_fast, model_fast.evaluate_all),
                            (model_ref, model_ref.reference_evaluate_all),
                            (model_pure, model_pure.evaluate_all)):
        try:
            answers.append(evaluate(state))
        except InadmissibleAction:
            answers.append(InadmissibleAction)
    assert answers[2] == answers[1]
    return answers[:2]


@settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(seed=st.integers(0, 2**32 - 1), mines=st.integers(0, 40), steps=st.booleans(),
       geometry=geometries, stop=st.one_of(st.none(), st.floats(0.0, 2.5)), data=st.data())
def test_fast_evaluation_equals_the_reference_on_random_walks(seed, mines, steps, geometry,
                                                              stop, data):
    terrain = terrain_of(seed, mines, steps)
    fast = WalkingModel(terrain, geometry, stop_distance=stop)
    reference = WalkingModel(terrain, geometry, stop_distance=stop, fast_evaluation=False,
                             footholds=fast.footholds)
    pure = pure_twin(fast)
    try:
        state = fast.initial_state()
    except TerrainError:
        return
    for _ in range(25):
        found, expected = both(fast, reference, state, pure)
        assert found == expected
        # Asked again: the memo answers the same.
        assert both(fast, reference, state, pure)[0] == expected
        moves = [t for t in expected if t.moved] if expected is not InadmissibleAction else []
        if not moves or fast.is_goal(state):
            break
        state = moves[data.draw(st.integers(0, len(moves) - 1))].next_state


@settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(seed=st.integers(0, 2**32 - 1), mines=st.integers(0, 30), steps=st.booleans(),
       data=st.data())
def test_fast_evaluation_equals_the_reference_on_random_stances(seed, mines, steps, data):
    # Stances the walks may never reach: each foot on any foothold of its workspace.
    terrain = terrain_of(seed, mines, steps)
    fast = WalkingModel(terrain)
    reference = WalkingModel(terrain, fast_evaluation=False, footholds=fast.footholds)
    pure = pure_twin(fast)
    for _ in range(10):
        body = fast.origin_index + data.draw(st.integers(0, 120))
        feet = []
        for leg, (back, front) in enumerate(fast.workspace_cells):
            choices = [k for k in range(body + back, body + front + 1)
                       if 0 <= k < fast.track_length and fast._valid[leg][k]]
            if not choices:
                break
            feet.append(choices[data.draw(st.integers(0, len(choices) - 1))])
        else:
            state = WalkState(body, tuple(feet))
            found, expected = both(fast, reference, state, pure)
            assert found == expected


def test_the_fast_models_use_the_compiled_kernel_where_numba_is_on():
    model = WalkingModel(flat())
    assert model.compiled == jit.enabled()
    assert not WalkingModel(flat(), compiled=False).compiled
    assert not WalkingModel(flat(), fast_evaluation=False).compiled


@pytest.mark.parametrize('switch, prefer', [('0', ''), ('', 'jit.prefer(False); ')],
                         ids=['HEXAPOD_JIT=0', 'prefer(False)'])
def test_hexapod_jit_0_selects_the_pure_path_without_importing_numba(switch, prefer):
    # prefer(False) is what the planner and sim nodes say before their first model.
    code = ('import sys; from hexapod_planner import jit; '
            'from hexapod_planner.model import WalkingModel; '
            f'from hexapod_terrain.generators import generate; {prefer}'
            "model = WalkingModel(generate('flat', seed=0)); "
            "print(model.compiled, type(model._evaluator).__name__, 'numba' in sys.modules)")
    result = subprocess.run([sys.executable, '-c', code], capture_output=True, text=True,
                            timeout=120, env={**os.environ, 'HEXAPOD_JIT': switch})
    assert result.stdout.split() == ['False', 'StanceEvaluator', 'False'], result.stderr


def test_the_environment_overrides_what_a_program_prefers(monkeypatch):
    try:
        monkeypatch.setenv(jit.ENV, '1')
        jit.prefer(False)
        assert not jit._switched_off()
        monkeypatch.setenv(jit.ENV, 'off')
        jit.prefer(True)
        assert jit._switched_off()
        monkeypatch.delenv(jit.ENV)
        assert not jit._switched_off()
        jit.prefer(False)
        assert jit._switched_off()
    finally:
        monkeypatch.undo()
        jit.prefer(True)


def test_the_compile_figures_render():
    data = {'import_cpu_s': 1.0, 'import_wall_s': 1.5, 'cold_cpu_s': 9.0, 'cold_wall_s': 12.0,
            'cached_cpu_s': 2.0, 'cached_wall_s': 2.5}
    assert 'cold cache 9.0 s (12.0 s of wall time)' in jit.render_compile(data)


@settings(max_examples=200, deadline=None)
@given(valid=st.lists(st.booleans(), min_size=30, max_size=30),
       elevation=st.lists(st.sampled_from([0.0, 0.02, 0.05, 0.2]), min_size=30, max_size=30),
       rule=st.sampled_from([1, 2]), foot=st.integers(0, 29), low=st.integers(-3, 32),
       high=st.integers(-3, 40), centre=st.integers(-3, 35))
def test_the_kernels_landing_rules_are_the_models(valid, elevation, rule, foot, low, high,
                                                  centre):
    # Landing rules 1 and 2 of the free formulation on dense gaps, where rule 2's ties (two
    # footholds as near the workspace centre) are frequent.
    from types import SimpleNamespace

    from hexapod_planner.stance_kernel import _ruled_landing

    track = SimpleNamespace(_valid=[valid], _elev=[elevation], track_length=len(valid),
                            geometry=SimpleNamespace(max_step_height=0.04))
    expected = WalkingModel._ruled_landing(track, rule, 0, foot, low, high, centre)
    found = _ruled_landing(np.array([valid], dtype=np.int64), np.array([elevation]), rule, 0,
                           foot, low, high, centre, len(valid) - 1, 0.04 + 1e-9)
    assert found == expected


def test_py_hypot_is_pythons_math_hypot_to_the_bit():
    # The kernel's edge lengths: CPython's own algorithm, not the C library's hypot (which
    # differs in the last bit on about 0.5% of these).
    from hexapod_planner.stance_kernel import py_hypot

    rng = np.random.default_rng(5)
    xs = np.concatenate([rng.integers(-30, 31, 3000) * 0.02, rng.standard_normal(3000)
                         * 10.0 ** rng.integers(-310, 300, 3000)])
    ys = np.concatenate([rng.integers(-4, 5, 3000) * 0.02 + rng.choice([0.56, 0.0], 3000),
                         rng.standard_normal(3000) * 10.0 ** rng.integers(-310, 300, 3000)])
    for x, y in zip(xs.tolist(), ys.tolist()):
        assert py_hypot(x, y) == math.hypot(x, y)


def test_the_memo_is_shared_between_stances_with_the_same_relative_feet():
    model = WalkingModel(flat(), compiled=False)
    state = model.initial_state()
    first = model.evaluate_all(state)
    shifted = WalkState(state.body + 5, tuple(k + 5 for k in state.feet))
    moved = model.evaluate_all(shifted)
    assert model._evaluator.plan_hits == 1 and model._evaluator.plan_misses == 1
    assert [t.advance for t in moved] == [t.advance for t in first]
    assert moved == model.reference_evaluate_all(shifted)
    model.clear_cache()
    assert model._evaluator.plan_hits == 0 and model.evaluate_all(state) == first
