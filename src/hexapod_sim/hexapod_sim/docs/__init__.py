"""The docs' generated figures: blocks in markdown rewritten from tool-written JSON files.

:mod:`.figures` (the JSON contract: ``measured`` and ``renderer``, written atomically),
:mod:`.blocks` (finding and rewriting ``<!-- generated: ... -->`` blocks),
:mod:`.render` (a figure file to markdown: its renderer or the generic one),
:mod:`.renderers` (the renderers of the figures this package measures),
:mod:`.measure` (the cheap measurements ``make docs`` reruns) and
:mod:`.tool` (``hexapod_docs``).
"""
