"""What the front camera sees: an RGB render and, for tests, MuJoCo's segmentation of the blocks;
and, in a look other than the default, what the perspective front camera sees and where it is.

The pile is rendered as the scene builds it (no physics step), with the arm parked out of view.
The segmentation buffer shows the true boxes (the collision geoms, which cameras otherwise
do not draw) and is the oracle perception is scored against, never its input.
"""

from __future__ import annotations

from dataclasses import dataclass

import mujoco
import numpy as np

from ..model.scene import Scene, check_front_view
from .mjcf import (
    ANGLED_CAMERA,
    BLOCK_PREFIX,
    COLLISION_GROUP,
    FRONT_CAMERA,
    FrontView,
    build_tree,
    front_view,
    to_xml,
)
from .params import DEFAULT, SimParams
from .recorder import open_renderer
from .world import World


@dataclass(frozen=True, eq=False)
class FrontImage:
    rgb: np.ndarray  # (rows, cols, 3) uint8
    view: FrontView
    oracle: dict[str, np.ndarray] | None = None  # block -> boolean mask, when asked for


@dataclass(frozen=True, eq=False)
class PinholeImage:
    """A perspective camera's render, and the camera as MuJoCo placed it."""

    rgb: np.ndarray  # (rows, cols, 3) uint8
    pos: np.ndarray  # (3,) world position
    xmat: np.ndarray  # (3, 3): its columns are the camera's x (right), y (up), z (backwards)
    fovy_deg: float


def _parked(scene: Scene, params: SimParams) -> World:
    world = World.from_xml(scene, to_xml(build_tree(scene, params)), params)
    world.park_arm()
    return world


def render_front(scene: Scene, params: SimParams = DEFAULT, oracle: bool = False) -> FrontImage:
    """Render the front camera at the parameters' resolution (arm parked, blocks as built)."""
    check_front_view(scene, "perception")
    world = _parked(scene, params)
    view = front_view(scene, params)
    renderer = open_renderer(world.model, view.width_px, view.height_px)
    try:
        renderer.update_scene(world.data, camera=FRONT_CAMERA)
        rgb = renderer.render().copy()
        masks = _oracle(renderer, world) if oracle else None
    finally:
        renderer.close()
    return FrontImage(rgb, view, masks)


def _oracle(renderer: mujoco.Renderer, world: World) -> dict[str, np.ndarray]:
    option = mujoco.MjvOption()
    option.geomgroup[:] = 0
    option.geomgroup[COLLISION_GROUP] = 1  # the true boxes only: no inset faces, no arm
    renderer.enable_segmentation_rendering()
    renderer.update_scene(world.data, camera=FRONT_CAMERA, scene_option=option)
    seg = renderer.render()[:, :, 0]
    renderer.disable_segmentation_rendering()
    m = world.model
    return {n: seg == m.geom(BLOCK_PREFIX + n).id for n in world.scene.names}


def render_angled(scene: Scene, params: SimParams) -> PinholeImage:
    """Render the perspective front camera (`mjcf.angled_pose`; a look other than the default
    has it) at the parameters' resolution, arm parked, blocks as built."""
    if params.look == "default":
        raise ValueError("the default look has no perspective camera; use the cardboard look")
    check_front_view(scene, "perception")
    world = _parked(scene, params)
    renderer = open_renderer(world.model, params.image_width_px, params.image_height_px)
    try:
        renderer.update_scene(world.data, camera=ANGLED_CAMERA)
        rgb = renderer.render().copy()
    finally:
        renderer.close()
    cam = world.model.camera(ANGLED_CAMERA)
    d = world.data.camera(ANGLED_CAMERA)
    return PinholeImage(rgb, d.xpos.copy(), d.xmat.reshape(3, 3).copy(), float(cam.fovy[0]))


OBLIQUE_PX = (1024, 768)


def render_oblique(scene: Scene, params: SimParams = DEFAULT) -> np.ndarray:
    """MuJoCo's render of the pile from the front right and above (any pile, in depth too; no
    arm, blocks as built), to look at: RGB, `OBLIQUE_PX`."""
    model = mujoco.MjModel.from_xml_string(to_xml(build_tree(scene, params, arm=False)))
    data = mujoco.MjData(model)
    mujoco.mj_forward(model, data)
    low = np.array([min(b.x for b in scene.blocks), -scene.depth / 2, 0.0])
    high = np.array([max(b.right for b in scene.blocks), scene.depth / 2,
                     max(b.top for b in scene.blocks)])  # fmt: skip
    camera = mujoco.MjvCamera()
    camera.type = mujoco.mjtCamera.mjCAMERA_FREE
    camera.lookat[:] = (low + high) / 2
    camera.distance = 1.5 * float(np.linalg.norm(high - low))
    camera.azimuth, camera.elevation = 125.0, -25.0  # looking in from the front right, down
    width, height = OBLIQUE_PX
    renderer = open_renderer(model, width, height)
    try:
        renderer.update_scene(data, camera=camera)
        return renderer.render().copy()
    finally:
        renderer.close()
