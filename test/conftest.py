"""Fixtures shared by the workspace-level tests; the helpers live in ``test/rosenv.py``."""

from pathlib import Path
import sys

import pytest

sys.path.insert(0, str(Path(__file__).resolve().parent))

from rosenv import ros_domain, ros_probe  # noqa: E402, F401, I100


@pytest.fixture
def walk(ros_domain):  # noqa: F811 (the fixture imported above, by name)
    """Yield a running four-node graph whose walk stops after four steps (test/walk_graph.py)."""
    from walk_graph import running_walk

    with running_walk(ros_domain) as graph:
        yield graph
