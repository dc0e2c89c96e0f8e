"""The gait decision methods, one module each.  No rclpy.

:mod:`.heuristic` (the exact one-step heuristic), :mod:`.tmap` (the T-map, Alg. 1),
:mod:`.qlearning` (Q-learning, Alg. 2), :mod:`.stochastic` (Q-learning with stochastic
multi-exploration, Alg. 3), :mod:`.composed` (T-map on basic ground, Q-learning on complex),
:mod:`.baselines` (the cyclic tripod, uniform random) and :mod:`.oracle` (the exact K-step
search: a policy, and the scorer the tools measure the others against).  Each implements
:class:`hexapod_learner.policy.Policy`; :func:`hexapod_learner.factory.make_policy` builds
any of them by name.
"""
