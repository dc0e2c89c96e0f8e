"""Measured figures of the sim and the graph, each a console script.

:mod:`.bench` (``hexapod_sim_bench``: the backends' speed and model-versus-physics error),
:mod:`.graph_bench` (``hexapod_graph_bench``: the node graph's decision round trip) and
:mod:`.turn_bench` (``hexapod_turn_bench``: turning in place).
"""
