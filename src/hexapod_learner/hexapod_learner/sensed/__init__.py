"""Walking on the map as sensed: the robot scans, fuses, replans and decides on what it knows.

:mod:`.planted` keeps the feet that stand on the ground representable in a rebuilt model,
:mod:`.walk` is the episode loop, :mod:`.metrics` measures a walk against the truth, and
:mod:`.options` gives the tools their ``--map sensed|known`` and detector arguments.
"""
