"""Gait decisions for the hexapod: heuristic, T-map, Q-learning, composed controller, oracle.

ROS-free core (no rclpy anywhere in it), sub-packages by concept:

* :mod:`.policies`: one module per decision method, :mod:`~.policies.heuristic`,
  :mod:`~.policies.tmap` (Alg. 1), :mod:`~.policies.qlearning` (Alg. 2),
  :mod:`~.policies.stochastic` (Alg. 3), :mod:`~.policies.composed`,
  :mod:`~.policies.oracle`, :mod:`~.policies.baselines`;
* :mod:`.tools`: the command-line tools, :mod:`~.tools.train`, :mod:`~.tools.evaluate`,
  :mod:`~.tools.suite`, :mod:`~.tools.bench`, :mod:`~.tools.safety_audit`.

At the top, what the methods, the tools and the node share:

* :mod:`.policy`: the :class:`~.policy.Policy` interface and :class:`~.policy.Decision`;
* :mod:`.factory`: :func:`~.factory.make_policy` by name, table save and load;
* :mod:`.tables`: sparse tables and their versioned, atomic file format;
* :mod:`.config`: the whole configuration and the ROS parameter file;
* :mod:`.formulation`: the decision formulations (the source's, richer keys and moves);
* :mod:`.episode`: walks with per-step records; :mod:`.route_episode`: walks along a route;
  :mod:`.env`: the Gymnasium environment ``HexapodTerrain-v0`` (registered when
  :mod:`.env` is imported);
* :mod:`.learner_core`: the node's logic without ROS (parameters, model, services' answers),
  over :mod:`.decision_loop` (its step loop) and :mod:`.table_store` (its table file); the
  node itself (:mod:`.learner_node`, the only module that imports rclpy) and its parameters
  (:mod:`.node_params`).
"""
