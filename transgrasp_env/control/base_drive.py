"""Driving the PR2's holonomic base along a path of (x, y, yaw) waypoints, within its limits.

The base's three joints are position servos; the drive feeds them a time-parametrised
path: each segment a trapezoidal profile (accelerate, cruise, brake to a stop at the
waypoint) in the segment's own straight line and turn, at most `MAX_SPEED`, `MAX_TURN_RATE`
and the accelerations below. The PR2's own base controller (`pr2_mechanism_controllers`,
`Pr2BaseController`) allows 1.0 m/s, 2.0 rad/s, 2.0 m/s² and 2.0 rad/s²; a navigation stack
near furniture drives slower, as this does. Odometry-free: the simulated base pose is exact.
"""

from __future__ import annotations

import math

import numpy as np

MAX_SPEED = 0.5  # m/s (the PR2 base controller's limit: 1.0)
MAX_ACCELERATION = 1.0  # m/s² (2.0)
MAX_TURN_RATE = 1.0  # rad/s (2.0)
MAX_TURN_ACCELERATION = 1.0  # rad/s² (2.0)


def _profile_time(distance: float, speed: float, acceleration: float) -> float:
    """Duration of a rest-to-rest trapezoidal (or triangular) move over `distance`."""
    if distance <= 0.0:
        return 0.0
    ramp = speed / acceleration
    if distance >= speed * ramp:  # reaches cruising speed
        return distance / speed + ramp
    return 2.0 * math.sqrt(distance / acceleration)


def _profile_share(t: float, duration: float) -> float:
    """Share of a segment covered at time `t` of `duration`, for a profile with equal
    acceleration and braking ramps of a quarter of the duration each (or half, triangular:
    the shape is the same once scaled; the limits are met through `duration`)."""
    if duration <= 0.0 or t >= duration:
        return 1.0
    u = t / duration
    ramp = 0.25
    peak = 1.0 / (1.0 - ramp)  # speed (in shares per duration) that covers 1 in the profile
    if u < ramp:
        return 0.5 * peak * u * u / ramp
    if u <= 1.0 - ramp:
        return 0.5 * peak * ramp + peak * (u - ramp)
    v = 1.0 - u
    return 1.0 - 0.5 * peak * v * v / ramp


def segment_duration(a: tuple[float, float, float], b: tuple[float, float, float]) -> float:
    """Time to drive from waypoint `a` to `b` within every limit, stopping at `b`.

    The profile used (`_profile_share`) peaks at 4/3 of the mean speed with ramps of a
    quarter of the time each; the duration is chosen so that its peak speeds and
    accelerations stay within the limits for both the translation and the turn."""
    distance = math.hypot(b[0] - a[0], b[1] - a[1])
    turn = abs(b[2] - a[2])
    need = 0.0
    for amount, speed, acceleration in ((distance, MAX_SPEED, MAX_ACCELERATION),
                                        (turn, MAX_TURN_RATE, MAX_TURN_ACCELERATION)):
        if amount > 0.0:
            # peak speed (4/3)·amount/T ≤ speed; acceleration (16/3)·amount/T² ≤ acceleration
            need = max(need, 4.0 * amount / (3.0 * speed),
                       math.sqrt(16.0 * amount / (3.0 * acceleration)))
    return need


def continuing(path: list[tuple[float, float, float]], yaw_now: float
               ) -> list[tuple[float, float, float]]:
    """`path` with its yaws shifted by whole turns so that it starts at the yaw joint's
    value `yaw_now`: a heading of π and of −π is one heading, but as servo commands they
    are a turn apart, and the base would spin round to go from one to the other."""
    turns = round((yaw_now - path[0][2]) / (2 * math.pi))
    return [(x, y, yaw + 2 * math.pi * turns) for x, y, yaw in path]


class BaseDrive:
    """The base's commanded pose over time along a path of world (x, y, yaw) waypoints."""

    def __init__(self, path: list[tuple[float, float, float]]) -> None:
        if len(path) < 1:
            raise ValueError("a drive needs at least one waypoint")
        self.path = [tuple(float(v) for v in p) for p in path]
        self.durations = [segment_duration(a, b) for a, b in zip(self.path, self.path[1:])]
        self.duration = float(sum(self.durations))

    def at(self, t: float) -> np.ndarray:
        """(x, y, yaw) commanded at time `t` s after the start."""
        for (a, b), duration in zip(zip(self.path, self.path[1:]), self.durations):
            if t < duration:
                share = _profile_share(t, duration)
                return np.array(a) + share * (np.array(b) - np.array(a))
            t -= duration
        return np.array(self.path[-1])
