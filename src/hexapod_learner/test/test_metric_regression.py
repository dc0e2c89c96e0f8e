"""Regression of issue 9 section 1: a foot 0.0093 m from a mine's edge against a 0.02 m margin.

Terrain ``minefield:density=16,radius=0.02,seed=737,width=3.0``, start ``1.0,1.5,-0.3``, the
heuristic policy: before the metric rule a foot centred at (4.4073, 0.7391) stood 0.0093 m,
pad edge to mine edge, from the mine at (4.4012, 0.788, r 0.02).  Now every foot of the walk
keeps the whole margin from every mine disc (measured here with plain float geometry).
"""

from __future__ import annotations

import math

from hexapod_learner.episode import run_episode
from hexapod_learner.factory import make_policy
from hexapod_planner.model import WalkingModel
from hexapod_terrain.generators import generate
from hexapod_terrain.grid import Pose2D

SPEC = 'minefield:density=16,radius=0.02,seed=737,width=3.0'


def test_the_reported_walk_keeps_the_metric_margin_from_every_mine():
    terrain = generate(SPEC).with_overrides(start=Pose2D(1.0, 1.5, -0.3))
    model = WalkingModel(terrain)
    assert any(math.isclose(m.x, 4.4012) and math.isclose(m.y, 0.788) for m in terrain.mines)
    walk = run_episode(model, make_policy('heuristic'), max_steps=200)
    assert walk.summary.steps > 15  # the walk passes the mine of the report (step 17 before)
    pad, margin = model.geometry.foot_radius, model.geometry.safety_margin
    assert margin == 0.02
    worst = math.inf
    for state in walk.states:
        for x, y, _ in model.feet_points(state):
            assert math.hypot(x - 4.4073, y - 0.7391) > 1e-3
            for mine in terrain.mines:
                worst = min(worst, math.hypot(x - mine.x, y - mine.y) - mine.radius - pad)
    assert worst >= margin - 1e-9
