"""``hexapod_eval_suite``: train on seeds A, evaluate on held-out seeds B, for every policy.

For each terrain family (complex: ``ditches``, ``clusters``; basic: ``minefield``, ``holes``,
``stones``, ``rough``) and each formulation (``source``: the source's 12-D ``(p, r)`` key;
``rich``: :class:`~hexapod_learner.formulation.RichKeyModel`; ``free``, on request: the rich
key with richer moves, :class:`~hexapod_learner.formulation.FreeGaitModel`, scored against
the source's receding-horizon oracle because its own is too large to search), every
learner (T-map, Alg. 2, Alg. 3, composed) is trained online over whole walks on the
training seeds A, then walks each held-out seed B three ways:

* ``frozen``: the trained tables, learning off;
* ``online``: the trained tables, learning on while it walks;
* ``fresh``: an empty table learning online (what the learner does with no training).

The heuristic is the baseline; the receding-horizon oracle (plan K steps, take the first,
plan again) is walked on every terrain, and with ``--references FOLDER`` the strong
references and the proven lower bound of ``--headroom`` (:mod:`.headroom`) are read from
that folder's cache, so that every policy's steps sit between a proven bound and the best
known walk.  Scores, all capped at the goal line: steps to the goal, the per-cycle ratio of
each K-step cycle's distance to the oracle's best from the cycle's first stance (mean and
minimum), the fraction of terrains where a policy beats, ties or loses to the heuristic in
steps, and the fraction of the heuristic's gap to the best reference it closes.  Decision
times are measured separately on cold models of a 6 m x 3 m map at 0.02 m
(``mixed:width=3,ditch_stretch=0``), stance evaluation included.

The sweep's independent units (one training run per family x formulation x learner, one
receding-horizon oracle walk per terrain, then one terrain's walks of every policy and mode)
run as Ray tasks (:mod:`.sweep`: ``--workers``, ``--ray-address``, ``--resume`` from
``units_*.jsonl`` in ``--out``).  Writes ``suite.json``, ``suite.md`` and ``suite.png`` to
``--out``; never tunes anything on seeds B (the learner settings are fixed in
:data:`LEARNER_SETTINGS`, or come from ``--config``, the parameter file ``hexapod_tune``
writes).

Example::

    hexapod_eval_suite --out report/suite --config report/tune/tuned.yaml
"""

from __future__ import annotations

import argparse
import base64
import copy
import copyreg
import io
import json
from pathlib import Path
import pickle
import sys
import time
from typing import Any, Mapping, Sequence
import weakref

from hexapod_msgs_py.arguments import positive_int
from hexapod_terrain.generators import generate
from .common import json_ready, parse_overrides, parse_seeds, split_names, write_json
from .evaluate import cycle_ratios, OracleCache
from .progress import ProgressBar
from .suite_report import combine, LEARNERS, MODES, write_outputs
from .sweep import (add_sweep_arguments, ray_session, run_sweep, sweep_exit, SweepError,
                    SweepOptions, Unit)
from ..config import LearnerConfig, load_learner_config
from ..episode import run_episode
from ..factory import canonical_name, make_policy
from ..formulation import FORMULATIONS, make_model
from ..policy import clear_caches

#: The families of the suite: the complex ones (where the heuristic is myopic) first.
COMPLEX_FAMILIES = ('ditches', 'clusters')
BASIC_FAMILIES = ('minefield', 'holes', 'stones', 'rough')
#: Training seeds A of every family.
TRAIN_SEEDS = '0-19'
#: Validation seeds: the only seeds besides A that settings may be chosen on (``hexapod_tune``).
VALIDATION_SEEDS = '100-119'
#: Held-out seeds B, chosen on 2026-12-19 before any tuning with ``hexapod_tune``: no tool
#: of the project had walked them (the git history holds no figure of seeds 5200-5219), and
#: they are walked once, at the end, with the tuned settings.  The earlier held-out seeds
#: 300-319 (basic 300-309) are burnt: their figures were published, and the composed and
#: Alg. 3 settings changed twice after that, so they are no longer held out.
HELD_OUT_SEEDS = '5200-5219'
#: Held-out seeds B of the basic families (chosen with :data:`HELD_OUT_SEEDS`).
BASIC_HELD_OUT_SEEDS = '5200-5209'
#: Seeds that must never be tuned on: the held-out ones and the burnt ones.
BURNT_SEEDS = '300-319'
#: The learner settings of the suite before ``hexapod_tune`` (fixed by hand on the training
#: and validation seeds, and on the burnt seeds 300-319): Q starts from the heuristic's
#: one-step value, Alg. 2 explores per state; Alg. 3 explores every move 11 steps deep and
#: greedily after the first move (e0 = 0), updates with a0 = 1 (the model is deterministic),
#: backs its explorations up twice and leaves the heuristic's move only for a gain of 0.03;
#: the composed controller runs with its defaults (explorations 4 steps deep).
LEARNER_SETTINGS = {
    'qlearning.q_init_mode': 'heuristic', 'qlearning.temperature_schedule': 'state',
    'qlearning.temperature_decay': 0.99, 'stochastic.q_init_mode': 'heuristic',
    'stochastic.alpha0': 1.0, 'stochastic.epsilon0': 0.0, 'stochastic.backups': 2,
    'stochastic.switch_margin': 0.03,
}


