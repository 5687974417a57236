"""How the arm's and the platform's motions are timed: minimum-jerk profiles sampled into
waypoints (the arm's pulls, `arm.py`) and into the platform's drives (`drive.py`)."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class Waypoint:
    t: float  # seconds from the start of the plan
    q: np.ndarray  # 7 joint targets
    phase: str  # approach, contact, pull, carry, release, home
    base: np.ndarray | None = None  # where the platform is (None: where it was)


def min_jerk(s: float) -> float:
    """The minimum-jerk profile: 0 at s = 0, 1 at s = 1, at rest at both ends."""
    return s**3 * (10 - 15 * s + 6 * s * s)


def line_time(a: np.ndarray, b: np.ndarray) -> float:
    """Duration of a free Cartesian move of the cup (about 0.25 m/s, at least half a second)."""
    return max(0.5, float(np.linalg.norm(b - a)) / 0.25)


def platform_move(wps: list[Waypoint], t0: float, q: np.ndarray, start: np.ndarray,
                  end: np.ndarray, duration: float, phase: str) -> float:  # fmt: skip
    """The platform moves from start to end (minimum jerk), the arm holding its pose."""
    n = max(2, math.ceil(duration / 0.05))
    for k in range(1, n + 1):
        base = start + min_jerk(k / n) * (end - start)
        wps.append(Waypoint(t0 + duration * k / n, q, phase, base))
    return t0 + duration


def free_move(wps: list[Waypoint], t0: float, q0: np.ndarray, q1: np.ndarray, speed: float,
              phase: str) -> float:  # fmt: skip
    """A smooth joint-space move (minimum jerk) at a mean `speed` rad/s, sampled every 50 ms."""
    duration = max(0.5, float(np.max(np.abs(q1 - q0))) / speed)
    n = max(2, math.ceil(duration / 0.05))
    for k in range(1, n + 1):
        s = min_jerk(k / n)
        wps.append(Waypoint(t0 + duration * k / n, q0 + s * (q1 - q0), phase))
    return t0 + duration


def timed_line(
    wps: list[Waypoint], t0: float, qs: list[np.ndarray], duration: float, phase: str
) -> float:
    """Follow IK points of a straight line, timed with a minimum-jerk profile along it."""
    n = len(qs) - 1
    samples = max(2, math.ceil(duration / 0.02))
    for k in range(1, samples + 1):
        s = min_jerk(k / samples) * n
        i = min(int(s), n - 1)
        q = qs[i] + (s - i) * (qs[i + 1] - qs[i])
        wps.append(Waypoint(t0 + duration * k / samples, q, phase))
    return t0 + duration
