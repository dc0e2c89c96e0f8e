"""Measure the sensed walk and the risk bound; write docs/figures/sensing_*.json.

``walks``: sensed against known walks of held-out seeds (goals, steps, feet within the margin
of a true mine, measured with the truth).  ``sweep``: over a grid of Pd and sigma, sweep
fields straight along the start line at a walk's step, fuse, and count the footholds the
sensed map allows whose margin disc holds a true mine, against the bound; a setting the
detector's sweeps cannot clear is reported before it is walked.

    hexapod_sensing_figures walks --out docs/figures/sensing_walks.json
    hexapod_sensing_figures sweep --out docs/figures/sensing_sweep.json
    hexapod_sensing_figures picture --terrain minefield:seed=3 --out docs/sensing_walk.png
"""

from __future__ import annotations

import argparse
import datetime
import json
import math
import os
import re
import shlex
import sys
from typing import Any, Sequence

import numpy as np

from hexapod_msgs_py.arguments import output_file, positive_int
from hexapod_planner.footholds import FootholdMap
from hexapod_planner.geometry import Geometry
from hexapod_terrain.files import atomic_write, machine_description
from hexapod_terrain.grid import Pose2D
from hexapod_terrain.sensing import DetectorConfig, MineDetector
from ..sensed.metrics import TruthGauge
from ..sensed.walk import field_survey, matched_map_config, SensedWalkConfig

#: Held-out families and seeds (named in docs/sensing.md on 2026-12-20 before they were
#: walked; 7100-7119 were retired: a failing version walked 21 of them during development).
HELD_OUT = (('dense_minefield', range(7400, 7420)),
            ('minefield:density=16,radius=0.02', range(7400, 7420)))
#: Sweep grid of the risk measurement.
PD_VALUES = (0.90, 0.95, 0.98, 0.999)
SIGMA_VALUES = (0.0, 0.01, 0.02, 0.03)
#: Fields of the sweep (not the held-out seeds), and the body advance between sweeps.
SWEEP_FIELD = 'minefield:density=16,radius=0.02'
SWEEP_STEP = 0.08
#: The radius-noise part of the sweep: a field of mixed radii (its survey's largest is 0.06
#: m, so the radius bound matters), the extremes of Pd at the default sigma, radius noise
#: 0-0.02 m, on fewer fields (``--radius-fields``: a dense field costs several times more).
RADIUS_FIELD = 'dense_minefield'
RADIUS_PD_VALUES = (0.90, 0.999)
RADIUS_SIGMA_PAIRS = (0.01,)
RADIUS_NOISE_VALUES = (0.0, 0.005, 0.01, 0.02)


def measured(argv: Sequence[str]) -> dict[str, str]:
    """Return the 'measured' block: date, machine and the command line."""
    return {'date': datetime.datetime.now(datetime.timezone.utc).isoformat(timespec='seconds'),
            'machine': machine_description(),
            'command': 'hexapod_sensing_figures ' + shlex.join(list(argv))}


def write_json(path: str, document: dict[str, Any]) -> None:
    """Write a figure file atomically."""
    text = json.dumps(document, indent=1) + '\n'
    atomic_write(path, lambda stream: stream.write(text.encode()))


def _progress(text: str) -> None:
    print(text, file=sys.stderr, flush=True)


# -- walks ----------------------------------------------------------------------------------
def known_walk(terrain: Any, policy_name: str, max_steps: int) -> dict[str, Any]:
    """Walk a route planned on the truth (today's full-knowledge walk)."""
    from hexapod_planner.route import NoRouteError, plan_route
    from ..config import LearnerConfig
    from ..factory import make_policy
    from ..route_episode import run_route_episode

    try:
        route = plan_route(terrain)
    except NoRouteError as error:
        return {'reached_goal': False, 'steps': None, 'end_reason': str(error)}
    policy = make_policy(policy_name, LearnerConfig())
    result = run_route_episode(route, policy, terrain=terrain, max_steps=max_steps)
    return {'reached_goal': result.reached_goal, 'end_reason': result.end_reason,
            'steps': result.steps + sum(result.turn_steps)}


