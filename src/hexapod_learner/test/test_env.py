"""The Gymnasium environment: the env checker, seeded repeatability, the documented contract."""

import gymnasium
from gymnasium.utils.env_checker import check_env
import numpy as np
import pytest

from hexapod_learner.env import ENV_ID, HexapodTerrainEnv
from hexapod_planner.geometry import Geometry
from learner_terrains import flat, random_minefield, walled


def test_passes_the_env_checker():
    env = HexapodTerrainEnv(random_minefield(1, 40), max_steps=20)
    check_env(env, skip_render_check=False)


def test_registered_and_made_by_id():
    env = gymnasium.make(ENV_ID, terrain=flat(), max_steps=5)
    observation, info = env.reset(seed=0)
    assert env.observation_space.contains(observation)
    assert info['action_mask'].shape == (env.action_space.n,)
    env.close()


def rollout(env, seed):
    observation, info = env.reset(seed=seed)
    trace = [observation.tolist()]
    rng = np.random.default_rng(seed)
    while True:
        allowed = np.flatnonzero(info['action_mask'])
        action = int(rng.choice(allowed)) if allowed.size else 0
        observation, reward, terminated, truncated, info = env.step(action)
        trace.append((action, observation.tolist(), reward, terminated, truncated))
        if terminated or truncated:
            return trace


def test_two_rollouts_with_the_same_seed_are_identical():
    env = HexapodTerrainEnv(random_minefield(2, 60), max_steps=30)
    assert rollout(env, 5) == rollout(env, 5)
    other = HexapodTerrainEnv(random_minefield(2, 60), max_steps=30)
    assert rollout(other, 5) == rollout(env, 5)


def test_rewards_truncation_and_goal():
    env = HexapodTerrainEnv(flat(), max_steps=3)
    env.reset(seed=0)
    tripod = env.actions.index(25)  # R1+L2+R3
    _, reward, terminated, truncated, info = env.step(tripod)
    assert reward == pytest.approx(0.1) and not terminated and not truncated
    assert info['action_name'] == 'R1+L2+R3' and info['inadmissible'] is False
    env.step(tripod)
    _, _, terminated, truncated, _ = env.step(tripod)
    assert truncated and not terminated
    goal_env = HexapodTerrainEnv(flat(goal_x=0.55), max_steps=50)
    goal_env.reset()
    _, _, terminated, truncated, info = goal_env.step(tripod)
    assert terminated and not truncated and info['goal']


def test_deadlock_terminates():
    env = HexapodTerrainEnv(walled(), max_steps=500)
    _, info = env.reset(seed=0)
    for _ in range(500):
        allowed = np.flatnonzero(info['action_mask'])
        _, _, terminated, truncated, info = env.step(int(allowed[0]))
        if terminated:
            break
    assert terminated and info['deadlock'] and not info['goal']
    assert not info['action_mask'].any()


def stance_with_an_inadmissible_action(model):
    """Return a reachable stance where some stable-set action is not admissible."""
    from hexapod_learner.policy import cache_for

    frontier, seen = [model.initial_state()], set()
    while frontier:
        state = frontier.pop(0)
        bad = [a for a in model.actions if not model.admissible(state, a)]
        if bad:
            return state, bad[0]
        for move in cache_for(model).moves(state):
            if move.next_state not in seen:
                seen.add(move.next_state)
                frontier.append(move.next_state)
    raise AssertionError('no stance with an inadmissible action')


def test_inadmissible_action_changes_nothing():
    # With the default geometry every stable-set action happens to stay admissible on the
    # stances reached; a larger stability margin makes some of them inadmissible.
    env = HexapodTerrainEnv(flat(), max_steps=100, geometry=Geometry(stability_margin=0.06))
    env.reset(seed=0)
    state, action = stance_with_an_inadmissible_action(env.model)
    env.state = state  # put the robot in that stance
    observation = env.model.levels(state)
    after, reward, terminated, truncated, info = env.step(env.actions.index(action))
    assert reward == 0.0 and info['inadmissible'] and info['was_masked']
    assert env.state == state and after.tolist() == list(observation)


def test_terrain_options_on_reset():
    env = HexapodTerrainEnv(flat(), max_steps=10)
    env.reset(options={'terrain': random_minefield(3, 50)})
    assert env.model.terrain.name == 'random_minefield_3_50'
    with pytest.raises(ValueError, match='max_steps'):
        HexapodTerrainEnv(flat(), max_steps=0)
