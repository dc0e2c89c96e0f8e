"""``hexapod_tune``: search the learner settings on training and validation seeds, never more.

Searches the settings the learner README lists: Alg. 3's depth, explorations, epsilon0,
alpha0, backups and switch margin, and the composed controller's exploration settings
(depth, explorations, epsilon0, switch margin, its learner's alpha0 and backups).  A trial
walks Alg. 3 and the composed controller from an empty table, learning online, over the
validation terrains (``--families`` x ``--seeds``), with the heuristic's walk of each as the
baseline; its score is the mean over terrains and the two learners of steps to the goal
minus the heuristic's (lower is better; a walk that misses the goal counts its whole step
budget).

Search: Optuna's TPE sampler (seeded, so a rerun asks the same trials given the same
answers) with its median pruner: the terrains are walked in ``--stages`` chunks, and a
trial whose running score after a chunk is worse than the median of the earlier trials at
the same chunk is stopped there.  Each chunk of each trial is one sweep unit
(:mod:`.sweep`), so ``--workers`` trials run at once as Ray tasks; Optuna (pure Python, with
SQLAlchemy) is much lighter than Ray Tune (which brings pandas and pyarrow) and needs no
Ray beyond its core.

Refuses any held-out or burnt seed of the suite.  Writes ``trials.jsonl`` (every unit,
resumable with ``--resume``), ``tune.json`` (every trial) and the chosen settings as a
ROS 2 parameter file (``tuned.yaml``) that ``hexapod_eval_suite --config`` and the learner
node read.

Example::

    hexapod_tune --trials 24 --seeds 100-107 --out report/tune
"""

from __future__ import annotations

import argparse
from pathlib import Path
import statistics
import sys
import time
from typing import Any, Mapping, Sequence

from hexapod_msgs_py.arguments import positive_int
from hexapod_terrain.files import write_text_atomic
from hexapod_terrain.generators import generate
from .common import parse_seeds, split_names, write_json
from .sweep import (add_sweep_arguments, ray_session, run_sweep, SweepError, SweepOptions,
                    Unit, unit_seed)
from ..config import LearnerConfig
from ..episode import run_episode
from ..factory import make_policy
from ..formulation import FORMULATIONS, make_model

#: The search space: parameter -> (kind, low, high).
SPACE = {
    'stochastic.depth': ('int', 1, 11),
    'stochastic.explorations': ('int', 2, 17),
    'stochastic.epsilon0': ('float', 0.0, 0.5),
    'stochastic.alpha0': ('float', 0.3, 1.0),
    'stochastic.backups': ('int', 1, 3),
    'stochastic.switch_margin': ('float', 0.0, 0.1),
    'composed.exploration_depth': ('int', 1, 8),
    'composed.explorations': ('int', 1, 8),
    'composed.exploration_epsilon0': ('float', 0.0, 0.5),
    'composed.switch_margin': ('float', 0.0, 0.1),
    'composed.learner_alpha0': ('float', 0.3, 1.0),
    'composed.learner_backups': ('int', 1, 3),
}
#: The learners a trial walks.
TUNED = ('stochastic', 'composed')


def forbidden_seeds() -> set[int]:
    """Return the seeds tuning must never see: the suite's held-out and burnt seeds."""
    from . import suite

    found: set[int] = set()
    for text in (suite.HELD_OUT_SEEDS, suite.BASIC_HELD_OUT_SEEDS, suite.BURNT_SEEDS):
        found |= {s for s in parse_seeds(text) if s is not None}
    return found


def trial_unit(*, settings: Mapping[str, Any], terrains: Sequence[tuple[str, int]],
               formulation: str, max_steps: int) -> dict[str, Any]:
    """Sweep unit: one chunk of one trial; each learner's steps minus the heuristic's."""
    begin = time.perf_counter()
    config = LearnerConfig.from_mapping(settings)
    differences = []
    goals = 0
    for family, seed in terrains:
        model = make_model(generate(family, seed=seed), formulation)
        base = run_episode(model, make_policy('heuristic'), max_steps=max_steps, learn=False,
                           record=False, check_footholds=False).summary.steps
        for name in TUNED:
            summary = run_episode(model, make_policy(name, config, seed=0, learning=True),
                                  max_steps=max_steps, learn=True, record=False,
                                  check_footholds=False).summary
            goals += summary.reached_goal
            differences.append(summary.steps - base)
    return {'differences': differences, 'goals': goals,
            'seconds': time.perf_counter() - begin}


