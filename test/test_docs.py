"""The docs as committed: every generated block matches its figure file, nothing is missing."""

from pathlib import Path
import re

from hexapod_sim.docs import blocks, tool

REPO = Path(__file__).resolve().parents[1]


def test_every_generated_block_matches_its_figure_file(capsys):
    code = tool.main(['--check', '--root', str(REPO)])
    assert code == 0, capsys.readouterr().err


def test_the_front_door_quotes_the_main_job_and_the_suite_through_blocks():
    figures = {block.figure for page in blocks.markdown_pages(REPO)
               for block in blocks.find_blocks(page.read_text(), str(page))}
    assert {'docs/figures/main_job.json', 'docs/figures/tests.json'} <= figures
    readme = (REPO / 'README.md').read_text()
    assert len(readme.splitlines()) <= 160, 'the README is the front door: keep it short'


# A measured-looking figure: a number with a unit of measure or a count of steps, turns,
# passes, messages; a share such as 20/20 or 17 of 20; a bare decimal of two places or more
# (a ratio, a margin, a probability).  Inline code, link targets, HTML tags and the name
# "ROS 2" are not prose; a power (10^6) is not a figure of its exponent.
_NUMBER = r'(?<![\w.`/^-])\d[\d,]*(?:\.\d+)?'
_UNIT = (r'(?:mm|cm|m|km|ms|us|s|KB|MB|GB|%|x(?!\s*\d)|deg|degrees?|steps?|turns?|passes'
         r'|messages|times|Hz)')
FIGURE = re.compile(_NUMBER + r'(?:\s*(?:-|to|and)\s*\d[\d,]*(?:\.\d+)?)?\s*' + _UNIT
                    + r'(?!\w)'
                    r'|(?<![\w.`/-])\d+/\d+(?![\w/])'
                    r'|(?<![\w.`/-])\d+ of \d+(?!\w|\.\d)'
                    r'|(?<![\w.`/-])\d*\.\d{2,}(?!\w|\.\d)')


def prose_figures(text: str, where: str) -> list[tuple[int, str]]:
    """Return ``(line, figure)`` of the figures a page quotes outside blocks and code."""
    found = []
    for number, line in blocks.prose_lines(text, where):
        line = re.sub(r'`[^`]*`|\]\([^)]*\)|<[^>]+>|\bROS 2\b', '', line)
        found += [(number, match.group(0)) for match in FIGURE.finditer(line)]
    return found


def test_prose_figures_finds_measurements_and_skips_blocks_code_and_links():
    page = ('The walk took 15.3 s and 27 steps, 20/20 reached, 17 of 20 beat it, ratio 1.034.\n'
            '`--step 0.5 m` and [a 3 mm link](docs/x_2.5mm.md) are not prose.\n'
            'ROS 2 messages, 10^6 steps and a 3 x 3 grid hold no figure.\n'
            '```text\n4.2 ms\n```\n'
            '<!-- generated: docs/figures/a.json -->\n6 steps\n<!-- end -->\n')
    assert [figure for _, figure in prose_figures(page, 'page.md')] == [
        '15.3 s', '27 steps', '20/20', '17 of 20', '1.034', '3 mm']


