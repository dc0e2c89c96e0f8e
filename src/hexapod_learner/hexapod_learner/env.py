"""The walking model as a Gymnasium environment, registered as ``HexapodTerrain-v0``.

Importing this module registers the environment, so both work::

    import hexapod_learner.env
    env = gymnasium.make('HexapodTerrain-v0', terrain='minefield', terrain_seed=3)
    env = gymnasium.make('hexapod_learner.env:HexapodTerrain-v0')
"""

from __future__ import annotations

from typing import Any

import gymnasium as gym
from gymnasium import spaces
from gymnasium.envs.registration import register, registry
import numpy as np

from hexapod_msgs_py.legs import action_names
from hexapod_planner.geometry import Geometry
from hexapod_planner.model import Discretisation, WalkingModel, WalkState
from hexapod_terrain.grid import Pose2D, Terrain
from .policy import cache_for

ENV_ID = 'HexapodTerrain-v0'


def build_terrain(terrain: str | Terrain, *, seed: int | None = None) -> Terrain:
    """Return a terrain object: as given, or loaded from a file or generated from a spec."""
    if isinstance(terrain, Terrain):
        return terrain
    from hexapod_terrain.generators import load_terrain_arg

    return load_terrain_arg(terrain, seed=seed)


class HexapodTerrainEnv(gym.Env):
    """A six-legged robot walking with a free gait over a (mined) grid terrain.

    Each step the agent chooses which legs lift; the swing legs land on the forward-most
    safe foothold of their workspace and the body advances as far as stability and the
    stance legs' workspaces allow (see :mod:`hexapod_planner.model`).

    ## Action Space
    ``Discrete(n)`` over the stable action set of the geometry (``n = 17`` by default):
    action ``i`` lifts the legs of bit mask ``env.actions[i]`` (bit ``j`` = leg ``j`` in the
    order R1, L1, R2, L2, R3, L3).  ``info['action_mask']`` (``int8``, length ``n``) marks the
    actions that are admissible in the current stance *and* change it.

    ## Observation Space
    ``MultiDiscrete`` of the 12 discretised levels of the source's state: ``p`` of the six
    legs (largest next step, ``p_levels`` levels) then ``r`` (position in the leg
    workspace, ``r_levels`` levels), in leg order.

    ## Rewards
    ``c = l ** n``: the body advance ``l`` (metres) of the step, raised to
    ``reward_exponent`` ``n``.  An inadmissible action (not statically stable, or not in the
    mask) is not executed: reward 0, the stance stays as it is and ``info['inadmissible']``
    is True; an admissible action that changes nothing gives reward 0 as well.

    ## Episode End
    ``terminated`` when the body reaches the goal line or in a deadlock (no admissible action
    changes the stance; ``info['deadlock']``).  ``truncated`` after ``max_steps`` steps.

    ## Arguments
    * ``terrain``: a :class:`Terrain`, a map_server YAML file or a generator spec such as
      ``'minefield:density=2'`` (default ``'mixed'``, the default course).
    * ``terrain_seed``: seed of a generated terrain.
    * ``randomize_terrain``: generate a new terrain at each reset, its seed drawn from the
      environment's generator (so ``reset(seed=...)`` fixes it too).
    * ``max_steps``: step budget (default 200).
    * ``geometry``, ``discretisation``, ``reward_exponent``, ``start``, ``goal_x``: as for
      :class:`WalkingModel`.

    ``reset(options={'terrain': ..., 'terrain_seed': ...})`` switches to another terrain.
    """

    metadata = {'render_modes': ['ansi'], 'render_fps': 4}

    def __init__(self, terrain: str | Terrain = 'mixed', *, terrain_seed: int | None = None,
                 randomize_terrain: bool = False, max_steps: int = 200,
                 geometry: Geometry | None = None,
                 discretisation: Discretisation | None = None, reward_exponent: float = 1.0,
                 start: Pose2D | None = None, goal_x: float | None = None,
                 render_mode: str | None = None) -> None:
        """Build the model of the terrain and the spaces."""
        if render_mode is not None and render_mode not in self.metadata['render_modes']:
            raise ValueError(f'render_mode: expected None or "ansi", got {render_mode!r}')
        if not (isinstance(max_steps, int) and max_steps >= 1):
            raise ValueError(f'max_steps: expected an integer >= 1, got {max_steps!r}')
        self.render_mode = render_mode
        self.max_steps = max_steps
        self.randomize_terrain = randomize_terrain
        self._terrain_spec = terrain
        self._terrain_seed = terrain_seed
        self._model_args: dict[str, Any] = {
            'geometry': geometry, 'discretisation': discretisation,
            'reward_exponent': reward_exponent, 'start': start, 'goal_x': goal_x}
        self.model = self._build_model(terrain, terrain_seed)
        self.actions: tuple[int, ...] = self.model.actions
        self.action_space = spaces.Discrete(len(self.actions))
        nvec = np.array(self.model.discretisation.nvec, dtype=np.int64)
        self.observation_space = spaces.MultiDiscrete(nvec)
        self.state: WalkState = self.model.initial_state()
        self.steps = 0

    def _build_model(self, terrain: str | Terrain, seed: int | None) -> WalkingModel:
        """Return the walking model of a terrain argument."""
        return WalkingModel(build_terrain(terrain, seed=seed), **self._model_args)

    def _observation(self) -> np.ndarray:
        return np.array(self.model.levels(self.state), dtype=np.int64)

    def action_mask(self) -> np.ndarray:
        """Return 1 for each action that is admissible in the stance and changes it."""
        moves = {t.action for t in cache_for(self.model).moves(self.state)}
        return np.array([a in moves for a in self.actions], dtype=np.int8)

    def _info(self, **extra: Any) -> dict[str, Any]:
        info = {'action_mask': self.action_mask(),
                'body_distance': self.model.body_distance(self.state),
                'deadlock': not cache_for(self.model).moves(self.state),
                'goal': self.model.is_goal(self.state), 'steps': self.steps}
        info.update(extra)
        return info

    def reset(self, *, seed: int | None = None,
              options: dict[str, Any] | None = None) -> tuple[np.ndarray, dict[str, Any]]:
        """Start a walk from the terrain's start stance (optionally on another terrain)."""
        super().reset(seed=seed)
        options = options or {}
        if 'terrain' in options or 'terrain_seed' in options:
            spec = options.get('terrain', self._terrain_spec)
            terrain_seed = options.get('terrain_seed', self._terrain_seed)
            model = self._build_model(spec, terrain_seed)
            if model.actions != self.actions or (model.discretisation.nvec
                                                 != self.model.discretisation.nvec):
                raise ValueError('reset: the new terrain changes the action or observation space')
            self.model, self._terrain_spec, self._terrain_seed = model, spec, terrain_seed
        elif self.randomize_terrain and not isinstance(self._terrain_spec, Terrain):
            terrain_seed = int(self.np_random.integers(0, 2 ** 31 - 1))
            self.model = self._build_model(self._terrain_spec, terrain_seed)
        self.state = self.model.initial_state()
        self.steps = 0
        return self._observation(), self._info()

    def step(self, action: Any) -> tuple[np.ndarray, float, bool, bool, dict[str, Any]]:
        """Make the step of action index ``action`` (see the class docstring)."""
        index = int(action)
        if not 0 <= index < len(self.actions):
            raise ValueError(f'action: expected an index in 0..{len(self.actions) - 1}, '
                             f'got {action!r}')
        mask = self.action_mask()
        self.steps += 1
        transition = cache_for(self.model).transitions(self.state).get(self.actions[index])
        inadmissible = transition is None
        reward = 0.0
        margin = None
        if transition is not None:
            reward = float(transition.reward)
            margin = float(transition.margin)
            self.state = transition.next_state
        goal = self.model.is_goal(self.state)
        deadlock = not cache_for(self.model).moves(self.state)
        terminated = bool(goal or deadlock)
        truncated = bool(not terminated and self.steps >= self.max_steps)
        info = self._info(inadmissible=inadmissible, was_masked=not mask[index],
                          action_name=action_names(self.actions[index]), margin=margin)
        return self._observation(), reward, terminated, truncated, info

    def render(self) -> str | None:
        """Return a one-line text view of the stance ('ansi' mode)."""
        if self.render_mode != 'ansi':
            return None
        levels = self.model.levels(self.state)
        return (f'step {self.steps} body {self.model.body_distance(self.state):.2f} m '
                f'p {levels[:6]} r {levels[6:]}\n')


if ENV_ID not in registry:
    register(id=ENV_ID, entry_point='hexapod_learner.env:HexapodTerrainEnv')