def sensed_walk(terrain: Any, policy_name: str, max_steps: int, seed: int) -> dict[str, Any]:
    """Walk the field as sensed with the default detector."""
    from ..config import LearnerConfig
    from ..factory import make_policy
    from ..sensed.walk import run_sensed_walk

    policy = make_policy(policy_name, LearnerConfig())
    result = run_sensed_walk(terrain, policy, max_steps=max_steps,
                             config=SensedWalkConfig(seed=seed))
    values = result.to_json()
    values['all_steps'] = result.steps + result.turn_steps + result.waits
    return values


def _walk_task(task: tuple[str, int, str, int]) -> dict[str, Any]:
    """Walk one held-out seed sensed and known (a worker's job)."""
    from hexapod_terrain.generators import load_terrain_arg

    family, seed, policy, max_steps = task
    terrain = load_terrain_arg(family, seed=seed)
    known = known_walk(terrain, policy, max_steps)
    sensed = sensed_walk(terrain, policy, max_steps, seed)
    return {'family': family, 'seed': seed, 'known': known, 'sensed': sensed}


def run_walks(args: argparse.Namespace, argv: Sequence[str]) -> dict[str, Any]:
    """Walk every held-out seed sensed and known; rewrite the figure after each walk."""
    import multiprocessing

    # Families interleaved, so that a partial figure covers both.
    tasks = [(family, seeds[index], args.policy, args.max_steps)
             for index in range(min(args.limit, min(len(s) for _, s in HELD_OUT)))
             for family, seeds in HELD_OUT]
    rows: list[dict[str, Any]] = []

    def document(complete: bool) -> dict[str, Any]:
        ordered = sorted(rows, key=lambda r: (r['family'], r['seed']))
        return {'measured': measured(argv),
                'renderer': 'hexapod_learner.tools.sensing_figures:render_walks',
                'policy': args.policy, 'complete': complete, 'planned_walks': len(tasks),
                'rows': ordered, 'summary': summarise_walks(ordered)}

    with multiprocessing.get_context('spawn').Pool(max(1, args.jobs)) as pool:
        for row in pool.imap_unordered(_walk_task, tasks):
            rows.append(row)
            known, sensed = row['known'], row['sensed']
            _progress(f'{row["family"]} seed {row["seed"]}: known {known["reached_goal"]} '
                      f'({known["steps"]} steps), sensed {sensed["reached_goal"]} '
                      f'({sensed["all_steps"]} steps, {sensed["end_reason"]})')
            write_json(args.out, document(False))
    return document(True)


def summarise_walks(rows: list[dict[str, Any]]) -> list[dict[str, Any]]:
    """Return per family: goals known and sensed, steps overhead, truth measures."""
    out = []
    for family in dict.fromkeys(r['family'] for r in rows):
        mine = [r for r in rows if r['family'] == family]
        both = [r for r in mine if r['known']['reached_goal'] and r['sensed']['reached_goal']]
        ratio = ([r['sensed']['all_steps'] / r['known']['steps'] for r in both
                  if r['known']['steps']])
        gaps = [r['sensed']['truth']['min_true_gap'] for r in mine
                if r['sensed']['truth']['min_true_gap'] is not None]
        out.append({
            'family': family, 'walks': len(mine),
            'known_goals': sum(r['known']['reached_goal'] for r in mine),
            'sensed_goals': sum(r['sensed']['reached_goal'] for r in mine),
            'steps_ratio_mean': float(np.mean(ratio)) if ratio else None,
            'waits': sum(r['sensed']['waits'] for r in mine),
            'landings': sum(r['sensed']['truth']['landings'] for r in mine),
            'feet_within_margin': sum(r['sensed']['truth']['feet_within_margin']
                                      for r in mine),
            'unswept_landings': sum(r['sensed']['unswept_landings'] for r in mine),
            'min_true_gap': min(gaps) if gaps else None,
            'detections': sum(r['sensed']['truth']['detections'] for r in mine),
            'false_alarms': sum(r['sensed']['truth']['false_alarms'] for r in mine),
            'missed_mines': sum(r['sensed']['truth']['missed_mines'] for r in mine),
            'no_safe_route': sum(r['sensed']['end_reason'].startswith('no safe route')
                                 for r in mine)})
    return out


def _fmt(value: Any, digits: int = 3) -> str:
    if value is None:
        return '-'
    if isinstance(value, float):
        return f'{value:.{digits}f}'
    return str(value)


