"""Bringing the whole graph up and telling what it did.

:mod:`.launcher` (``hexapod_launch``: start the nodes, walk, report, shut down),
:mod:`.processes` (its child processes), :mod:`.walk_log` (the walk's step log),
:mod:`.record` (a short PyBullet walk as pictures) and :mod:`.urdf_tool` (``hexapod_urdf``).
"""
