"""PyBullet-backed (or kinematic) simulated undercarriage of the hexapod.

The ROS-free core: :mod:`.urdf` (the robot from the shared geometry), :mod:`.kinematics`
(leg IK/FK), :mod:`.world` and :mod:`.robot` (PyBullet, one client per object),
:mod:`.interlock` (the safety check before anything moves), :mod:`.backends`
(``make_backend('kinematic' | 'pybullet', model)``), :mod:`.outcome`, :mod:`.walk`,
:mod:`.camera` and :mod:`.record` (pictures), :mod:`.bench` and :mod:`.config`; the sim
node's step loop :mod:`.step_loop` and its parameters :mod:`.node_params`.  The node
(:mod:`.sim_node`) only wires them to the ROS graph.
"""