def suggest(trial: Any, space: Mapping[str, tuple[str, float, float]]) -> dict[str, Any]:
    """Return one trial's settings drawn from the search space."""
    values: dict[str, Any] = {}
    for name, (kind, low, high) in space.items():
        values[name] = (trial.suggest_int(name, int(low), int(high)) if kind == 'int'
                        else trial.suggest_float(name, float(low), float(high), step=0.01))
    return values


def unit_key(number: int, stage: int, settings: Mapping[str, Any]) -> str:
    """Return a trial chunk's key (with its settings' digest: a resume never mixes studies)."""
    return f'trial={number}/stage={stage}/{unit_seed(sorted(settings.items())):08x}'


def split_evenly(items: Sequence[Any], count: int) -> list[list[Any]]:
    """Return the items cut into at most ``count`` nearly equal consecutive parts."""
    count = max(1, min(count, len(items)))
    size, extra = divmod(len(items), count)
    out, begin = [], 0
    for index in range(count):
        end = begin + size + (index < extra)
        out.append(list(items[begin:end]))
        begin = end
    return out


def tune(*, base: Mapping[str, Any], terrains: Sequence[tuple[str, int]], trials: int,
         stages: int, formulation: str, max_steps: int, seed: int, out: Path,
         options: SweepOptions, timeout: float | None = None) -> dict[str, Any]:
    """Run the search; return the best trial and every trial."""
    import optuna

    optuna.logging.set_verbosity(optuna.logging.WARNING)
    study = optuna.create_study(
        direction='minimize', sampler=optuna.samplers.TPESampler(seed=seed),
        pruner=optuna.pruners.MedianPruner(n_startup_trials=4, n_warmup_steps=0))
    # The suite's hand-chosen settings are the first trial: the search starts from them.
    study.enqueue_trial({k: base[k] for k in SPACE if k in base}, skip_if_exists=True)
    parts = split_evenly(terrains, stages)
    batch = max(options.workers, 1)
    record = out / 'trials.jsonl'
    resume = options.resume
    history: list[dict[str, Any]] = []
    begin = time.monotonic()
    with ray_session(options):
        number = 0
        while number < trials and (timeout is None or time.monotonic() - begin < timeout):
            asked = [study.ask() for _ in range(min(batch, trials - number))]
            settings = {t.number: {**base, **suggest(t, SPACE)} for t in asked}
            scores: dict[int, list[float]] = {t.number: [] for t in asked}
            alive = list(asked)
            for stage, part in enumerate(parts):
                units = [Unit(unit_key(t.number, stage, settings[t.number]),
                              {'settings': settings[t.number], 'terrains': part,
                               'formulation': formulation, 'max_steps': max_steps})
                         for t in alive]
                found = run_sweep(trial_unit, units, path=record, label='hexapod_tune',
                                  options=SweepOptions(workers=options.workers,
                                                       address=options.address,
                                                       resume=resume,
                                                       progress=options.progress))
                resume = True  # every later sweep adds to the same record
                survivors = []
                for t in alive:
                    key = unit_key(t.number, stage, settings[t.number])
                    scores[t.number] += found[key]['differences']
                    t.report(statistics.mean(scores[t.number]), step=stage)
                    if stage < len(parts) - 1 and t.should_prune():
                        study.tell(t, state=optuna.trial.TrialState.PRUNED)
                        history.append({'trial': t.number, 'state': 'pruned',
                                        'stage': stage, 'score': statistics.mean(
                                            scores[t.number]),
                                        'settings': settings[t.number]})
                    else:
                        survivors.append(t)
                alive = survivors
            for t in alive:
                score = statistics.mean(scores[t.number])
                study.tell(t, score)
                history.append({'trial': t.number, 'state': 'complete', 'stage': len(parts),
                                'score': score, 'settings': settings[t.number]})
            number += len(asked)
    complete = [h for h in history if h['state'] == 'complete']
    if not complete:
        raise SweepError('no trial completed (every trial was pruned, or the time ran out)')
    best = min(complete, key=lambda h: (h['score'], h['trial']))
    return {'best': best, 'trials': sorted(history, key=lambda h: h['trial'])}


