"""The generator registry: families by spec name, their parameters and summaries."""

from __future__ import annotations

import functools
import inspect
from typing import Any, Callable

from ..grid import Terrain


Generator = Callable[..., Terrain]
#: Generator functions by spec name.
GENERATORS: dict[str, Generator] = {}


def register(name: str) -> Callable[[Generator], Generator]:
    """Register a generator under its spec name; its terrain is named by its non-default spec."""
    def decorate(function: Generator) -> Generator:
        signature = inspect.signature(function)

        @functools.wraps(function)
        def generator(**kwargs: Any) -> Terrain:
            bound = signature.bind(**kwargs)
            bound.apply_defaults()
            terrain = function(**bound.arguments)
            changed = [f'{key}={value}' for key, value in bound.arguments.items()
                       if key == 'seed' or value != signature.parameters[key].default]
            terrain.name = f'{name}:{",".join(changed)}'
            terrain.metadata = {'generator': name, 'params': dict(bound.arguments),
                                **terrain.metadata}
            return terrain

        GENERATORS[name] = generator
        return generator
    return decorate


def generator_parameters(name: str) -> dict[str, Any]:
    """Return the parameters of a generator and their defaults."""
    return {key: p.default for key, p in inspect.signature(GENERATORS[name]).parameters.items()}


def describe_generators() -> list[tuple[str, str, dict[str, Any]]]:
    """Return ``(name, summary, parameters)`` of every generator, for ``--list``."""
    return [(name, (inspect.getdoc(function) or '').splitlines()[0],
             generator_parameters(name)) for name, function in GENERATORS.items()]
