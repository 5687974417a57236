"""The platform drives between pulls on its actuated joints, at a warehouse robot's speed."""

from __future__ import annotations

import numpy as np

from disasm.model.scene_file import load_scene
from disasm.sim.drive import DRIVE_SPEED_MPS, drive, drive_to_park
from disasm.sim.mjcf import arm_park_position
from disasm.sim.runner import start_world


def test_the_platform_drives_to_a_pull_and_back_without_jumping():
    scene = load_scene("c2")
    world, _ = start_world(scene)
    arm = world.arm
    plan = arm.plan_pull(scene, scene.block("b13"))
    path = []
    world.on_step = lambda w: path.append(arm.base(w.data))
    there = drive(world, plan.base, plan.waypoints[0].q)
    assert np.linalg.norm(arm.base(world.data) - plan.base) < 1e-3  # the servos got there
    speeds = np.linalg.norm(np.diff(np.array(path), axis=0), axis=1) / world.model.opt.timestep
    assert speeds.max() < 2 * DRIVE_SPEED_MPS  # a minimum-jerk leg peaks at 1.875x its mean
    assert there.seconds >= there.distance_m / (2 * DRIVE_SPEED_MPS)
    assert there.clearance_m > 0.005  # the arm kept clear of the pile all the way
    back = drive_to_park(world)
    park = np.array(arm_park_position(scene, world.params))
    assert np.linalg.norm(arm.base(world.data) - park) < 1e-3 and back.distance_m > 1.0
    assert not world.motion_since(world.poses()).moved
