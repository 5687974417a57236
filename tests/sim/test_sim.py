"""The MuJoCo world, in real MuJoCo: compiled scenes, rest, removals, the arm and its weld."""

from __future__ import annotations

import mujoco
import numpy as np
import pytest

from disasm.errors import SimulationError
from disasm.sim import arm as arm_module
from disasm.sim.mjcf import SEAM_M, VISUAL_PREFIX, block_body, build_tree, front_view, to_xml
from disasm.sim.world import World

from ..conftest import scene_of


def world_of(scene, arm=True) -> World:
    w = World.from_xml(scene, to_xml(build_tree(scene, arm=arm)))
    if arm:
        w.park_arm()
    return w


def test_compiled_scene_uses_the_names_sizes_and_masses_of_the_spec(bundled):
    scene = bundled["c2"]
    m = mujoco.MjModel.from_xml_string(to_xml(build_tree(scene)))
    for b in scene.blocks:
        body = m.body(block_body(b.name))
        g = m.geom(block_body(b.name))
        assert m.body_mass[body.id] == pytest.approx(b.mass)
        assert g.size == pytest.approx([b.w / 2, scene.depth / 2, b.h / 2])
        assert g.friction[0] == pytest.approx(scene.friction)
        assert m.body_gravcomp[body.id] == 0.0  # gravity compensation is for the arm only
    assert all(m.body_gravcomp[m.body(f"arm/link{i}").id] == 1.0 for i in range(1, 8))
    assert m.neq == len(scene.blocks) and not m.eq_active0.any()  # one inactive weld per block
    assert m.opt.cone == mujoco.mjtCone.mjCONE_ELLIPTIC and m.opt.impratio == 10.0


def test_arm_follows_the_iiwa14_layout():
    m = mujoco.MjModel.from_xml_string(to_xml(build_tree(scene_of([("a", 0, 0, 0.4, 0.2, 1)]))))
    d = mujoco.MjData(m)
    mujoco.mj_forward(m, d)
    z = {i: d.body(f"arm/link{i}").xpos[2] for i in (2, 4, 6)}
    assert z[2] == pytest.approx(0.36) and z[4] - z[2] == pytest.approx(0.42)
    assert z[6] - z[4] == pytest.approx(0.40)
    assert d.body("arm/cup").xpos[2] - z[6] == pytest.approx(0.126)
    limits = np.degrees(m.jnt_range[[m.joint(f"arm/joint{i}").id for i in range(1, 8)]])
    assert limits[:, 1] == pytest.approx([170, 120, 170, 120, 170, 120, 175])
    axes = [tuple(m.jnt_axis[m.joint(f"arm/joint{i}").id]) for i in range(1, 8)]
    assert axes == [(0, 0, 1), (0, 1, 0)] * 3 + [(0, 0, 1)]


@pytest.mark.render
def test_front_camera_has_the_promised_pixel_scale(bundled):
    scene = bundled["c2"]
    w = world_of(scene)
    view = front_view(scene)
    with mujoco.Renderer(w.model, view.height_px, view.width_px) as r:
        r.enable_segmentation_rendering()
        r.update_scene(w.data, camera="front")
        seg = r.render()
    b = scene.block("b4")
    cols = np.nonzero((seg[:, :, 0] == w.model.geom(VISUAL_PREFIX + "b4").id).any(axis=0))[0]
    expected = ((b.x - view.x_left) * view.px_per_m, (b.right - view.x_left) * view.px_per_m)
    # the visual box is inset by half a seam; the scale makes both edges whole pixels
    inset = SEAM_M / 2 * view.px_per_m
    assert cols[0] == pytest.approx(expected[0] + inset, abs=1.0)
    assert cols[-1] + 1 == pytest.approx(expected[1] - inset, abs=1.0)
    assert view.px_per_m % 100 == 0 and round(view.x_left * 100) == pytest.approx(view.x_left * 100)


@pytest.mark.parametrize("name", ["c1", "c2", "c3"])
def test_bundled_piles_stay_at_rest(bundled, name):
    w = world_of(bundled[name], arm=False)
    w.check_at_rest()  # raises if any block moves more than 1 cm or turns more than 5 degrees
    before = w.poses()
    w.run(2.0)
    assert max(w.motion_since(before).displacement_m.values()) < 5e-4  # no creep beyond 0.5 mm


def test_a_pile_that_is_not_at_rest_is_rejected():
    tipping = scene_of(
        [("post", 0.0, 0.0, 0.1, 0.4, 2), ("beam", 0.0, 0.4, 0.8, 0.1, 3)], name="tip"
    )
    with pytest.raises(
        SimulationError, match=r"^scene tip is not stable at rest: beam moved \d+\.\d cm"
    ):
        world_of(tipping, arm=False).check_at_rest()


TOWER = scene_of(
    [("b1", 0, 0, 0.3, 0.2, 2), ("b2", 0, 0.2, 0.3, 0.2, 2), ("b3", 0, 0.4, 0.3, 0.2, 2)]
)


