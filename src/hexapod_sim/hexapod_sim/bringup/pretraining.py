"""The launcher's preparation before the nodes start: parameter file, route, pretraining.

``hexapod_launch`` reads the graph's parameter file (:func:`read_params_file`), plans the
walk's route with the planner's geometry (:func:`plan_walk_route`) and, for the learning
methods, trains the Q-table on the terrain's walking model (:func:`pretrain`) before it
starts any node.
"""

from __future__ import annotations

import argparse
import math
from pathlib import Path
import time
from typing import Any

#: Methods whose Q-table the launcher trains before the walk.
PRETRAINED = ('composed', 'q', 'q3')


def graph_geometry(params_file: Path, node: str, placement_tolerance: float) -> Any:
    """Return the geometry a node of the graph builds its model with (its file, the tolerance)."""
    from hexapod_planner.model_params import model_geometry

    section = read_params_file(params_file).get(node) or {}
    values = section.get('ros__parameters') or {}
    return model_geometry({'geometry_file': values.get('geometry_file', ''),
                           'placement_tolerance': placement_tolerance})


def plan_walk_route(terrain: Any, params_file: Path, printer: Any, *,
                    placement_tolerance: float = -1.0) -> Any:
    """Plan the walk's route with the graph's geometry; print it, or why there is none."""
    from hexapod_planner.route import NoRouteError, plan_route

    geometry = graph_geometry(params_file, 'planner_node', placement_tolerance)
    try:
        route = plan_route(terrain, geometry)
    except NoRouteError as error:
        printer(f'hexapod_launch: {error}; the walk does not start')
        return None
    straight = terrain.goal_line_x() - terrain.start_pose().x
    turns = ', '.join(f'{math.degrees(t):+.0f} deg at ({s.start.x:.2f}, {s.start.y:.2f})'
                      for t, s in zip(route.turns, route.segments[1:]))
    printer(f'hexapod_launch: route of {len(route.segments)} segment(s), {route.length:.2f} m '
            f'({route.length / straight:.2f} x the straight line), planned in '
            f'{route.info.get("seconds", 0.0):.2f} s; turns: {turns or "none"}')
    return route


def read_params_file(params_file: Path) -> dict:
    """Return the parameter file as a mapping of node sections (ValueError: why not)."""
    import yaml

    from hexapod_terrain.files import yaml_error_place

    try:
        document = yaml.safe_load(params_file.read_text(encoding='utf-8'))
    except (OSError, UnicodeDecodeError) as error:
        raise ValueError(f'parameter file {params_file}: cannot read it: {error}') from None
    except yaml.YAMLError as error:
        raise ValueError(f'parameter file {params_file}: not valid YAML'
                         f'{yaml_error_place(error)}') from None
    if not isinstance(document, dict) or not all(
            isinstance(section, dict) for section in document.values()):
        raise ValueError(f'parameter file {params_file}: expected node sections '
                         '(NODE: ros__parameters: ...), as ros2 run --params-file reads')
    return document


def pretrain_config(params_file: Path) -> Any:
    """Return the LearnerConfig of the file's ``learner_node`` section (ValueError: why not)."""
    from hexapod_learner.learner_core import learner_config

    document = read_params_file(params_file)
    section = document.get('learner_node') if isinstance(document, dict) else None
    values = section.get('ros__parameters') if isinstance(section, dict) else None
    if not isinstance(values, dict):
        raise ValueError(f'parameter file {params_file}: no learner_node: ros__parameters: '
                         'mapping (the pretraining reads the learner configuration there)')
    try:
        return learner_config(values)
    except (TypeError, ValueError) as error:
        raise ValueError(f'parameter file {params_file}: learner_node: {error}') from None


def pretrain(terrain: Any, args: argparse.Namespace, report: Path, params_file: Path,
             printer: Any, *, placement_tolerance: float = -1.0) -> Path | None:
    """Train Q on the terrain model before the walk; write the curve; return the table.

    Each learner's table is trained by the learner that will use it: Alg. 3 (model
    explorations eleven steps deep) and Alg. 2 by themselves, the composed controller by its
    own Alg. 3 learner, with its exploration settings (a table trained with eleven-step
    explorations misled its four-step ones: 40 straight steps against 38 without
    pretraining on the walking model of the default course).  The passes start from stances spread
    along the course (the table key, ``(p, r)``, does not depend on where the robot is), so
    the Q-table has seen the complex stretches too.
    """
    from hexapod_learner.factory import make_policy, save_policy_tables
    from hexapod_learner.tools.train import plot_learning_curve, train, write_csv
    from hexapod_planner.model import WalkingModel
    from hexapod_terrain.grid import Pose2D, TerrainError

    config = pretrain_config(params_file)
    geometry = graph_geometry(params_file, 'learner_node', placement_tolerance)
    if args.method == 'composed':
        policy = make_policy('composed', config, seed=args.seed, learning=True).learner
    else:
        policy = make_policy('qlearning' if args.method == 'q' else 'stochastic', config,
                             seed=args.seed)
    start = terrain.start_pose()
    length = terrain.goal_line_x() - start.x
    models = []
    for fraction in (0.0, 0.2, 0.4, 0.55, 0.7, 0.85):
        pose = Pose2D(start.x + fraction * length, start.y, start.yaw)
        try:
            model = WalkingModel(terrain, geometry, start=pose)
            model.initial_state()
        except TerrainError:
            continue  # no stable stance there: skip that start
        models.append((f'x={pose.x:.1f}', model))
    printer(f'hexapod_launch: pretraining {policy.name} for {args.pretrain_passes} passes from '
            f'{len(models)} stances along the course')
    last = {'t': 0.0}

    def show(result: Any) -> None:
        if time.monotonic() - last['t'] > 2.0 or result.index == args.pretrain_passes:
            last['t'] = time.monotonic()
            printer(f'  pass {result.index:4d}/{args.pretrain_passes}  {result.terrain:>7s}  '
                    f'greedy {result.greedy_distance:5.2f} m  '
                    f'oracle {result.oracle_distance:5.2f} m')
    results = train(policy, models, passes=args.pretrain_passes, on_pass=show)
    write_csv(report / 'learning_curve.csv', results)
    plot_learning_curve(report / 'learning_curve.png', results,
                        title=f'{policy.name} (pretraining for {args.method}) on {terrain.name}')
    table = report / 'tables.hexq'
    save_policy_tables(table, policy, models[0][1], meta={'pretrain_passes': args.pretrain_passes})
    return table
