"""hexapod_tune's discipline and output, and the headroom's proven lower bound."""

from hypothesis import given, settings, strategies as st
import pytest

from hexapod_learner.config import load_learner_config
from hexapod_learner.episode import run_episode
from hexapod_learner.factory import make_policy
from hexapod_learner.formulation import make_model
from hexapod_learner.policies.oracle import goal_body_index
from hexapod_learner.tools import suite, tune
from hexapod_learner.tools.headroom import beam_walk, largest_advance_cells, lower_bound_steps
from hexapod_terrain.generators import generate


def test_tune_refuses_held_out_and_burnt_seeds(capsys):
    for seeds in (suite.HELD_OUT_SEEDS, '5205', '310', suite.BASIC_HELD_OUT_SEEDS):
        with pytest.raises(SystemExit):
            tune.main(['--families', 'flat:length=2', '--seeds', seeds, '--workers', '1',
                       '--quiet'])
        assert 'held-out or burnt seeds' in capsys.readouterr().err
    assert not set(range(0, 20)) & tune.forbidden_seeds()
    assert not set(range(100, 120)) & tune.forbidden_seeds()


def test_tune_writes_a_parameter_file_the_learner_reads(tmp_path):
    out = tmp_path / 'tune'
    assert tune.main(['--families', 'flat:length=2', '--seeds', '100-101', '--trials', '3',
                      '--stages', '2', '--workers', '1', '--quiet', '--out', str(out)]) == 0
    config = load_learner_config(out / 'tuned.yaml')
    document = (out / 'tune.json').read_text()
    assert '"sampler": "TPE"' in document
    # The first trial is the suite's own settings; the file holds the suite settings beneath.
    assert config.stochastic.q_init_mode == 'heuristic'
    for name, (kind, low, high) in tune.SPACE.items():
        section, key = name.split('.')
        assert low <= getattr(getattr(config, section), key) <= high


def test_split_evenly_keeps_every_item_once():
    assert tune.split_evenly(list(range(5)), 2) == [[0, 1, 2], [3, 4]]
    assert tune.split_evenly([1], 3) == [[1]]


@settings(max_examples=5, deadline=None)
@given(st.sampled_from(['minefield:length=2.5', 'holes:length=2.5', 'stones:length=2.5',
                        'ditches:length=2.5']), st.integers(0, 10_000))
def test_no_walk_beats_the_lower_bound_and_no_step_the_largest_advance(family, seed):
    model = make_model(generate(family, seed=seed), 'source')
    most = largest_advance_cells(model)
    episode = run_episode(model, make_policy('heuristic'), max_steps=300, learn=False,
                          record=False, check_footholds=False)
    for before, after in zip(episode.states, episode.states[1:]):
        assert after.body - before.body <= most
    summary = episode.summary
    if summary.reached_goal:
        assert lower_bound_steps(model) <= summary.steps_to_goal
    assert lower_bound_steps(model) >= 1 or goal_body_index(
        model, model.initial_state()) <= model.initial_state().body


def test_the_beam_search_walks_no_more_steps_than_the_heuristic_on_flat_ground():
    model = make_model(generate('flat:length=2', seed=1), 'source')
    heuristic = run_episode(model, make_policy('heuristic'), max_steps=100, learn=False,
                            record=False, check_footholds=False).summary.steps_to_goal
    steps = beam_walk(model, width=200, max_steps=100)
    assert lower_bound_steps(model) <= steps <= heuristic


def test_the_figure_renderer_writes_seed_ranges_compactly():
    from hexapod_learner.tools.suite_report import seed_ranges

    assert seed_ranges([7, 1, 2, 3]) == '1-3, 7'
    assert seed_ranges(range(5200, 5220)) == '5200-5219'


def test_the_figure_renderer_names_validation_seeds_as_such():
    from hexapod_learner.tools.suite_report import seed_kind

    assert seed_kind({'test_seeds': [100, 109], 'basic_test_seeds': [100]}) == 'Validation'
    assert seed_kind({'test_seeds': list(range(5200, 5220)),
                      'basic_test_seeds': [5200]}) == 'Held-out'
    assert seed_kind({'test_seeds': [100], 'basic_test_seeds': [5200]}) == 'Held-out'
