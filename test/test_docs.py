"""The docs as committed: every generated block matches its figure file, nothing is missing."""

from pathlib import Path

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