def render_walks(data: dict[str, Any]) -> str:
    """Render the walks figure as a markdown table."""
    done = '' if data.get('complete') else (f' (partial: {len(data["rows"])} of '
                                            f'{data["planned_walks"]} walks)')
    lines = [f'Policy `{data["policy"]}`, default detector; measured with the truth{done}.', '',
             '| family | walks | goals known | goals sensed | steps sensed / known | '
             'feet within 0.02 m of a true mine | smallest true gap (m) | unswept landings | '
             'detections | false alarms | missed mines | no safe route |',
             '|---|---|---|---|---|---|---|---|---|---|---|---|']
    for s in data['summary']:
        lines.append(f'| `{s["family"]}` | {s["walks"]} | {s["known_goals"]} | '
                     f'{s["sensed_goals"]} | {_fmt(s["steps_ratio_mean"], 2)} | '
                     f'{s["feet_within_margin"]} of {s["landings"]} | '
                     f'{_fmt(s["min_true_gap"])} | {s["unswept_landings"]} | '
                     f'{s["detections"]} | {s["false_alarms"]} | {s["missed_mines"]} | '
                     f'{s["no_safe_route"]} |')
    return '\n'.join(lines)


# -- the sweep ------------------------------------------------------------------------------
def sweep_setting(pd: float, sigma: float, seeds: Sequence[int], geometry: Geometry,
                  radius_sigma: float = DetectorConfig().radius_sigma,
                  field: str = SWEEP_FIELD) -> dict[str, Any]:
    """Sweep fields with one detector setting and count allowed footholds near true mines."""
    from hexapod_terrain.generators import load_terrain_arg
    from hexapod_terrain.mapping import SensedMap

    detector = DetectorConfig(detection_probability=pd, position_sigma=sigma,
                              radius_sigma=radius_sigma)
    footholds = violations = 0
    smallest = math.inf
    for seed in seeds:
        truth = load_terrain_arg(field, seed=seed)
        config = matched_map_config(detector, **field_survey(truth))
        sensed = SensedMap(truth, config)
        sensor = MineDetector(truth, detector, seed=seed)
        start = truth.start_pose()
        x = start.x
        while x < truth.goal_line_x():
            scan = sensor.scan(Pose2D(x, start.y, 0.0))
            sensed.add_sweep(scan.scanned, [(d.x, d.y, d.radius) for d in scan.detections])
            x += SWEEP_STEP
        # The depth map is the truth's elevation: this measures the mine map alone.
        row, col = np.nonzero(sensed.mines.scans > 0)
        cx, cy = truth.cell_center(row + 0.0, col + 0.0)
        sensed.add_depth(cx, cy, truth.elevation[row, col])
        allowed = FootholdMap(sensed.terrain(), geometry).ok
        gauge = TruthGauge(truth, sensor.mines, foot_radius=geometry.foot_radius)
        ar, ac = np.nonzero(allowed)
        px, py = truth.cell_center(ar + 0.0, ac + 0.0)
        gaps = gauge.gaps_of(px, py)
        if gaps.size:
            smallest = min(smallest, float(gaps.min()))
        violations += int(np.count_nonzero(gaps < geometry.safety_margin - 1e-9))
        footholds += int(ar.size)
    return {'pd': pd, 'sigma': sigma, 'radius_sigma': radius_sigma, 'field': field,
            'fields': len(seeds), 'footholds': footholds,
            'violations': int(violations),
            'fraction': violations / footholds if footholds else None,
            'min_true_gap': smallest if math.isfinite(smallest) else None}


def _bound_of(field: str, seed: int) -> tuple[Any, float]:
    """Return the risk bound and cell prior the sensed map of ``field`` uses."""
    from hexapod_terrain.generators import load_terrain_arg
    from hexapod_terrain.mapping import RiskBound
    from hexapod_terrain.mapping.occupancy import cell_prior

    probe = load_terrain_arg(field, seed=seed)
    config = matched_map_config(DetectorConfig(), **field_survey(probe))
    prior = cell_prior(config.prior_density, probe.resolution)
    return RiskBound(probe.resolution, config.risk_per_foothold,
                     max_mine_radius=config.max_mine_radius), prior


