"""MjData across processes, exactly: mujoco 4.0's own pickling of `MjData` drops the
sleeping-island counters, and the next `mj_step` of the copy fails ("found sleeping tree").
These keep every fixed-size array, the time and those counters, and make a fresh `MjData`
of them that steps as the original does."""

from __future__ import annotations

import mujoco
import numpy as np

SLEEP_COUNTERS = ("time", "nbody_awake", "ntree_awake", "nparent_awake", "nv_awake")


def data_state(data: mujoco.MjData) -> dict:
    """Every array of `data` (a copy) and the scalars in `SLEEP_COUNTERS`, picklable."""
    state = {name: getattr(data, name) for name in SLEEP_COUNTERS}
    for name in dir(data):
        if not name.startswith("_"):
            value = getattr(data, name, None)
            if isinstance(value, np.ndarray):
                state[name] = value.copy()
    return state


def data_from_state(model: mujoco.MjModel, state: dict) -> mujoco.MjData:
    """A new MjData of `model` holding `state`; the arrays sized by this step's contacts and
    constraints (empty in a fresh MjData) are left to be recomputed by the next step."""
    data = mujoco.MjData(model)
    for name, value in state.items():
        if name in SLEEP_COUNTERS:
            setattr(data, name, value)
            continue
        target = getattr(data, name)
        if target.shape == value.shape:
            target[...] = value
    return data
