"""The docs tool: blocks rewritten from their figure files, and the check that catches drift."""

import json

import pytest

from hexapod_sim.docs import blocks, figures, measure, render, renderers, tool
from hexapod_sim.docs.measure import count_tests, transcript

STAMP = {'date': '2026-12-19T20:00:00+00:00', 'machine': 'Linux x86_64, 2 cores, 23 GB',
         'command': 'demo_tool --out docs/figures/demo.json'}


def _repo(tmp_path, page_text, data=None, name='demo'):
    """Make a minimal repository: README.md, src/, a page under docs/ and one figure file."""
    (tmp_path / 'src').mkdir()
    (tmp_path / 'docs' / 'figures').mkdir(parents=True)
    (tmp_path / 'README.md').write_text('# demo\n')
    page = tmp_path / 'docs' / 'page.md'
    page.write_text(page_text)
    if data is not None:
        (tmp_path / 'docs' / 'figures' / f'{name}.json').write_text(json.dumps(data))
    return page


PAGE = ('# Page\n\nBefore.\n\n<!-- generated: docs/figures/demo.json -->\nstale 41 steps\n'
        '<!-- end -->\n\nAfter.\n')


def test_rewrite_then_check_passes_and_keeps_the_prose(tmp_path):
    page = _repo(tmp_path, PAGE, {'measured': STAMP, 'steps': 38, 'margin': 0.034})
    assert tool.main(['--check', '--root', str(tmp_path)]) == 1
    assert tool.main(['--root', str(tmp_path)]) == 0
    text = page.read_text()
    assert 'stale' not in text and '| steps | 38 |' in text
    assert text.startswith('# Page\n\nBefore.\n\n') and text.endswith('<!-- end -->\n\nAfter.\n')
    assert 'Measured 2026-12-19T20:00:00+00:00 on Linux x86_64, 2 cores' in text
    assert '`demo_tool --out docs/figures/demo.json`' in text
    assert tool.main(['--check', '--root', str(tmp_path)]) == 0
    assert tool.main(['--root', str(tmp_path)]) == 0 and page.read_text() == text


def test_a_hand_edited_block_fails_the_check(tmp_path, capsys):
    page = _repo(tmp_path, PAGE, {'measured': STAMP, 'steps': 38})
    tool.main(['--root', str(tmp_path)])
    page.write_text(page.read_text().replace('| steps | 38 |', '| steps | 37 |'))
    capsys.readouterr()
    assert tool.main(['--check', '--root', str(tmp_path)]) == 1
    err = capsys.readouterr().err
    assert 'docs/page.md:5: block differs from docs/figures/demo.json' in err


def test_the_named_renderer_is_used(tmp_path):
    data = {'measured': STAMP, 'renderer': 'hexapod_sim.docs.renderers:test_count',
            'tests': 12, 'by_folder': {'hexapod_sim': 10, 'test/': 2}}
    page = _repo(tmp_path, PAGE, data)
    assert tool.main(['--root', str(tmp_path)]) == 0
    assert 'The suite holds **12 tests** (`hexapod_sim` 10, `test/` 2).' in page.read_text()


def test_a_block_may_name_another_view_of_its_renderer_module(tmp_path, capsys):
    data = {'measured': STAMP, 'renderer': 'hexapod_learner.tools.audit_report:render',
            'steps': 1000, 'turn_steps': 10, 'turns': 3, 'terrains': 4, 'feet_checked': 6000,
            'walks': 30, 'min_gap_m': 0.0201, 'min_margin_m': 0.031, 'violations': []}
    view = PAGE.replace('demo.json -->', 'demo.json view=render_summary -->')
    page = _repo(tmp_path, view + view.replace('# Page', ''), data)
    assert tool.main(['--root', str(tmp_path)]) == 0
    text = page.read_text()
    assert text.count('Walking-model audit: **1,000 steps**') == 2
    assert '| figure | value |' not in text
    page.write_text(PAGE.replace('demo.json -->', 'demo.json view=no_such_view -->'))
    assert tool.main(['--check', '--root', str(tmp_path)]) == 1
    assert "has no function 'no_such_view'" in capsys.readouterr().err


@pytest.mark.parametrize('data, message', [
    (None, 'figure file missing'),
    ({'steps': 3}, '"measured" must be an object'),
    ({'measured': {**STAMP, 'machine': ''}}, '"measured" must be an object'),
    ({'measured': STAMP, 'renderer': 'no_such_module:render'}, 'cannot import no_such_module'),
    ({'measured': STAMP, 'renderer': 'hexapod_sim.docs.renderers:nothing'}, 'has no function'),
    ({'measured': STAMP, 'renderer': 'hexapod_sim.docs.renderers:main_job'}, 'failed: KeyError'),
])
def test_a_bad_figure_file_is_one_line_and_the_block_is_kept(tmp_path, capsys, data, message):
    page = _repo(tmp_path, PAGE, data)
    capsys.readouterr()
    assert tool.main(['--root', str(tmp_path)]) == 1
    err = [line for line in capsys.readouterr().err.splitlines() if message in line]
    assert len(err) == 1 and err[0].startswith('hexapod_docs: docs/page.md:5:')
    assert page.read_text() == PAGE


