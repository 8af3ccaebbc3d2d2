"""The exceptions TransGrasp raises, all from one base so callers can catch them together."""

from __future__ import annotations


class TransGraspError(Exception):
    """Base of every error raised by TransGrasp."""


class SceneError(TransGraspError, ValueError):
    """A scene that cannot be built as asked (bad parameter, objects that do not fit)."""


class PlacementError(SceneError):
    """A seed whose objects could not all be placed apart and in view (another seed may)."""


class RenderingError(TransGraspError, RuntimeError):
    """No usable OpenGL context for offscreen rendering (e.g. no display and no EGL)."""