def walk(model: Any, policy: Any, *, learn: bool, max_steps: int, oracle: OracleCache | None,
         cold: bool = True, horizon: int = 11) -> dict[str, Any]:
    """Walk a policy to the goal and return its scores (from a cold model: fair times)."""
    if cold:
        clear_caches(model)
    episode = run_episode(model, policy, max_steps=max_steps, learn=learn, record=False,
                          check_footholds=True, horizon=horizon)
    summary = episode.summary
    row = {'steps': summary.steps, 'goal': summary.reached_goal,
           'steps_to_goal': summary.steps_to_goal, 'end': summary.end_reason,
           'forbidden_footholds': summary.forbidden_footholds,
           'time_median': summary.decision_time_median, 'time_mean': summary.decision_time_mean,
           'methods': dict(summary.methods)}
    if oracle is not None:
        ratios = cycle_ratios(model, episode, oracle)
        row['cycle_mean'] = sum(ratios) / len(ratios) if ratios else None
        row['cycle_min'] = min(ratios) if ratios else None
    return row


def suite_config(settings: Mapping[str, Any]) -> LearnerConfig:
    """Return the learner configuration of the suite's parameters (as ``--set`` would)."""
    return LearnerConfig.from_mapping(settings)


def train_learner(name: str, config: LearnerConfig, models: Sequence[Any], *, epochs: int,
                  max_steps: int) -> Any:
    """Return a learner trained online over whole walks of the models, ``epochs`` times."""
    policy = make_policy(name, config, seed=0, learning=True)
    for _ in range(epochs):
        for model in models:
            run_episode(model, policy, max_steps=max_steps, learn=True, record=False,
                        check_footholds=False)
    return policy


def train_unit(*, family: str, formulation: str, learner: str, train_seeds: Sequence[int],
               epochs: int, max_steps: int, settings: Mapping[str, Any]) -> dict[str, Any]:
    """Sweep unit: train one learner on a family's seeds A; the policy comes back pickled."""
    begin = time.perf_counter()
    models = [make_model(generate(family, seed=seed), formulation) for seed in train_seeds]
    policy = train_learner(learner, suite_config(settings), models, epochs=epochs,
                           max_steps=max_steps)
    for model in models:
        clear_caches(model)
    return {'policy': dumps_policy(policy), 'seconds': time.perf_counter() - begin}


def dumps_policy(policy: Any) -> str:
    """Return a trained policy pickled (base64 text), its per-model memos left behind.

    A weak-keyed memo (the composed controller's complexity profiles by model) holds only
    entries for the training terrains, which no later walk sees, and cannot be pickled: it is
    sent empty, which is what a fresh copy of it would find on a new terrain anyway.
    """
    buffer = io.BytesIO()
    pickler = pickle.Pickler(buffer, protocol=pickle.HIGHEST_PROTOCOL)
    pickler.dispatch_table = {**copyreg.dispatch_table,
                              weakref.WeakKeyDictionary: lambda _: (weakref.WeakKeyDictionary,
                                                                    ())}
    pickler.dump(policy)
    return base64.b64encode(buffer.getvalue()).decode('ascii')


def oracle_unit(*, family: str, seed: int, horizon: int, max_steps: int,
                cycles: bool) -> dict[str, Any]:
    """Sweep unit: the receding-horizon oracle's walk of one terrain (the source's moves).

    The rich key changes no move and the free formulation's exact search is far too large
    (a few hundred thousand stances per level), so one walk serves every formulation.
    """
    model = make_model(generate(family, seed=seed), 'source')
    return walk(model, make_policy('horizon_oracle'), learn=False, max_steps=max_steps,
                oracle=OracleCache(horizon) if cycles else None, horizon=horizon)