def test_broken_json_is_named(tmp_path, capsys):
    _repo(tmp_path, PAGE)
    (tmp_path / 'docs' / 'figures' / 'demo.json').write_text('{"measured": ')
    assert tool.main(['--check', '--root', str(tmp_path)]) == 1
    assert 'not JSON' in capsys.readouterr().err


@pytest.mark.parametrize('text, message', [
    ('<!-- generated: docs/figures/a.json -->\nbody\n', 'has no <!-- end -->'),
    ('body\n<!-- end -->\n', 'without a generated block'),
    ('<!-- generated: docs/figures/a.json -->\n<!-- generated: docs/figures/b.json -->\n'
     '<!-- end -->\n', 'before the next block'),
])
def test_markers_that_do_not_pair_up(text, message):
    with pytest.raises(blocks.BlockError, match=message):
        blocks.find_blocks(text, 'page.md')


def test_markers_in_code_are_examples_not_blocks():
    text = ('```markdown\n<!-- generated: docs/figures/a.json -->\n<!-- end -->\n```\n'
            'Write `<!-- generated: docs/figures/a.json -->` on a line of its own.\n')
    assert blocks.find_blocks(text, 'page.md') == []


def test_missing_pictures_and_docs_pages_are_reported(tmp_path, capsys):
    page = _repo(tmp_path, '![walk](figures/walk.png) see [model](model.md) and '
                           '[x](https://example.org/a.png), `![code](nowhere.png)`\n')
    (tmp_path / 'README.md').write_text('[the model](docs/model.md) [page](docs/page.md)\n')
    assert tool.main(['--check', '--root', str(tmp_path)]) == 1
    err = capsys.readouterr().err
    assert 'docs/page.md: references figures/walk.png, which is missing' in err
    assert 'README.md: references docs/model.md, which is missing' in err
    assert 'page.md' not in err.replace('docs/page.md: references', '')
    assert 'example.org' not in err and 'nowhere' not in err
    (tmp_path / 'docs' / 'figures' / 'walk.png').write_bytes(b'png')
    (tmp_path / 'docs' / 'model.md').write_text('# model\n')
    assert tool.main(['--check', '--root', str(tmp_path)]) == 0
    assert page.exists()


def test_write_figures_adds_the_contract_and_round_trips(tmp_path):
    path = figures.write_figures(tmp_path / 'x.json', {'value': 1.5}, command=['tool', '--a b'],
                                 renderer='pkg.mod:fn')
    data = figures.load_figures(path)
    assert data['value'] == 1.5 and data['renderer'] == 'pkg.mod:fn'
    assert data['measured']['command'] == "tool '--a b'"
    assert set(data['measured']) == {'date', 'machine', 'command'}


def test_generic_renderer_tables_lists_of_objects():
    text = render.generic({'measured': STAMP, 'total': 1064907, 'gap': 0.02,
                           'rows': [{'policy': 'heuristic', 'steps': 118323},
                                    {'policy': 'random', 'steps': 344385, 'note': True}]})
    assert '| total | 1,064,907 |' in text and '| gap | 0.02 |' in text
    assert '| policy | steps | note |' in text and '| random | 344,385 | yes |' in text
    assert 'measured' not in text


def test_main_job_renderer_says_steps_and_turns():
    summary = {'steps': 44, 'turns': 2, 'turn_steps': 6, 'reached_goal': True, 'deadlock': False,
               'goal_x': 7.0, 'distance': 6.34, 'route': [[0, 0, 0, 1]] * 3, 'route_length': 6.34,
               'forbidden_footholds': 0, 'refused': 0, 'min_margin': 0.034,
               'turn_min_margin': 0.0437, 'methods': {'heuristic': 4, 'q': 27},
               'heuristic_only_steps': 37, 'wall_time_s': 36.2, 'backend': 'pybullet',
               'method': 'composed', 'terrain': 'mixed'}
    text = renderers.main_job({'measured': STAMP, 'summary': summary})
    assert 'reached the goal (x = 7.00 m) in **44 straight steps**' in text
    assert '| turns in place | 2, of 6 steps in all |' in text and '3 segments, 6.34 m' in text
    assert '34.0 mm; turn steps 43.7 mm' in text and 'heuristic 4, q 27' in text


def test_count_tests_by_folder():
    out = ('src/hexapod_sim/test/test_a.py::test_x\nsrc/hexapod_sim/test/test_a.py::test_y[1]\n'
           'test/test_graph.py::test_z\n\n3 tests collected in 1.0s\n')
    assert count_tests(out) == {'hexapod_sim': 2, 'test/': 1}


