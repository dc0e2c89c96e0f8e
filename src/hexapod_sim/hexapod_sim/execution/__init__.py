"""Executing gait decisions on an undercarriage, and what came of them.

:mod:`.interlock` (the safety check before anything moves), :mod:`.backends`
(``make_backend('kinematic' | 'pybullet', model)``), :mod:`.outcome` (the measured step),
:mod:`.joint_trajectory` (a step as joint commands), :mod:`.route_follow` (a route walked
segment by segment), :mod:`.stance_keeper` (the stance kept when a backend is rebuilt),
:mod:`.walk` (a small step loop for tools and tests) and :mod:`.step_loop` (the sim node's
step loop).  No rclpy.
"""
