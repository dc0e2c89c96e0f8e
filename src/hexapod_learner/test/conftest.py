"""Make the learner's test helpers importable under pytest's importlib mode."""

import os
import sys

sys.path.insert(0, os.path.dirname(__file__))