@pytest.mark.parametrize('argv, message', [
    (['--measure', 'everything'], "unknown measurement 'everything'"),
    (['--check', '--measure', 'tests'], '--check measures nothing'),
    (['--root', '/'], 'is not the repository'),
])
def test_bad_arguments_are_one_line(argv, message, capsys):
    with pytest.raises(SystemExit) as stop:
        tool.main(argv)
    assert stop.value.code == 2 and message in capsys.readouterr().err


def test_the_transcript_keeps_the_launchers_lines_and_the_first_steps():
    printed = ['hexapod_launch: route of 3 segment(s)', '[sim] [INFO] ready',
               'step    0  x  0.45 m', 'step    1  x  0.55 m', 'step    2  x  0.75 m',
               'step    3  x  0.95 m', 'summary: reached the goal in 38 steps',
               'steps: this walk 38']
    assert transcript(printed) == ['hexapod_launch: route of 3 segment(s)', 'step    0  x  0.45 m',
                                   'step    1  x  0.55 m', '...',
                                   'summary: reached the goal in 38 steps', 'steps: this walk 38']
    text = renderers.transcript({'measured': STAMP, 'lines': ['a', 'b']})
    assert text == '```text\na\nb\n```'
    assert blocks.find_blocks(f'<!-- generated: x.json -->\n{text}\n<!-- end -->\n', 'p')


def test_prose_lines_skip_code_and_generated_blocks():
    text = ('a 1 mm\n```text\n2 mm\n```\n<!-- generated: docs/figures/demo.json -->\n3 mm\n'
            '<!-- end -->\nb 4 mm\n')
    assert blocks.prose_lines(text, 'page.md') == [(1, 'a 1 mm'), (8, 'b 4 mm')]


def test_sim_bench_keeps_the_benchs_lines_and_refuses_a_failed_run(tmp_path, monkeypatch):
    (tmp_path / 'docs' / 'figures').mkdir(parents=True)
    printed = ['hexapod_sim_bench: targets', 'terrain  pb steps', 'flat  20  6.0x', '']
    monkeypatch.setattr(measure, '_run_echoed', lambda argv, root: (printed, 0))
    path = measure.sim_bench(tmp_path, 'hexapod_docs --measure sim_bench', lambda line: None)
    data = figures.load_figures(path)
    assert data['lines'] == printed[:3]
    assert data['measured']['command'] == 'hexapod_docs --measure sim_bench'
    assert render.render_block_body(data, 'sim_bench').startswith('```text\nhexapod_sim_bench')
    monkeypatch.setattr(measure, '_run_echoed', lambda argv, root: (printed[:1], 1))
    with pytest.raises(RuntimeError, match='exit code 1'):
        measure.sim_bench(tmp_path, 'hexapod_docs --measure sim_bench', lambda line: None)


def test_suite_time_records_make_test_and_refuses_a_failed_run(tmp_path, monkeypatch):
    (tmp_path / 'docs' / 'figures').mkdir(parents=True)
    printed = ['.venv/bin/python -m pytest -n 3 --dist loadfile', '....',
               '====== 986 passed, 1 warning in 202.37s (0:03:22) ======']
    runs = []
    monkeypatch.setattr(measure, '_run_echoed',
                        lambda argv, root: runs.append(argv) or (printed, 0))
    path = measure.suite_time(tmp_path, 'hexapod_docs --measure suite_time', lambda line: None)
    data = figures.load_figures(path)
    assert runs == [['make', 'test']]
    assert data['counts'] == {'passed': 986} and data['workers'] == 3
    assert data['wall_s'] >= 0 and data['cpu_s'] >= 0
    assert render.render_block_body(data, 'suite_time').startswith(
        '`make test` passed 986 tests in **0 min 00 s** on 3 pytest workers')
    for lines, code in ((printed[:2] + ['=== 1 failed, 985 passed in 200.0s ==='], 1),
                        (printed[:2] + ['=== 985 passed, 1 error in 200.0s ==='], 0),
                        (printed[:2], 0)):
        monkeypatch.setattr(measure, '_run_echoed', lambda argv, root: (lines, code))
        with pytest.raises(RuntimeError, match='make test failed'):
            measure.suite_time(tmp_path, 'hexapod_docs --measure suite_time', lambda line: None)


def test_measure_all_leaves_the_slow_measurements_out(tmp_path):
    (tmp_path / 'README.md').write_text('x\n')
    (tmp_path / 'src').mkdir()
    args = tool.parse_args(['--measure', 'all', '--root', str(tmp_path)])
    assert 'suite_time' not in args.names and 'main_job' in args.names
    assert tool.parse_args(['--measure', 'suite_time', '--root', str(tmp_path)]).names == [
        'suite_time']
