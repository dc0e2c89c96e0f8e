"""PyBullet-backed (or kinematic) simulated undercarriage of the hexapod.

Sub-packages by concept: :mod:`.physics` (URDF, leg kinematics, step trajectories, the
PyBullet world and robot, TF frames, camera), :mod:`.execution` (the safety interlock, the
backends, the measured outcome, routes and the sim node's step loop), :mod:`.bringup` (the
launcher of the whole graph, its processes and step log, pictures of a walk, the URDF tool),
:mod:`.benchmarks` and :mod:`.recording` (the MCAP recorder and its renderer).  At the top:
the sim node (:mod:`.sim_node`), which only wires the step loop to the ROS graph, its
parameters (:mod:`.node_params`) and the undercarriage settings (:mod:`.config`).
"""
