"""Strong references and a proven lower bound of the steps to the goal, once per terrain.

The receding-horizon oracle is not the limit: planning K steps and executing them all (the
*block* oracle) often walks fewer steps, and so can a wide beam search over the whole walk.
For every test terrain (the source's moves) :func:`run_headroom` walks

* ``rh11``, ``rh15``: the receding-horizon oracle at K = 11 and 15;
* ``block11``, ``block15``: the block oracle at K = 11 and 15;
* ``beam``: a beam search to the goal line keeping the ``beam`` furthest stances per step;

and computes the proven lower bound :func:`lower_bound_steps`.  Every reference is a walk the
model can make, so the best of them bounds the best walk from above; the lower bound bounds
it from below.  Each (terrain, reference) is one sweep unit, cached in ``references.jsonl``
(never computed twice); ``references.json`` and ``references.md`` summarise them.
"""

from __future__ import annotations

from dataclasses import replace
import math
from pathlib import Path
import statistics
from typing import Any, Sequence

from hexapod_planner.model import WalkingModel, WalkState
from hexapod_terrain.files import write_text_atomic
from hexapod_terrain.generators import generate
from .common import write_json
from .sweep import run_sweep, SweepOptions, Unit
from ..config import LearnerConfig
from ..episode import run_episode
from ..formulation import make_model
from ..policies.oracle import goal_body_index, OraclePolicy
from ..policy import cache_for

#: The references: name -> (K, replan) of an oracle walk, or None for the beam search.
REFERENCES = {'rh11': (11, True), 'rh15': (15, True), 'block11': (11, False),
              'block15': (15, False), 'beam': None}


def largest_advance_cells(model: WalkingModel) -> int:
    """Return the largest body shift any step can make, in samples (a proven bound).

    A stance foot stays in its leg's workspace, ``[body + back, body + front]``, before and
    after the shift (the stroke ends where the first stance foot reaches its back limit,
    and every swing foot lands inside its workspace), so an action whose stance legs are
    ``S`` shifts the body by at most ``min(front - back for the legs of S)``.
    """
    best = 0
    for action in model.actions:
        stance = model._stance[action]
        best = max(best, min(model.workspace_cells[leg][1] - model.workspace_cells[leg][0]
                             for leg in stance))
    return best


def lower_bound_steps(model: WalkingModel, state: WalkState | None = None) -> int:
    """Return a proven lower bound of the steps from a stance to the goal line."""
    state = state or model.initial_state()
    goal = goal_body_index(model, state)
    if not math.isfinite(goal):
        return 0
    per_step = largest_advance_cells(model)
    return int(math.ceil(max(goal - state.body, 0) / per_step)) if per_step else 0


def beam_walk(model: WalkingModel, *, width: int, max_steps: int) -> int | None:
    """Return the steps of the shortest walk to the goal a beam search finds (None: none)."""
    cache = cache_for(model)
    level = [model.initial_state()]
    for depth in range(1, max_steps + 1):
        following = {t.next_state for state in level for t in cache.moves(state)}
        if not following:
            return None
        if any(model.is_goal(state) for state in following):
            return depth
        # A total order (body, then feet) keeps the beam independent of set iteration order.
        level = sorted(following, key=lambda s: (-s.body, -sum(s.feet), s.feet))[:width]
    return None


def reference_unit(*, family: str, seed: int, reference: str, beam: int,
                   max_steps: int) -> dict[str, Any]:
    """Sweep unit: one reference's steps to the goal on one terrain (None: goal not reached)."""
    import time

    begin = time.perf_counter()
    model = make_model(generate(family, seed=seed), 'source')
    spec = REFERENCES[reference]
    if spec is None:
        steps = beam_walk(model, width=beam, max_steps=max_steps)
    else:
        horizon, replan = spec
        policy = OraclePolicy(replace(LearnerConfig().oracle, horizon=horizon, replan=replan))
        summary = run_episode(model, policy, max_steps=max_steps, learn=False, record=False,
                              check_footholds=True, horizon=horizon).summary
        if summary.forbidden_footholds:
            raise RuntimeError(f'{reference} stepped on {summary.forbidden_footholds} '
                               'forbidden footholds')
        steps = summary.steps_to_goal
    return {'steps': steps, 'seconds': time.perf_counter() - begin}


def terrain_key(family: str, seed: int) -> str:
    """Return the key of one terrain in the references."""
    return f'{family}/{seed}'


def run_headroom(families: Sequence[str], test_seeds: Sequence[int], basic_seeds: Sequence[int],
                 *, complex_families: Sequence[str], beam: int, max_steps: int, out: Path,
                 options: SweepOptions, references: Sequence[str] = tuple(REFERENCES)
                 ) -> dict[str, dict[str, Any]]:
    """Compute (or read from the cache) every reference of every test terrain; write them."""
    terrains = [(family, seed) for family in families
                for seed in (test_seeds if family in complex_families else basic_seeds)]
    units = [Unit(f'{terrain_key(f, s)}/{name}', {'family': f, 'seed': s, 'reference': name,
                                                  'beam': beam, 'max_steps': max_steps})
             for f, s in terrains for name in references]
    cached = replace(options, resume=True)
    done = run_sweep(reference_unit, units, path=out / 'references.jsonl', options=cached,
                     label='headroom references')
    table: dict[str, dict[str, Any]] = {}
    for family, seed in terrains:
        key = terrain_key(family, seed)
        entry: dict[str, Any] = {name: done[f'{key}/{name}']['steps'] for name in references}
        model = make_model(generate(family, seed=seed), 'source')
        entry['lower_bound'] = lower_bound_steps(model)
        found = [v for name, v in entry.items() if name != 'lower_bound' and v is not None]
        entry['best'] = min(found) if found else None
        table[key] = entry
    write_json(out / 'references.json', table)
    text = references_markdown(table, references)
    write_text_atomic(out / 'references.md', text)
    print(text)
    return table


def load_references(folder: Path) -> dict[str, dict[str, Any]]:
    """Return the references cached in a ``--headroom`` folder (``references.json``)."""
    import json

    path = folder / 'references.json'
    try:
        return json.loads(path.read_text())
    except (OSError, ValueError) as error:
        raise ValueError(f'--references: {path}: {error}') from None


def references_markdown(table: dict[str, dict[str, Any]], references: Sequence[str]) -> str:
    """Return the references' mean steps per family as a Markdown table."""
    names = list(references) + ['best', 'lower_bound']
    out = ['| family | terrains | ' + ' | '.join(names) + ' |',
           '| --- | --- | ' + ' | '.join('---' for _ in names) + ' |']
    families = dict.fromkeys(key.split('/')[0] for key in table)
    for family in families:
        items = [v for k, v in table.items() if k.split('/')[0] == family]
        cells = []
        for name in names:
            values = [v[name] for v in items if v.get(name) is not None]
            missing = len(items) - len(values)
            cell = f'{statistics.mean(values):.2f}' if values else '-'
            cells.append(cell + (f' ({missing} no goal)' if missing and values else ''))
        out.append(f'| {family} | {len(items)} | ' + ' | '.join(cells) + ' |')
    return '\n'.join(out) + '\n'
