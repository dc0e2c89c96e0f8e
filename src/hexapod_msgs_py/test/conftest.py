"""Fixtures of the hexapod_msgs_py tests: the shared ROS helpers of ``<repo>/test/rosenv.py``."""

from pathlib import Path
import sys

_SHARED = Path(__file__).resolve().parents[3] / 'test'
if str(_SHARED) not in sys.path:
    sys.path.insert(0, str(_SHARED))

from rosenv import ros_domain, ros_probe  # noqa: E402, F401, I100