def parameter_file(settings: Mapping[str, Any], *, note: str) -> str:
    """Return the chosen settings as a ROS 2 parameter file of the learner node."""
    import yaml

    nested: dict[str, Any] = {}
    for name, value in sorted(settings.items()):
        section, _, key = name.rpartition('.')
        target = nested.setdefault(section, {}) if section else nested
        target[key] = value
    body = yaml.safe_dump({'learner_node': {'ros__parameters': nested}}, sort_keys=True)
    return ''.join(f'# {line}\n' for line in note.splitlines()) + body


def build_parser() -> argparse.ArgumentParser:
    """Return the command-line parser."""
    from . import suite

    parser = argparse.ArgumentParser(
        prog='hexapod_tune', description=__doc__.split('\n\n')[0],
        formatter_class=argparse.ArgumentDefaultsHelpFormatter)
    parser.add_argument('--families', default=','.join(suite.COMPLEX_FAMILIES),
                        help='comma-separated generator names of the validation terrains')
    parser.add_argument('--seeds', default=suite.VALIDATION_SEEDS,
                        help='validation (or training) seeds; held-out seeds are refused')
    parser.add_argument('--trials', type=positive_int, default=24, help='trials to ask')
    parser.add_argument('--stages', type=positive_int, default=2,
                        help='chunks of terrains after which a trial may be pruned')
    parser.add_argument('--timeout', type=float, default=None, metavar='SECONDS',
                        help='ask no new trials after this long')
    parser.add_argument('--formulation', choices=FORMULATIONS, default='source')
    parser.add_argument('--max-steps', type=positive_int, default=400)
    parser.add_argument('--sampler-seed', type=int, default=0, help='seed of the TPE sampler')
    parser.add_argument('--out', default='report/tune', help='folder of the outputs')
    parser.add_argument('--quiet', action='store_true', help='no progress on stderr')
    add_sweep_arguments(parser)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Run the tool."""
    from . import suite

    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        seeds = [s for s in parse_seeds(args.seeds) if s is not None]
        if not seeds:
            raise ValueError('--seeds: give the validation seeds')
        seen = sorted(set(seeds) & forbidden_seeds())
        if seen:
            raise ValueError(f'--seeds: {seen[:5]} are held-out or burnt seeds of the suite; '
                             'tune on training and validation seeds only')
        families = split_names(args.families)
        for family in families:
            generate(family, seed=0)
    except ValueError as error:
        parser.error(str(error))
    options = SweepOptions.from_args(args)
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    base = LearnerConfig().updated(suite.LEARNER_SETTINGS).to_parameters()
    terrains = [(family, seed) for seed in seeds for family in families]
    begin = time.perf_counter()
    try:
        found = tune(base=base, terrains=terrains, trials=args.trials, stages=args.stages,
                     formulation=args.formulation, max_steps=args.max_steps,
                     seed=args.sampler_seed, out=out, options=options, timeout=args.timeout)
    except SweepError as error:
        print(f'hexapod_tune: {error}', file=sys.stderr)
        return 1
    except KeyboardInterrupt:
        print('hexapod_tune: interrupted; run again with --resume to keep the finished units',
              file=sys.stderr)
        return 130
    best = found['best']
    chosen = {**suite.LEARNER_SETTINGS, **{k: best['settings'][k] for k in SPACE}}
    write_json(out / 'tune.json', {
        'families': families, 'seeds': seeds, 'trials': found['trials'], 'best': best,
        'chosen': chosen, 'sampler': 'TPE', 'pruner': 'median', 'stages': args.stages,
        'seconds': time.perf_counter() - begin})
    note = (f'Chosen by hexapod_tune (trial {best["trial"]} of {len(found["trials"])}, score '
            f'{best["score"]:+.3f} steps against the heuristic)\non {",".join(families)} seeds '
            f'{args.seeds} only; the suite settings with the tuned ones on top.')
    write_text_atomic(out / 'tuned.yaml', parameter_file(chosen, note=note))
    print(f'best trial {best["trial"]}: {best["score"]:+.3f} steps against the heuristic '
          f'(mean over {len(terrains)} terrains and {len(TUNED)} learners)')
    for name in SPACE:
        print(f'  {name}: {best["settings"][name]}')
    print(f'wrote {out / "tuned.yaml"}, {out / "tune.json"}')
    return 0


if __name__ == '__main__':
    sys.exit(main())