def walk_unit(trained: Mapping[str, str], *, family: str, formulation: str, seed: int,
              learners: Sequence[str], modes: Sequence[str], horizon: int, max_steps: int,
              cycles: Sequence[str], settings: Mapping[str, Any]) -> list[dict[str, Any]]:
    """Sweep unit: one held-out terrain walked by the heuristic and every learner and mode."""
    terrain = generate(family, seed=seed)
    model = make_model(terrain, formulation)
    oracle = OracleCache(horizon)
    config = suite_config(settings)

    def scored(name: str) -> OracleCache | None:
        return oracle if name in cycles else None
    base = {'family': family, 'formulation': formulation, 'seed': seed,
            'terrain': terrain.name}
    rows = [{**base, 'policy': 'heuristic', 'mode': '-',
             **walk(model, make_policy('heuristic'), learn=False, max_steps=max_steps,
                    oracle=scored('heuristic'), horizon=horizon)}]
    for name in learners:
        pickled = trained.get(training_key(family, formulation, name))
        for mode in modes:
            if mode == 'fresh':
                policy = make_policy(name, config, seed=0, learning=True)
            else:
                policy = pickle.loads(base64.b64decode(pickled))
                policy.learning = mode == 'online'
            rows.append({**base, 'policy': name, 'mode': mode,
                         **walk(model, policy, learn=mode != 'frozen', max_steps=max_steps,
                                oracle=scored(name), horizon=horizon)})
    return rows


def training_key(family: str, formulation: str, learner: str) -> str:
    """Return the sweep key of one training run."""
    return f'train/{family}/{formulation}/{learner}'


def suite_unit(*, kind: str, **args: Any) -> Any:
    """Run one unit of the suite's first stage (training runs and oracle walks)."""
    return {'train': train_unit, 'oracle': oracle_unit}[kind](**args)


def run_suite(*, families: Sequence[str], formulations: Sequence[str], learners: Sequence[str],
              modes: Sequence[str], train_seeds: Sequence[int], test_seeds: Sequence[int],
              basic_seeds: Sequence[int], epochs: int, horizon: int, max_steps: int,
              cycles: Sequence[str], settings: Mapping[str, Any], out: Path,
              options: SweepOptions, horizon_oracle: bool = True) -> list[dict[str, Any]]:
    """Run the suite's two sweeps (training and oracle walks, then the walks); return rows.

    Learners are trained only for the frozen and online modes; without ``horizon_oracle``
    the receding-horizon oracle is not walked (the best known walk is then the suite's own).
    """
    def seeds_of(family: str) -> Sequence[int]:
        return test_seeds if family in COMPLEX_FAMILIES else basic_seeds

    common = {'horizon': horizon, 'max_steps': max_steps}
    first = [Unit(training_key(family, formulation, learner),
                  {'kind': 'train', 'family': family, 'formulation': formulation,
                   'learner': learner, 'train_seeds': list(train_seeds), 'epochs': epochs,
                   'max_steps': max_steps, 'settings': dict(settings)})
             for family in families for formulation in formulations for learner in learners
             if set(modes) - {'fresh'}]
    first += [Unit(f'oracle/{family}/{seed}',
                   {'kind': 'oracle', 'family': family, 'seed': seed,
                    'cycles': 'horizon_oracle' in cycles, **common})
              for family in families for seed in seeds_of(family) if horizon_oracle]
    done = run_sweep(suite_unit, first, path=out / 'units_train.jsonl', options=options,
                     label='suite training and oracle walks')
    trained = {key: value['policy'] for key, value in done.items() if key.startswith('train/')}
    seconds = {key: value['seconds'] for key, value in done.items() if key.startswith('train/')}
    second = [Unit(f'walk/{family}/{formulation}/{seed}',
                   {'family': family, 'formulation': formulation, 'seed': seed,
                    'learners': list(learners), 'modes': list(modes), 'cycles': list(cycles),
                    'settings': dict(settings), **common})
              for family in families for formulation in formulations
              for seed in seeds_of(family)]
    walks = run_sweep(walk_unit, second, path=out / 'units_walk.jsonl', shared=trained,
                      options=options, label='suite walks')
    rows: list[dict[str, Any]] = []
    for unit in second:
        a = unit.args
        found = walks[unit.key]
        rows.append(found[0])
        terrain = {key: found[0][key] for key in ('family', 'formulation', 'seed', 'terrain')}
        if horizon_oracle:
            rows.append({**terrain, 'policy': 'horizon_oracle', 'mode': '-',
                         **done[f'oracle/{a["family"]}/{a["seed"]}']})
        for row in found[1:]:
            row['train_seconds'] = seconds.get(training_key(a['family'], a['formulation'],
                                                            row['policy']), 0.0)
            rows.append(row)
    return rows


