"""Walking model of the hexapod: geometry, footholds, static stability, stable action set, step transition and the (p, r) leg state; the planner node."""