def run_sweep(args: argparse.Namespace, argv: Sequence[str]) -> dict[str, Any]:
    """Run the Pd x sigma grid, and the Pd x sigma x radius noise grid of mixed radii."""
    geometry = Geometry()
    bound, prior = _bound_of(SWEEP_FIELD, args.first_seed)
    footprint = DetectorConfig().footprint
    available = int((footprint.far - footprint.near) / SWEEP_STEP)
    seeds = range(args.first_seed, args.first_seed + args.fields)
    rows: list[dict[str, Any]] = []
    settings = [(SWEEP_FIELD, pd, sigma, DetectorConfig().radius_sigma)
                for pd in PD_VALUES for sigma in SIGMA_VALUES]
    settings += [(RADIUS_FIELD, pd, sigma, noise) for pd in RADIUS_PD_VALUES
                 for sigma in RADIUS_SIGMA_PAIRS for noise in RADIUS_NOISE_VALUES]
    radius_seeds = range(args.first_seed, args.first_seed + args.radius_fields)

    def document(complete: bool) -> dict[str, Any]:
        return {'measured': measured(argv),
                'renderer': 'hexapod_learner.tools.sensing_figures:render_sweep',
                'field': SWEEP_FIELD, 'seeds': [seeds.start, seeds.stop - 1],
                'sweep_step': SWEEP_STEP, 'risk_per_foothold': bound.risk_per_foothold,
                'prior': prior, 'threshold': bound.threshold, 'complete': complete,
                'rows': list(rows)}
    for field, pd, sigma, noise in settings:
        field_bound, field_prior = _bound_of(field, args.first_seed)
        needed = field_bound.scans_needed(field_prior, pd)
        why = field_bound.explain(field_prior, pd, available)
        if why:
            _progress(f'{field} Pd {pd}: {why}')
        row = sweep_setting(pd, sigma, seeds if field == SWEEP_FIELD else radius_seeds,
                            geometry, noise, field)
        row.update({'scans_needed': needed, 'scans_available': available,
                    'reachable': not why, 'prior': field_prior})
        rows.append(row)
        _progress(f'{field} Pd {pd} sigma {sigma} radius sigma {noise}: '
                  f'{row["violations"]} of {row["footholds"]} '
                  'footholds within the margin of a true mine')
        write_json(args.out, document(False))
    return document(True)


def render_sweep(data: dict[str, Any]) -> str:
    """Render the sweep figure as markdown tables (one per field)."""
    partial = '' if data.get('complete') else '(partial) '
    first, last = data['seeds']
    lines = [partial + f'A sweep every {data["sweep_step"]} m; bound '
             f'{data["risk_per_foothold"]:g} per foothold (threshold on q '
             f'{data["threshold"]:.3g}).']
    fields = list(dict.fromkeys(r.get('field', data['field']) for r in data['rows']))
    for field in fields:
        rows = [r for r in data['rows'] if r.get('field', data['field']) == field]
        prior = rows[0].get('prior', data['prior'])
        count = rows[0].get('fields', last - first + 1)
        lines += ['', f'Field `{field}`, seeds {first}-{first + count - 1} (cell prior '
                  f'{prior:.4f}):', '',
                  '| Pd | sigma (m) | radius sigma (m) | sweeps needed / given | footholds '
                  'allowed | with a true mine within the margin | fraction | bound | '
                  'smallest true gap (m) |',
                  '|---|---|---|---|---|---|---|---|---|']
        for r in rows:
            fraction = '-' if r['fraction'] is None else f'{r["fraction"]:.2g}'
            lines.append(f'| {r["pd"]} | {r["sigma"]} | {r.get("radius_sigma", 0.005)} | '
                         f'{_fmt(r["scans_needed"])} / {r["scans_available"]} | '
                         f'{r["footholds"]} | {r["violations"]} | {fraction} | '
                         f'{data["risk_per_foothold"]:g} | {_fmt(r["min_true_gap"])} |')
    total = sum(r['footholds'] for r in data['rows'])
    bad = sum(r['violations'] for r in data['rows'])
    lines += ['', f'In all: {bad} of {total} allowed footholds with a true mine within the '
              'margin.']
    return '\n'.join(lines)