def timing(config: LearnerConfig, policies: Sequence[str], *, spec: str, seed: int,
           max_steps: int) -> list[dict[str, Any]]:
    """Return each policy's median and mean decision time on a cold model of one map."""
    terrain = generate(spec, seed=seed)
    result = []
    for name in policies:
        model = make_model(terrain, 'source')
        policy = make_policy(name, config, seed=0, learning=canonical_name(name) in LEARNERS)
        row = walk(model, policy, learn=True, max_steps=max_steps, oracle=None, cold=True)
        result.append({'policy': name, 'terrain': terrain.name, 'steps': row['steps'],
                       'time_median_ms': row['time_median'] * 1e3,
                       'time_mean_ms': row['time_mean'] * 1e3, 'methods': row['methods']})
    return result


#: The learning curves of ``--curves``: (file stem, method, family, seed, passes, settings).
CURVES = (
    ('learning_curve_alg2_ditches_source', 'qlearning', 'ditches', 0, 3000, 'source'),
    ('learning_curve_alg2_ditches', 'qlearning', 'ditches', 0, 3000, 'suite'),
    ('learning_curve_alg3_ditches', 'stochastic', 'ditches', 0, 300, 'suite'),
    ('learning_curve_alg2_clusters', 'qlearning', 'clusters', 0, 3000, 'suite'),
    ('learning_curve_alg2_clusters_source', 'qlearning', 'clusters', 0, 3000, 'source'),
    ('learning_curve_alg3_clusters', 'stochastic', 'clusters', 0, 300, 'suite'),
)


def first_pass_beating_heuristic(results: Sequence[Any]) -> int | None:
    """Return the first pass whose greedy walk goes further than the heuristic's (or None)."""
    for result in results:
        if result.greedy_distance > result.heuristic_distance + 1e-9:
            return result.index
    return None


def passes_below_heuristic(results: Sequence[Any]) -> int:
    """Return how many passes' greedy walks fell short of the heuristic's distance."""
    return sum(r.greedy_distance < r.heuristic_distance - 1e-9 for r in results)


def curves(out: Path, *, horizon: int, quiet: bool,
           only: Sequence[str] = ()) -> list[dict[str, Any]]:
    """Train Alg. 2 and Alg. 3 on single complex terrains (training seeds); write the curves.

    With ``only`` (file stems of :data:`CURVES`) just those are trained again; the other
    entries of an existing ``curves.json`` in ``out`` are kept.  Each curve reports the first
    pass whose greedy walk beats the heuristic and how many passes fell below it: "0.95 of
    the oracle" is met before any learning wherever the heuristic already scores 0.95.
    """
    from .train import first_pass_reaching, plot_learning_curve, train, write_csv

    found = []
    for stem, method, family, seed, passes, settings in CURVES:
        if only and stem not in only:
            continue
        config = LearnerConfig().updated(LEARNER_SETTINGS if settings == 'suite' else {})
        model = make_model(generate(family, seed=seed), 'source')
        policy = make_policy(method, config, seed=0, learning=True)
        bar = ProgressBar(passes, label=f'{stem} ', enabled=not quiet)
        results = train(policy, [(f'{family}#seed={seed}', model)], passes=passes,
                        horizon=horizon, on_pass=lambda r: bar.update(r.index))
        bar.close()
        write_csv(out / f'{stem}.csv', results)
        name = {'qlearning': 'Alg. 2', 'stochastic': 'Alg. 3'}[method]
        plot_learning_curve(out / f'{stem}.png', results, horizon=horizon,
                            title=f'{name} ({settings} settings) on {family}, seed {seed}')
        ratios = [r.ratio for r in results]
        found.append({'curve': stem, 'method': method, 'family': family, 'seed': seed,
                      'settings': settings, 'passes': passes,
                      'oracle': results[0].oracle_distance,
                      'heuristic': results[0].heuristic_distance,
                      'first_pass_95': first_pass_reaching(results, 0.95),
                      'first_pass_beating_heuristic': first_pass_beating_heuristic(results),
                      'passes_below_heuristic': passes_below_heuristic(results),
                      'best_ratio': max(ratios), 'final_ratio': ratios[-1]})
    written = found
    if only and (out / 'curves.json').exists():
        fresh = {entry['curve']: entry for entry in found}
        kept = json.loads((out / 'curves.json').read_text())
        written = [fresh.pop(entry['curve'], entry) for entry in kept] + list(fresh.values())
    write_json(out / 'curves.json', written)
    return found


