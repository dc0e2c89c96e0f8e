"""The robot and its world: what a step is physically, in plain numpy and PyBullet.

:mod:`.urdf` (the robot from the shared geometry), :mod:`.kinematics` (leg IK/FK),
:mod:`.trajectory` (the body shift and swing-foot paths of one step), :mod:`.bullet`,
:mod:`.world` and :mod:`.robot` (PyBullet, one client per object), :mod:`.frames` (the TF
tree from the URDF and the joint angles) and :mod:`.camera` (pictures).  No rclpy.
"""
