"""The platform drives between pulls, instead of jumping: out to a lane in front of the pile,
along it, and in, at the speed of a warehouse mobile manipulator, the arm moving to its next
pose on the way. Every sample of the path is checked for the arm's clearance from the pile.

The platform runs on its actuated slide joints: the path is its servos' target, sample by
sample, while the world steps, so the pile is simulated (and logged) all through the drive.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .arm import ARM_CLEARANCE_M, STOW_Q
from .mjcf import arm_park_position
from .timing import min_jerk
from .world import World

DRIVE_SPEED_MPS = 0.5  # travel speed; mobile manipulators in warehouses drive 0.5-1.5 m/s
LIFT_SPEED_MPS = 0.15  # the platform's lift
MIN_LEG_S = 0.3
ARRIVED_M = 2e-4  # the platform is there when its servos' lag is below this
ARRIVE_MAX_S = 0.5


@dataclass(frozen=True)
class Drive:
    """One drive: how far, how long, and the closest the arm came to a block on the way."""

    distance_m: float
    seconds: float
    clearance_m: float


def drive(world: World, to: np.ndarray, q_to: np.ndarray) -> Drive:
    """Drive the platform from where it is to `to`, the arm going to `q_to` meanwhile."""
    arm = world.arm
    start = arm.base(world.data)
    lane = min(start[1], to[1], arm_park_position(world.scene, world.params)[1])
    legs = [np.array([start[0], lane, start[2]]), np.array([to[0], lane, to[2]]), to.copy()]
    q0 = world.data.qpos[arm.qadr].copy()
    boxes = _boxes(world)
    closest, moved, seconds, here = math.inf, 0.0, 0.0, start
    for k, end in enumerate(legs):
        span = float(np.linalg.norm(end - here))
        duration = max(MIN_LEG_S, _leg_time(here, end))
        steps = max(1, round(duration / world.model.opt.timestep))
        for i in range(1, steps + 1):
            s = min_jerk(i / steps)
            base = here + s * (end - here)
            q = q0 + (min_jerk((i / steps + k) / len(legs))) * (q_to - q0)
            arm.steer(world.data, base)
            world.data.ctrl[arm.actuators] = q
            world.step()
            if i % 25 == 0 or i == steps:  # every 50 ms of the drive
                closest = min(closest, arm.clearance(q, base, boxes))
        moved, seconds, here = moved + span, seconds + duration, end
    seconds += _arrive(world, to)
    if closest < ARM_CLEARANCE_M:
        world.note(f"the arm came within {closest * 100:.1f} cm of the pile while driving",
                   "warning")  # fmt: skip
    world.note(f"platform drove {moved:.2f} m in {seconds:.1f} s to x = {to[0]:.2f} m, "
               f"height {to[2]:.2f} m")  # fmt: skip
    return Drive(moved, seconds, closest)


def _arrive(world: World, to: np.ndarray) -> float:
    """Let the servos take up their lag (a few millimetres, gone in a tenth of a second)."""
    steps = 0
    limit = round(ARRIVE_MAX_S / world.model.opt.timestep)
    while steps < limit and np.linalg.norm(world.arm.base(world.data) - to) > ARRIVED_M:
        world.step()
        steps += 1
    return steps * world.model.opt.timestep


def drive_to_park(world: World) -> Drive:
    """Back to where the platform waits, out of the camera's view, the arm stowed."""
    return drive(world, np.array(arm_park_position(world.scene, world.params)), STOW_Q)


def _leg_time(a: np.ndarray, b: np.ndarray) -> float:
    flat = float(np.linalg.norm((b - a)[:2]))
    return max(flat / DRIVE_SPEED_MPS, abs(float(b[2] - a[2])) / LIFT_SPEED_MPS)


def _boxes(world: World) -> np.ndarray:
    """The blocks still in the pile as boxes where they are now (upright boxes around them)."""
    poses = world.poses()
    out = []
    for n in world.present():
        b, (x, y, z) = world.scene.block(n), poses[n].pos
        half_d = world.scene.depth_of(b) / 2
        y = y if world.scene.in_depth else 0.0  # a 2D pile's blocks: in their row, as always
        r = math.hypot(b.w, b.h) / 2 if _tilted(poses[n].quat) else None
        hw, hh = (r, r) if r else (b.w / 2, b.h / 2)
        out.append([[x - hw, y - half_d, z - hh], [x + hw, y + half_d, z + hh]])
    return np.array(out).reshape(-1, 2, 3)


def _tilted(quat: tuple[float, ...]) -> bool:
    return abs(quat[0]) < math.cos(math.radians(5) / 2)