def build_parser() -> argparse.ArgumentParser:
    """Return the command-line parser."""
    parser = argparse.ArgumentParser(
        prog='hexapod_eval_suite', description=__doc__.split('\n\n')[0],
        formatter_class=argparse.ArgumentDefaultsHelpFormatter)
    parser.add_argument('--families', default=','.join(COMPLEX_FAMILIES + BASIC_FAMILIES),
                        help='comma-separated generator names')
    parser.add_argument('--basic-test-seeds', default=BASIC_HELD_OUT_SEEDS,
                        help='held-out seeds B of the basic families')
    parser.add_argument('--train-seeds', default=TRAIN_SEEDS, help='training seeds A')
    parser.add_argument('--test-seeds', default=HELD_OUT_SEEDS,
                        help='held-out seeds B of the complex families')
    parser.add_argument('--formulations', default='source,rich',
                        help=f'comma-separated, of {", ".join(FORMULATIONS)}')
    parser.add_argument('--learners', default=','.join(LEARNERS))
    parser.add_argument('--modes', default=','.join(MODES))
    parser.add_argument('--epochs', type=positive_int, default=1,
                        help='training walks per seed A')
    parser.add_argument('--horizon', type=positive_int, default=11, help='K')
    parser.add_argument('--max-steps', type=positive_int, default=400,
                        help='step budget of a walk')
    parser.add_argument('--cycle-policies', default='heuristic,composed,stochastic',
                        help='policies whose walks are also scored per K-step cycle against '
                             'the oracle (a K-step search per cycle; "" for none)')
    parser.add_argument('--curves', action='store_true',
                        help='only train the learning curves of Alg. 2 and Alg. 3 on single '
                             'complex terrains into --out (PNG, CSV, curves.json)')
    parser.add_argument('--curve', action='append', default=[], metavar='STEM',
                        choices=[entry[0] for entry in CURVES],
                        help='with --curves: only this curve (repeatable); the others in '
                             'curves.json are kept')
    parser.add_argument('--headroom', action='store_true',
                        help='only compute the strong references (receding-horizon and block '
                             'oracles, beam search) and the lower bound of every test terrain '
                             'into --out (cached in references.jsonl)')
    parser.add_argument('--references', default=None, metavar='FOLDER',
                        help='score the suite against the --headroom cache in FOLDER')
    parser.add_argument('--beam', type=positive_int, default=2000,
                        help='stances per level of the --headroom beam search')
    parser.add_argument('--combine', nargs='+', default=None, metavar='SUITE_JSON',
                        help='only combine the suite.json files of earlier runs into --out')
    parser.add_argument('--config', default=None, metavar='YAML',
                        help='learner parameter file (e.g. the one hexapod_tune writes) '
                             'instead of the suite settings')
    parser.add_argument('--set', action='append', default=[], metavar='KEY=VALUE',
                        help='override a learner parameter (on top of the suite settings)')
    parser.add_argument('--timing-map', default='mixed:width=3,ditch_stretch=0',
                        help='map of the decision-time measurement ("" to skip)')
    parser.add_argument('--no-horizon-oracle', action='store_true',
                        help='do not walk the receding-horizon oracle (its walks cost the most)')
    parser.add_argument('--figure', default=None, metavar='JSON',
                        help='also write the summary as a docs figure file (e.g. '
                             'docs/figures/suite_heldout.json)')
    parser.add_argument('--out', default='report/suite', help='folder of the outputs')
    parser.add_argument('--quiet', action='store_true', help='no progress on stderr')
    add_sweep_arguments(parser)
    return parser


