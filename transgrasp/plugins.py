"""Anyone's method, by import path: `package.module:factory` or `path/to/file.py:factory`.

The factory is called with no arguments and returns the method (a `perception.Detector`,
`DepthCompleter`, …); a class is a factory. Experiments keep the path in their settings, so
workers (other processes, Ray) load the same method again.
"""

from __future__ import annotations

import importlib
import importlib.util
import sys
from collections.abc import Iterator
from contextlib import contextmanager
from functools import cache
from pathlib import Path

from perception.methods import MethodError
from transgrasp_env.errors import TransGraspError


class PluginError(TransGraspError, ValueError):
    """A method path that does not load, or a factory that fails."""


def is_plugin(spec: str) -> bool:
    """Whether `spec` names a method by import path (it holds a ':')."""
    return ":" in spec


@cache
def load_method(spec: str):
    """The method `spec` names (see the module's docstring), made once per process."""
    factory = load_factory(spec)
    try:
        return factory()
    except Exception as error:
        raise PluginError(f"{spec!r}: the factory failed: {type(error).__name__}: "
                          f"{error}") from error


@cache
def load_factory(spec: str):
    """The factory `spec` names, not called (a grasp policy's is called per episode with the
    task: `factory(target=..., arm=..., base_motion=...)`)."""
    where, _, name = spec.rpartition(":")
    if not where or not name:
        raise PluginError(f"a method path is MODULE:FACTORY or FILE.py:FACTORY, got {spec!r}")
    try:
        if where.endswith(".py"):
            path = Path(where).resolve()
            if not path.is_file():
                raise PluginError(f"{spec!r}: no file {path}")
            module_name = f"transgrasp_plugin_{abs(hash(str(path)))}"
            loader = importlib.util.spec_from_file_location(module_name, path)
            module = importlib.util.module_from_spec(loader)
            sys.modules[module_name] = module
            loader.loader.exec_module(module)
        else:
            module = importlib.import_module(where)
    except PluginError:
        raise
    except Exception as error:
        raise PluginError(f"{spec!r} does not import: {type(error).__name__}: {error}") from error
    factory = getattr(module, name, None)
    if not callable(factory):
        raise PluginError(f"{spec!r}: {where} has no callable {name!r}")
    return factory


@contextmanager
def in_scene(where: str) -> Iterator[None]:
    """A method's malformed result raised inside, named with `where` (e.g. "scene 5001"):
    the run stops, and the scenes logged before it stay."""
    try:
        yield
    except MethodError as error:
        raise MethodError(f"{where}: {error}") from error
