"""The docstring examples of the contract run as written."""

import doctest
import importlib

import pytest

MODULES = [
    'hexapod_msgs_py.legs', 'hexapod_msgs_py.names', 'hexapod_msgs_py.validation',
    'hexapod_msgs_py.conversions.stamps', 'hexapod_msgs_py.conversions.diagnostics',
    'hexapod_msgs_py.conversions.geometry', 'hexapod_msgs_py.conversions.grids',
    'hexapod_msgs_py.conversions.markers', 'hexapod_msgs_py.conversions.sensing',
    'hexapod_msgs_py.echo',
]


@pytest.mark.parametrize('name', MODULES)
def test_docstring_examples(name: str) -> None:
    module = importlib.import_module(name)
    result = doctest.testmod(module, optionflags=doctest.ELLIPSIS)
    assert result.failed == 0
    assert result.attempted > 0 or name == 'hexapod_msgs_py.legs'