def settings_of(config_path: str | None, overrides: Sequence[str]) -> dict[str, Any]:
    """Return the suite's learner parameters: the suite settings or a file, then ``--set``."""
    if config_path:
        base = load_learner_config(config_path).to_parameters()
    else:
        base = LearnerConfig().updated(LEARNER_SETTINGS).to_parameters()
    settings = {**base, **parse_overrides(overrides)}
    LearnerConfig.from_mapping(settings)
    return settings


def main(argv: Sequence[str] | None = None) -> int:
    """Run the suite."""
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        families = split_names(args.families)
        # Each family is generated once to check it; --combine walks none (it reads results).
        for family in families if not args.combine else ():
            generate(family, seed=0)
        formulations = split_names(args.formulations)
        for formulation in formulations:
            if formulation not in FORMULATIONS:
                raise ValueError(f'--formulations: unknown {formulation!r}; known: '
                                 f'{", ".join(FORMULATIONS)}')
        learners = [canonical_name(n) for n in split_names(args.learners)]
        modes = split_names(args.modes)
        if any(m not in MODES for m in modes):
            raise ValueError(f'--modes: expected some of {", ".join(MODES)}')
        train_seeds = parse_seeds(args.train_seeds)
        test_seeds = parse_seeds(args.test_seeds)
        basic_seeds = parse_seeds(args.basic_test_seeds)
        if set(train_seeds) & (set(test_seeds) | set(basic_seeds)):
            raise ValueError('--train-seeds and the test seeds must not overlap')
        settings = settings_of(args.config, args.set)
        cycles = [canonical_name(n) for n in split_names(args.cycle_policies)]
    except (ValueError, OSError) as error:
        parser.error(str(error))
    options = SweepOptions.from_args(args)
    out = Path(args.out)
    if args.combine:
        return combine(args.combine, out)
    out.mkdir(parents=True, exist_ok=True)
    try:
        if args.headroom:
            from .headroom import run_headroom

            run_headroom(families, test_seeds, basic_seeds, complex_families=COMPLEX_FAMILIES,
                         beam=args.beam, max_steps=args.max_steps, out=out, options=options)
            return 0
        if args.curves:
            for found in curves(out, horizon=args.horizon, quiet=args.quiet, only=args.curve):
                print(f'{found["curve"]}: heuristic {found["heuristic"]:.2f} m, oracle '
                      f'{found["oracle"]:.2f} m; first pass >= 95%: {found["first_pass_95"]}; '
                      f'first pass beating the heuristic: '
                      f'{found["first_pass_beating_heuristic"]}; passes below it: '
                      f'{found["passes_below_heuristic"]}; best {found["best_ratio"]:.3f}, '
                      f'final {found["final_ratio"]:.3f}')
            return 0
        begin = time.perf_counter()
        # One Ray instance for both sweeps (each would otherwise start and stop its own).
        with ray_session(options):
            rows = run_suite(families=families, formulations=formulations,
                             learners=learners, modes=modes, train_seeds=train_seeds,
                             test_seeds=test_seeds, basic_seeds=basic_seeds,
                             epochs=args.epochs, horizon=args.horizon,
                             max_steps=args.max_steps, cycles=cycles, settings=settings,
                             out=out, options=options,
                             horizon_oracle=not args.no_horizon_oracle)
        references = None
        if args.references:
            from .headroom import load_references

            references = load_references(Path(args.references))
    except (SweepError, KeyboardInterrupt) as error:
        return sweep_exit('hexapod_eval_suite', error,
                          'the finished units are kept: run again with --resume')
    config = LearnerConfig.from_mapping(settings)
    times = (timing(config, ('heuristic', 'tmap', 'composed', 'stochastic', 'qlearning'),
                    spec=args.timing_map, seed=7, max_steps=args.max_steps)
             if args.timing_map else [])
    write_outputs(out, rows, times, {
        'settings': json_ready(copy.deepcopy(settings)), 'config': args.config,
        'overrides': args.set, 'train_seeds': train_seeds, 'test_seeds': test_seeds,
        'basic_test_seeds': basic_seeds, 'epochs': args.epochs, 'horizon': args.horizon,
        'seconds': time.perf_counter() - begin}, references=references)
    if args.figure:
        from .suite_report import write_figure

        write_figure(args.figure, rows, times, references=references,
                     command=['hexapod_eval_suite', *(sys.argv[1:] if argv is None else argv)],
                     facts={'config': args.config, 'test_seeds': test_seeds,
                            'basic_test_seeds': basic_seeds, 'families': families,
                            'formulations': formulations})
    return 0


if __name__ == '__main__':
    sys.exit(main())
