"""The param file documents every sim parameter with the defaults of the code."""

from __future__ import annotations

from dataclasses import fields

import pytest

from hexapod_planner.geometry import Geometry
from hexapod_planner.model import WalkingModel
from hexapod_sim.config import default_config_path, load_sim_config, SimConfig
from hexapod_sim.config import sim_config_from_mapping
from hexapod_sim.execution.backends import make_backend
from sim_terrains import flat_terrain


def test_param_file_matches_the_defaults():
    config, geometry = load_sim_config(default_config_path())
    assert config == SimConfig()
    assert geometry == Geometry()
    text = default_config_path().read_text()
    for item in fields(SimConfig):
        assert f'    {item.name}:' in text, item.name


def test_backend_options_build_both_backends():
    model = WalkingModel(flat_terrain())
    for name in ('kinematic', 'pybullet'):
        config = SimConfig(backend=name)
        with make_backend(config.backend, model, **config.backend_options()) as backend:
            assert backend.name == name
    assert SimConfig().backend_options()['lift_height'] is None
    assert SimConfig(lift_height=0.03).backend_options()['lift_height'] == 0.03


def test_bad_parameters_are_refused():
    with pytest.raises(ValueError, match='unknown key'):
        sim_config_from_mapping({'bakend': 'pybullet'})
    with pytest.raises(ValueError, match='backend'):
        SimConfig(backend='gazebo')
    config, geometry = sim_config_from_mapping({'backend': 'kinematic',
                                                'geometry': {'lift_height': 0.07}})
    assert config.backend == 'kinematic' and geometry.lift_height == 0.07
