"""The PyBullet audit's figures: the table and the README summary count what was walked."""

from hexapod_sim.benchmarks.pybullet_audit import new_figures, render, render_summary


def _figures():
    data = new_figures()
    data.update(steps=120, straight_steps=100, turn_steps=20, feet_checked=720, inside=0,
                min_gap_m=0.02031, terrains='dense_minefield seeds 5000-5019',
                placement_tolerance_m=0.01, seeds_done=3)
    data['walks'] = [{'terrain': 'a', 'skipped': 'no route: ...', 'steps': 0},
                     {'terrain': 'b', 'stopped': 'goal', 'steps': 70},
                     {'terrain': 'c', 'stopped': 'deadlock', 'steps': 50}]
    return data


def test_the_table_says_what_was_walked_and_with_which_tolerance():
    text = render(_figures())
    assert '| terrains walked / without a route at the tolerance | 2 / 1 |' in text
    assert '| walks that reached the goal | 1 of 3 |' in text
    assert '| planned with placement tolerance | 10 mm |' in text
    assert '| PyBullet steps (straight / turn) | 120 (100 / 20) |' in text
    assert 'no (a chunk: resume it)' in text


def test_the_summary_counts_the_walks_without_a_route_from_the_stripped_walks_too():
    data = _figures()
    stripped = {**data, 'walks': [{'stopped': w.get('stopped', '')} for w in data['walks']]}
    for figures in (data, stripped):
        text = render_summary(figures)
        assert '**120 steps** (20 of them turn steps)' in text
        assert '**0 inside the margin**' in text and '0.02031 m' in text
        assert '1 walks reached the goal and 1 terrains had no route' in text
        assert '3 walked so far' in text
    data['finished'] = True
    assert 'walked so far' not in render_summary(data)
