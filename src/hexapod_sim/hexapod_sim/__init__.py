"""PyBullet-backed (or kinematic) simulated undercarriage of the hexapod, the sim node, and the launcher of the whole graph."""