def draw_picture(args: argparse.Namespace) -> int:
    """Walk one terrain as sensed and draw it against the truth."""
    from hexapod_terrain.generators import load_terrain_arg
    from ..config import LearnerConfig
    from ..factory import make_policy
    from ..sensed.picture import render_sensed_walk
    from ..sensed.walk import SensedWalk

    terrain = load_terrain_arg(args.terrain)
    walk = SensedWalk(terrain, make_policy(args.policy, LearnerConfig()), progress=_progress)
    walk.run(args.max_steps)
    summary = render_sensed_walk(walk, args.out, title=f'{args.terrain}, {args.policy}:')
    print(json.dumps(summary))
    return 0


#: A generated block: its marker line, its body (never another block's marker) and its end.
BLOCK = re.compile(r'(<!-- generated: (?P<file>[^ \n]+) -->\n)'
                   r'(?P<body>(?:(?!<!-- generated:).)*?)(\n?<!-- end -->)', re.S)


def render_block(figure: dict[str, Any]) -> str:
    """Return a figure file's markdown through its renderer."""
    module, function = figure['renderer'].split(':')
    import importlib

    return getattr(importlib.import_module(module), function)(figure)


def rewrite_blocks(page: str, root: str = '.') -> bool:
    """Rewrite the generated blocks of a markdown page from their figure files; True if changed."""  # noqa: E501 (one-line summary; shortening would reword it)
    text = open(page, encoding='utf-8').read()

    def body(match: re.Match) -> str:
        with open(os.path.join(root, match['file']), encoding='utf-8') as stream:
            figure = json.load(stream)
        return match.group(1) + render_block(figure) + '\n<!-- end -->'
    new = BLOCK.sub(body, text)
    if new != text:
        atomic_write(page, lambda stream: stream.write(new.encode()))
    return new != text


def build_parser() -> argparse.ArgumentParser:
    """Return the command-line parser."""
    parser = argparse.ArgumentParser(prog='hexapod_sensing_figures', description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    sub = parser.add_subparsers(dest='what', required=True)
    walks = sub.add_parser('walks', help='held-out walks, sensed against known')
    walks.add_argument('--policy', default='heuristic')
    walks.add_argument('--max-steps', type=positive_int, default=600)
    walks.add_argument('--limit', type=positive_int, default=20, help='seeds per family')
    walks.add_argument('--jobs', type=positive_int, default=2, help='walks in parallel')
    walks.add_argument('--out', type=output_file, required=True)
    picture = sub.add_parser('picture', help='a sensed walk drawn against the truth')
    picture.add_argument('--terrain', default='minefield:seed=3')
    picture.add_argument('--policy', default='heuristic')
    picture.add_argument('--max-steps', type=positive_int, default=600)
    picture.add_argument('--out', type=output_file, required=True, help='PNG file')
    blocks = sub.add_parser('blocks', help='rewrite the generated blocks of a docs page')
    blocks.add_argument('page', nargs='+')
    sweep = sub.add_parser('sweep', help='Pd x sigma: allowed footholds near true mines')
    sweep.add_argument('--fields', type=positive_int, default=12)
    sweep.add_argument('--first-seed', type=int, default=8000)
    sweep.add_argument('--radius-fields', type=positive_int, default=2,
                       help=f'fields of the radius-noise part ({RADIUS_FIELD})')
    sweep.add_argument('--out', type=output_file, required=True)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Run the tool."""
    argv = list(sys.argv[1:] if argv is None else argv)
    parser = build_parser()
    args = parser.parse_args(argv)
    if args.what in ('walks', 'picture'):
        from ..factory import canonical_name
        try:
            canonical_name(args.policy)
            if args.what == 'picture':
                from hexapod_terrain.generators import load_terrain_arg
                load_terrain_arg(args.terrain)
        except (ValueError, OSError) as error:
            parser.error(str(error))
    if args.what == 'blocks':
        for page in args.page:
            print(f'{page}: {"rewritten" if rewrite_blocks(page) else "up to date"}')
        return 0
    if args.what == 'picture':
        return draw_picture(args)
    if args.what == 'walks':
        document = run_walks(args, argv)
    else:
        document = run_sweep(args, argv)
    write_json(args.out, document)
    print(render_walks(document) if args.what == 'walks' else render_sweep(document))
    return 0


if __name__ == '__main__':
    sys.exit(main())