def remove(scene, block: str, arm: bool = False) -> tuple[tuple[str, ...], World]:
    """Settle, take `block` off (vanish, or the arm pulls it), settle: what moved, and the world."""
    w = world_of(scene, arm=arm)
    w.check_at_rest()
    before = w.poses()
    if arm:
        w.pull(block)
    else:
        w.vanish(block)
    w.settle(4.0, 0.5)
    return w.motion_since(before).moved, w


def moved_after_vanish(scene, block: str) -> tuple[str, ...]:
    return remove(scene, block)[0]


@pytest.mark.parametrize(("block", "moved"), [("b1", ("b2", "b3")), ("b3", ())])
def test_vanish_from_a_tower(block, moved):
    # the bottom: everything above falls; the top: nothing moves
    assert moved_after_vanish(TOWER, block) == moved


def test_vanish_c2_b10_drops_b6_and_b7_as_in_the_paper(bundled):
    assert moved_after_vanish(bundled["c2"], "b10") == ("b6", "b7")


def _cup_at_face(w: World, block: str) -> None:
    """Put the arm (kinematically) with its cup 1 mm in front of the block's front face."""
    arm = w.arm
    plan = arm.plan_pull(w.scene, w.scene.block(block))
    arm.place(w.data, plan.base)
    q = next(wp.q for wp in plan.waypoints if wp.phase == "contact" and wp.t >= plan.suction_on_at)
    w.data.qpos[arm.qadr] = q
    w.data.ctrl[arm.actuators] = q
    mujoco.mj_forward(w.model, w.data)


def test_suction_freezes_the_present_pose_without_a_snap():
    scene = scene_of([("a", 0.0, 0.0, 0.4, 0.3, 2)])
    w = world_of(scene)
    _cup_at_face(w, "a")
    w.run(0.3)
    assert len(w.arm.cups_on_face(w.data, scene, scene.block("a"))) == 6  # the whole pad seals
    before = w.poses()["a"].pos
    w.arm.suction_on(w.data, "a")
    w.run(0.5)
    assert np.linalg.norm(np.subtract(w.poses()["a"].pos, before)) < 1e-3  # no jump at activation
    assert w.data.eq_active[w.arm.weld_id("a")] == 1


def test_suction_refuses_when_the_cup_is_off_the_face():
    scene = scene_of([("a", 0.0, 0.0, 0.4, 0.3, 2)])
    w = world_of(scene)
    _cup_at_face(w, "a")
    w.arm.place(w.data, w.arm.base(w.data) - (0.0, 0.02, 0.0))  # 2 cm back: beyond 5 mm
    mujoco.mj_forward(w.model, w.data)
    assert len(w.arm.cups_on_face(w.data, scene, scene.block("a"))) == 0


def test_a_block_out_of_reach_is_named():
    tower = scene_of(
        [(f"t{i}", 0.0, 0.5 * i, 0.4, 0.5, 2) for i in range(6)], name="tower"
    )  # the top face centre is at 2.75 m, above what the platform can lift the arm to
    w = world_of(tower)
    with pytest.raises(
        SimulationError, match=r"block 't5' cannot be reached: no platform position"
    ):
        w.arm.plan_pull(tower, tower.block("t5"))
    w.arm.plan_pull(tower, tower.block("t0"))  # the bottom one is fine


def test_a_block_smaller_than_the_cup_cannot_be_gripped():
    scene = scene_of([("a", 0.0, 0.0, 0.4, 0.2, 2), ("s", 0.1, 0.2, 0.04, 0.04, 0.2)])
    with pytest.raises(
        SimulationError,
        match=r"block 's' cannot be gripped: no cup of pad-3x2 \(80 mm\) lies "
        r"wholly on its 4.0 x 4.0 cm front face",
    ):
        world_of(scene).arm.plan_pull(scene, scene.block("s"))


@pytest.mark.slow
def test_arm_pulls_c2_b6_and_nothing_else_moves(bundled):
    moved, w = remove(bundled["c2"], "b6", arm=True)
    assert moved == ()
    assert w.arm_contacts == []  # nothing but the cup touched the pile
    assert [e.message.split(":")[0] for e in w.events if e.message.startswith("suction")] == [
        "suction on", "suction off",
    ]  # fmt: skip


@pytest.mark.slow
def test_arm_pull_of_c3_b14_collapses_b13_and_b15(bundled):
    moved, _ = remove(bundled["c3"], "b14", arm=True)
    assert {"b13", "b15"} <= set(moved)


@pytest.mark.slow
def test_plans_reach_every_block_of_c1_to_c3(bundled):
    for scene in bundled.values():
        arm = arm_module.Arm(mujoco.MjModel.from_xml_string(to_xml(build_tree(scene))))
        for b in scene.blocks:
            plan = arm.plan_pull(scene, b)
            assert plan.suction_on_at < plan.release_at < plan.duration
