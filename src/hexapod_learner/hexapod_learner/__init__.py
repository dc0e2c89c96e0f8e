"""Gait decisions for the hexapod: exact heuristic, T-map production system, Q-learning, composed controller, oracle, training and evaluation tools, and the learner node."""
