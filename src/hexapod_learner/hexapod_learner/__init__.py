"""Gait decisions for the hexapod: heuristic, T-map, Q-learning, composed controller, oracle.

ROS-free core (no rclpy anywhere in it), one module per decision method:

* :mod:`.policy`: the :class:`~.policy.Policy` interface and :class:`~.policy.Decision`;
* :mod:`.heuristic`, :mod:`.tmap` (Alg. 1), :mod:`.qlearning` (Alg. 2),
  :mod:`.stochastic` (Alg. 3), :mod:`.composed`, :mod:`.oracle`, :mod:`.baselines`;
* :mod:`.factory`: :func:`~.factory.make_policy` by name, table save and load;
* :mod:`.tables`: sparse tables and their versioned, atomic file format;
* :mod:`.config`: the whole configuration and the ROS parameter file;
* :mod:`.episode`: walks with per-step records; :mod:`.env`: the Gymnasium environment
  ``HexapodTerrain-v0`` (registered when :mod:`.env` is imported);
* tools: :mod:`.train`, :mod:`.evaluate`, :mod:`.bench`.
"""