#: Figures a page may quote in prose because they are definitions, not measurements: a
#: parameter or its default, a threshold, a geometry, a generator's parameters, an issue's
#: target, a worked example of a message.  Per page, the exact figure strings; anything
#: measured goes into a figure file and a generated block instead.
DEFINITIONS: dict[str, set[str]] = {
    # the Python version the setup needs; REP 103/105
    'README.md': {'3.11'},
    'docs/architecture.md': {'103/105'},
    # the benchmark map; issue 20's targets (a new stance 10x faster, a decision in 1 ms)
    'docs/benchmarks.md': {'6 m', '3 m', '0.02 m', '10x', '1 ms'},
    # the 5 s stamp rule; the smallest map resolution accepted
    'docs/graph.md': {'5 s', '0.001'},
    # the default geometry; the largest margin at which 17 actions stay stable (a bound)
    'docs/model.md': {'0.70 m', '0.24 m', '0.30', '0, -0.30 m', '0.30 m', '0.20 m', '0.02 m',
                      '0.03 m', '0.134'},
    # the tolerance the trajectory test checks
    'docs/recording.md': {'2 mm'},
    # lattice, headings, the budget, the turn workspace, max_rotation, the quarter-turn
    # target; the generators' parameters and the goal line of a "no route" message
    'docs/routes.md': {'0.1 m', '90 degrees', '5 s', '0.20 m', '0.04 m', '0.08 m', '1 cm',
                       '20 degrees', '20 degree', '12 steps', '6 m', '3 m', '2 m', '2 to 6 cm',
                       '8 %', '4.8 to 5.3 m', '0.02 m', '5.55 m', '2.75 m'},
    # resolutions audited, the planning margin, the landing-error rule (round up to 0.5 mm,
    # plus 0.5 mm) and its default of 0 mm
    # and issue 17's target of 2,000 PyBullet steps
    'docs/safety.md': {'0.01 to 0.05 m', '0.02 m', '0.5 mm', '0 mm', '2,000 steps'},
    # the detector's and the depth sensor's geometry and noise, the survey's prior and
    # detection probabilities, the disc a report forbids, the sweep spacing, the turn rule
    'docs/sensing.md': {'0.35 m', '0.90 m', '0.50 m', '0.42 m', '0.30 m', '0.04 m', '0.98',
                        '0.01 m', '0.005 m', '0.02-0.04 m', '0.002 m', '0.45 m', '1.0 m',
                        '0.55 m', '0.0064', '0.02 m', '0.06 m', '0.90', '0.999', '0.5 m',
                        '6 steps', '0.08 m', '0.95', '0.15 m'},
    # Alg. 2's target (0.95 of the oracle)
    'docs/sweeps.md': {'0.95'},
    # the 5 s stamp rule and the attacks' stamps
    'docs/threat_model.md': {'5 s', '4 s'},
    # the stamp rule, the stall warnings (2 s, 3 s, 5 s) and stall_timeout (60 s), the joint
    # tolerance, the smallest resolution, issue 20's targets, the messages of worked
    # examples and the by-hand terrain of the walk-through (its cells, start and goal)
    'docs/wire.md': {'5 s', '4 s', '3 s', '2 s', '60 s', '0.02', '0.001', '1.5 x', '100 steps',
                     '1.910', '0.610', '2147483647.000 s', '0.1 m', '0.45', '0.61', '1.55'},
    # the complex generators' parameters, Alg. 3's exploration depth, Alg. 2's target
    'src/hexapod_learner/README.md': {'0.08-0.10 m', '0.40 m', '0.08-0.16 m', '0.24-0.32 m',
                                      '0.02 m', '0.16 m', '11 steps', '0.95'},
}

#: Measured figures still typed by hand, each a debt: pages that other work is rewriting at
#: the time of writing (docs/safety.md; the "Not reached" section of docs/benchmarks.md),
#: and summaries next to their blocks that should come from the block's JSON.  Empty this
#: as those move into generated blocks; a page's new figure fails the test regardless.
NOT_YET_GENERATED: dict[str, set[str]] = {
    # the reproduction (a foot 0.0093 m from a mine's edge, landed feet 0.7 to 1 mm
    # inside the margin) and the tolerance's worst slip and rule, as the landing_error block
    # measures them
    'docs/safety.md': {'0.0093 m', '0.7 to 1 mm', '9.18 mm', '10 mm'},
}


def test_no_page_quotes_a_measured_figure_outside_a_generated_block():
    typed = []
    for page in blocks.markdown_pages(REPO):
        where = str(page.relative_to(REPO))
        allowed = DEFINITIONS.get(where, set()) | NOT_YET_GENERATED.get(where, set())
        typed += [f'{where}:{line}: {figure!r}'
                  for line, figure in prose_figures(page.read_text(), where)
                  if figure not in allowed]
    assert not typed, ('figures typed by hand outside generated blocks (put them in a figure '
                       'file and a block, or, if a definition, in DEFINITIONS):\n'
                       + '\n'.join(typed))


def test_every_allowed_figure_is_still_quoted():
    quoted = {str(page.relative_to(REPO)): {figure for _, figure in prose_figures(
        page.read_text(), str(page.relative_to(REPO)))} for page in blocks.markdown_pages(REPO)}
    allowed = {where: DEFINITIONS.get(where, set()) | NOT_YET_GENERATED.get(where, set())
               for where in {*DEFINITIONS, *NOT_YET_GENERATED}}
    stale = [f'{where}: {figure!r}' for where, figures in allowed.items()
             for figure in sorted(figures - quoted.get(where, set()))]
    assert not stale, 'DEFINITIONS entries no page quotes any more:\n' + '\n'.join(stale)
