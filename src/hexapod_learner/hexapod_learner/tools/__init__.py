"""The learner's command-line tools, each a console script.  No rclpy.

:mod:`.train` (``hexapod_train``: learning curves over passes of the K-step cycle),
:mod:`.evaluate` (``hexapod_evaluate``: policies over terrains, against the oracle),
:mod:`.suite` (``hexapod_eval_suite``: train on seeds A, evaluate on held-out seeds B),
:mod:`.bench` (``hexapod_bench``: decision latency and training throughput),
:mod:`.safety_audit` (``hexapod_safety_audit``: every step of many walks re-checked) and
:mod:`.progress` (their progress bar).
"""
