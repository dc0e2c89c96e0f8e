"""Generated blocks in markdown: find them, rewrite their bodies, and list what docs reference.

A block is a line ``<!-- generated: docs/figures/NAME.json -->``, the body, and a line
``<!-- end -->``; markers count only on a line of their own outside fenced code, so a page
can show the syntax.  ``<!-- generated: docs/figures/NAME.json view=FUNCTION -->`` renders
the file with another function of its renderer's module (a shorter view of the same figures,
say for the README).  The figure path is relative to the repository's root (or, failing
that, to the page).
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
import re

START = re.compile(r'^<!-- generated: (\S+)(?: view=(\w+))? -->$')
END = '<!-- end -->'
#: Images, and links to files in a docs folder: what a page needs to exist.
IMAGE = re.compile(r'!\[[^\]]*\]\(([^)\s]+)')
LINK = re.compile(r'\]\(([^)\s#]+)(?:#[^)]*)?\)')
DOC_FOLDERS = ('docs', 'doc')


class BlockError(ValueError):
    """A page whose markers do not pair up."""


@dataclass(frozen=True)
class Block:
    """One generated block of a page: its figure file and its body's line range."""

    figure: str
    first: int
    last: int
    body: str
    #: Another function of the figure file's renderer module to render it with, or ''.
    view: str = ''


def markdown_pages(root: Path) -> list[Path]:
    """Return the pages the tool keeps: README.md, docs/**/*.md and src/*/README.md."""
    pages = [root / 'README.md', *sorted((root / 'docs').rglob('*.md')),
             *sorted(root.glob('src/*/README.md'))]
    return [page for page in pages if page.is_file()]


def _outside_code(lines: list[str]) -> list[bool]:
    """Return, per line, whether it lies outside fenced code."""
    outside, fenced = [], False
    for line in lines:
        if line.lstrip().startswith(('```', '~~~')):
            fenced = not fenced
            outside.append(False)
        else:
            outside.append(not fenced)
    return outside


def find_blocks(text: str, where: str) -> list[Block]:
    """Return the page's blocks; raise :class:`BlockError` where markers do not pair up."""
    lines = text.splitlines(keepends=True)
    blocks: list[Block] = []
    open_at: int | None = None
    figure = view = ''
    for number, (line, outside) in enumerate(zip(lines, _outside_code(lines))):
        if not outside:
            continue
        stripped = line.strip()
        start = START.match(stripped)
        if start:
            if open_at is not None:
                raise BlockError(f'{where}:{open_at + 1}: block for {figure} has no {END} '
                                 f'before the next block')
            open_at, figure, view = number, start.group(1), start.group(2) or ''
        elif stripped == END:
            if open_at is None:
                raise BlockError(f'{where}:{number + 1}: {END} without a generated block')
            blocks.append(Block(figure, open_at + 1, number,
                                ''.join(lines[open_at + 1:number]), view))
            open_at = None
    if open_at is not None:
        raise BlockError(f'{where}:{open_at + 1}: block for {figure} has no {END}')
    return blocks


def prose_lines(text: str, where: str) -> list[tuple[int, str]]:
    """Return ``(line number, line)`` of the prose: outside fenced code and generated blocks."""
    lines = text.splitlines()
    inside = set()
    for block in find_blocks(text, where):
        inside.update(range(block.first - 1, block.last + 1))  # the markers as well
    return [(number + 1, line) for number, (line, outside)
            in enumerate(zip(lines, _outside_code(lines))) if outside and number not in inside]


def replace_bodies(text: str, bodies: dict[int, str], blocks: list[Block]) -> str:
    """Return ``text`` with the body of each block (by index into ``blocks``) replaced."""
    lines = text.splitlines(keepends=True)
    for index in sorted(bodies, reverse=True):
        block = blocks[index]
        body = bodies[index]
        lines[block.first:block.last] = [body if body.endswith('\n') else body + '\n']
    return ''.join(lines)


def figure_path(figure: str, page: Path, root: Path) -> Path:
    """Return where a block's figure file lives: from the root, else from the page."""
    from_root = root / figure
    return from_root if from_root.exists() or not (page.parent / figure).exists() \
        else page.parent / figure


def referenced_files(text: str, page: Path) -> list[tuple[str, Path]]:
    """Return ``(target, path)`` of the images and docs-folder files a page links to."""
    lines = text.splitlines()
    prose = '\n'.join(line for line, outside in zip(lines, _outside_code(lines)) if outside)
    prose = re.sub(r'`[^`\n]*`', '', prose)  # inline code shows paths, it does not link
    found: dict[str, Path] = {}
    images = set(IMAGE.findall(prose))
    for target in sorted(images) + LINK.findall(prose):
        if re.match(r'^[a-z][a-z0-9+.-]*:', target) or target.startswith('/'):
            continue  # a URL or an absolute path is not part of the repository
        if target in images or any(part in DOC_FOLDERS for part in Path(target).parts):
            found.setdefault(target, (page.parent / target).resolve())
    return sorted(found.items())
