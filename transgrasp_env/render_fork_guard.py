"""An EGL context does not survive a fork: a process forked after its parent rendered hangs
in its first render (`gym.make_vec(..., vectorization_mode="async")` forks by default on
Linux). Every renderer here is made through `check_can_render`, which raises a clear
`RenderingError` in such a child instead."""

from __future__ import annotations

import os

from transgrasp_env.errors import RenderingError

_rendered_here = False  # whether this process has made a GL context
_forked_after_rendering = False  # whether this process is a fork of one that had


def _after_fork_in_child() -> None:
    global _forked_after_rendering, _rendered_here
    _forked_after_rendering = _forked_after_rendering or _rendered_here
    _rendered_here = False


os.register_at_fork(after_in_child=_after_fork_in_child)


def check_can_render() -> None:
    """Call before making a GL context: raises RenderingError in a process forked after its
    parent made one with EGL; else notes that this process renders."""
    global _rendered_here
    if _forked_after_rendering and os.environ.get("MUJOCO_GL", "egl") == "egl":
        raise RenderingError(
            "this process was forked after its parent rendered with EGL, and an EGL context "
            "cannot cross a fork (it would hang): start workers with the 'spawn' method, e.g. "
            "gym.make_vec(..., vectorization_mode='async', vector_kwargs={'context': 'spawn'}) "
            "or multiprocessing.get_context('spawn')")
    _rendered_here = True
