"""``hexapod_docs``: rewrite the docs' generated blocks from their figure files, or check them.

``hexapod_docs`` re-renders every block of README.md, docs/**/*.md and src/*/README.md from
its JSON; ``--measure main_job,tests`` (``make docs``) first reruns those cheap
measurements; ``--check`` writes nothing and exits 1 when a block differs from its JSON or a
figure file, picture or docs page a page references is missing.
"""

from __future__ import annotations

import argparse
from pathlib import Path
import shlex
import sys

from hexapod_terrain.files import atomic_write
from .blocks import (BlockError, figure_path, find_blocks, markdown_pages, referenced_files,
                     replace_bodies)
from .figures import FigureError, load_figures
from .measure import MEASUREMENTS, SLOW
from .render import render_block_body


def _log(line: str) -> None:
    """Print one progress or error line on stderr."""
    print(line, file=sys.stderr, flush=True)


def page_problems(page: Path, root: Path, *, write: bool) -> tuple[list[str], bool]:
    """Re-render one page's blocks; return its problems and whether it changed (or would)."""
    where = str(page.relative_to(root))
    text = page.read_text()
    try:
        blocks = find_blocks(text, where)
    except BlockError as error:
        return [str(error)], False
    problems: list[str] = []
    bodies: dict[int, str] = {}
    for index, block in enumerate(blocks):
        path = figure_path(block.figure, page, root)
        try:
            body = render_block_body(load_figures(path), block.figure, block.view)
        except FigureError as error:
            problems.append(f'{where}:{block.first}: {error}')
            continue
        if body != block.body:
            bodies[index] = body
            if not write:
                problems.append(f'{where}:{block.first}: block differs from {block.figure} '
                                f'(run hexapod_docs to rewrite it)')
    for target, path in referenced_files(text, page):
        if not path.exists():
            problems.append(f'{where}: references {target}, which is missing')
    if write and bodies:
        new = replace_bodies(text, bodies, blocks)
        atomic_write(page, lambda stream: stream.write(new.encode()))
    return problems, bool(bodies)


def parse_args(argv: list[str] | None) -> argparse.Namespace:
    """Parse and validate the command line."""
    parser = argparse.ArgumentParser(prog='hexapod_docs', description=__doc__.splitlines()[0])
    parser.add_argument('--check', action='store_true',
                        help='write nothing; exit 1 if a block or a referenced file is off')
    parser.add_argument('--measure', default='', metavar='NAMES',
                        help=f'rerun these measurements first: comma-separated of '
                             f'{", ".join(MEASUREMENTS)}, or all (all but '
                             f'{", ".join(SLOW)}, which take minutes)')
    parser.add_argument('--root', default='.', help='the repository (default: .)')
    args = parser.parse_args(argv)
    names = [name for name in MEASUREMENTS if name not in SLOW] if args.measure == 'all' else \
        [name for name in args.measure.split(',') if name]
    unknown = [name for name in names if name not in MEASUREMENTS]
    if unknown:
        parser.error(f'--measure: unknown measurement {unknown[0]!r} '
                     f'(choose from {", ".join(MEASUREMENTS)} or all)')
    if args.check and names:
        parser.error('--check measures nothing: drop --measure')
    args.root = Path(args.root).resolve()
    if not (args.root / 'README.md').is_file() or not (args.root / 'src').is_dir():
        parser.error(f'--root: {args.root} is not the repository (no README.md and src/)')
    args.names = names
    return args


def main(argv: list[str] | None = None) -> int:
    """Run the tool; return 0 when every block is current and every reference exists."""
    args = parse_args(argv)
    command = shlex.join(['hexapod_docs', *(sys.argv[1:] if argv is None else argv)])
    for name in args.names:
        try:
            _log(f'hexapod_docs: wrote {MEASUREMENTS[name](args.root, command, _log)}')
        except (RuntimeError, OSError, ValueError) as error:
            _log(f'hexapod_docs: {name}: {error}')
            return 1
    problems: list[str] = []
    changed: list[str] = []
    for page in markdown_pages(args.root):
        found, differs = page_problems(page, args.root, write=not args.check)
        problems += found
        if differs and not args.check:
            changed.append(str(page.relative_to(args.root)))
    for problem in problems:
        _log(f'hexapod_docs: {problem}')
    if not args.check:
        _log(f'hexapod_docs: rewrote {", ".join(changed) if changed else "nothing"}')
    return 1 if problems else 0


if __name__ == '__main__':
    sys.exit(main())
