"""Fixtures shared by the workspace-level tests; the helpers live in ``test/rosenv.py``."""

from pathlib import Path
import sys

sys.path.insert(0, str(Path(__file__).resolve().parent))

from rosenv import ros_domain, ros_probe  # noqa: E402, F401, I100
