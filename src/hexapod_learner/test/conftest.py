"""Make the learner's test helpers importable under pytest's importlib mode; shared fixtures."""

import os
import sys

import pytest

sys.path.insert(0, os.path.dirname(__file__))

from tool_env import pure_model  # noqa: E402 (needs the path above)


@pytest.fixture
def pure(monkeypatch):
    """Run the test's in-process tool runs as their subprocesses ran: pure model, no Ray."""
    monkeypatch.delenv('RAY_ADDRESS', raising=False)
    with pure_model():
        yield
