"""Scene -> MJCF: floor, lights, cameras, blocks as free boxes (and the arm, see arm.py).

Element names come from the block names: body, free joint and geom of block `b3` are all
`block/b3`, so logs, figures and the viewer speak the user's names.
"""

from __future__ import annotations

import math
import xml.etree.ElementTree as ET
from dataclasses import dataclass
from importlib import resources
from typing import TYPE_CHECKING

import numpy as np

from ..model.scene import Block, Scene
from .params import DEFAULT, SimParams

if TYPE_CHECKING:
    import mujoco

BLOCK_PREFIX = "block/"
VISUAL_PREFIX = "visual/"
SEAM_M = 0.004  # visible gap between touching blocks: cartons show seams, boxes in MuJoCo do not
COLLISION_GROUP = (
    3  # the true boxes: simulated, hidden from cameras (the segmentation oracle shows them)
)
SUCTION_PREFIX = "suction/"
NOSE = "arm/nose"  # the platform's conveyor nose, a mocap plate the cartons are pulled onto
NOSE_PARK = (0.0, 0.0, -60.0)  # where it waits between pulls, out of every view
NOSE_THICKNESS_M = 0.02
# with the arm, blocks collide with the nose too (contype 4, which nothing else has): the floor
# and the arm do not, so a nose at floor level lies in it unseen and untouched
BLOCK_AFFINITY_WITH_NOSE = 1 | 4
ARM_FILE = "iiwa14.xml"
WELD_SOLREF = (0.01, 1.0)  # stiff enough to carry 8 kg with millimetre sag
FRONT_CAMERA = "front"
OVERVIEW_CAMERA = "overview"
ANGLED_CAMERA = "front_angled"  # a pinhole camera, as a truck's would be (the cardboard look)
ANGLED_YAW_DEG = 10.0  # it stands to the right of the pile's centre and turns this far to it
ANGLED_DISTANCE_M = 4.0  # from the pile's front plane, along its line of sight
PX_PER_M_STEP = 100  # the front camera's scale is a whole multiple of this (1 cm = whole pixels)
CAMERA_DISTANCE_M = 6.0  # the orthographic front camera stands this far in front of the pile
FLOOR_HALF_SIZE_M = 6.0
ARM_PARK_M = (0.6, 1.2)  # the arm waits this far left of the front view and in front of the pile
CARDBOARD_RGB = "0.69 0.54 0.37"  # every carton one brown (the cardboard look)
SEAM_RGBA = "0.25 0.18 0.11 1"  # a carton's edges, seen through the face's inset
TAPE_RGBA = "0.80 0.66 0.47 1"
WALL_GAP_M = 0.3  # the wall stands this far behind the pile
START_KEY = "start"  # the keyframe that holds a run's start state (scene.xml opens in it)


def block_body(name: str) -> str:
    return BLOCK_PREFIX + name


@dataclass(frozen=True)
class FrontView:
    """Where the orthographic front camera looks: pixels map to metres by a fixed scale."""

    width_px: int
    height_px: int
    px_per_m: float
    x_left: float  # world x at the left edge of the image
    z_top: float  # world z at the top edge of the image

    @property
    def extent_m(self) -> tuple[float, float]:
        return self.width_px / self.px_per_m, self.height_px / self.px_per_m

    def centre(self) -> tuple[float, float]:
        w, h = self.extent_m
        return self.x_left + w / 2, self.z_top - h / 2


def front_view(scene: Scene, params: SimParams = DEFAULT) -> FrontView:
    """The front camera's framing: the pile plus a margin, at a whole pixel scale.

    The scale is a whole multiple of PX_PER_M_STEP and the frame starts on a whole centimetre,
    so scene edges on a centimetre grid fall exactly on pixel edges: a perceived bitmap then
    has the same symmetries as the exact one (C1's cartons centred over seams stay centred).
    """
    m = params.camera_margin_m
    x0 = min(b.x for b in scene.blocks) - m
    x1 = max(b.right for b in scene.blocks) + m
    z0, z1 = -m, max(b.top for b in scene.blocks) + m
    w_px, h_px = params.image_width_px, params.image_height_px
    fit = min(w_px / (x1 - x0), h_px / (z1 - z0))
    px_per_m = max(PX_PER_M_STEP, math.floor(fit / PX_PER_M_STEP) * PX_PER_M_STEP)
    cx, cz = (x0 + x1) / 2, (z0 + z1) / 2
    x_left = round((cx - w_px / px_per_m / 2) * 100) / 100
    z_top = round((cz + h_px / px_per_m / 2) * 100) / 100
    return FrontView(w_px, h_px, float(px_per_m), x_left, z_top)


@dataclass(frozen=True)
class AngledPose:
    """Where the perspective front camera stands and how it is turned (world frame)."""

    pos: tuple[float, float, float]
    xyaxes: tuple[float, float, float, float, float, float]
    fovy_deg: float


def angled_pose(scene: Scene, params: SimParams = DEFAULT) -> AngledPose:
    """The perspective camera: `ANGLED_DISTANCE_M` from the middle of the pile's front (with
    the front view's margin), turned `ANGLED_YAW_DEG` about the vertical to it, its field of
    view just wide and tall enough for that rectangle (the nearer side looks bigger). It
    stands to the right: on the left it would see the parked arm."""
    m = params.camera_margin_m
    x0, x1 = min(b.x for b in scene.blocks) - m, max(b.right for b in scene.blocks) + m
    z0, z1 = -m, max(b.top for b in scene.blocks) + m
    cx, cz, front = (x0 + x1) / 2, (z0 + z1) / 2, -scene.depth / 2
    yaw, d = math.radians(ANGLED_YAW_DEG), ANGLED_DISTANCE_M
    pos = np.array([cx + d * math.sin(yaw), front - d * math.cos(yaw), cz])
    right, up = np.array([math.cos(yaw), math.sin(yaw), 0.0]), np.array([0.0, 0.0, 1.0])
    ahead = np.cross(up, right)  # the camera looks along -z = up x right
    aspect = params.image_width_px / params.image_height_px
    tan_half = 0.0
    for x, z in ((x0, z0), (x0, z1), (x1, z0), (x1, z1)):
        v = np.array([x, front, z]) - pos
        depth = float(v @ ahead)
        tan_half = max(tan_half, abs(float(v @ up)) / depth, abs(float(v @ right)) / depth / aspect)
    fovy = math.degrees(2 * math.atan(tan_half))
    axes = tuple(float(a) for a in (*right, *up))
    return AngledPose((float(pos[0]), float(pos[1]), float(pos[2])), axes, fovy)  # type: ignore[arg-type]


def arm_park_position(scene: Scene, params: SimParams = DEFAULT) -> tuple[float, float, float]:
    """Where the arm's platform waits: beyond the left edge of the front camera's frame (so
    perception never sees it) and in front of the pile."""
    left = front_view(scene, params).x_left
    return (left - ARM_PARK_M[0], -ARM_PARK_M[1], 0.0)


def _f(*values: float) -> str:
    return " ".join(f"{v:.6g}" for v in values)


def _rgba(hex_color: str) -> str:
    r, g, b = (int(hex_color[i : i + 2], 16) / 255 for i in (1, 3, 5))
    return _f(r, g, b, 1.0)


def build_tree(scene: Scene, params: SimParams = DEFAULT, arm: bool = True) -> ET.Element:
    """The scene's MJCF as an element tree: blocks, floor, lights, cameras and (by default) the
    arm from assets/, with one inactive suction weld per block."""
    root = ET.Element("mujoco", model=scene.name)
    # degrees, as in the arm's file (blocks have no angles)
    ET.SubElement(root, "compiler", angle="degree", autolimits="true")
    ET.SubElement(
        root, "option", timestep=_f(params.timestep_s), integrator="implicitfast", cone="elliptic",
        impratio=_f(params.impratio), tolerance=_f(params.tolerance),
        iterations=str(params.iterations), noslip_iterations=str(params.noslip_iterations),
    )  # fmt: skip
    visual = ET.SubElement(root, "visual")
    ET.SubElement(visual, "global", offwidth=str(params.image_width_px),
                  offheight=str(params.image_height_px))  # fmt: skip
    ET.SubElement(visual, "quality", shadowsize="4096")
    # lights sum to about 1, so block colours render as written in the scene (not washed out)
    ET.SubElement(
        visual, "headlight", ambient="0.3 0.3 0.3", diffuse="0.3 0.3 0.3", specular="0 0 0"
    )
    default = ET.SubElement(root, "default")
    ET.SubElement(
        default, "geom", condim="4", friction=_f(scene.friction, params.torsional_friction, 1e-4),
        solref=_f(params.solref_s, 1.0), solimp=_f(*params.solimp),
    )  # fmt: skip
    asset = ET.SubElement(root, "asset")
    world = ET.SubElement(root, "worldbody")
    if params.look == "cardboard":
        _cardboard_world(asset, world, scene, params)
    else:
        ET.SubElement(asset, "texture", name="grid", type="2d", builtin="checker", width="512",
                      height="512", rgb1="0.82 0.82 0.80", rgb2="0.74 0.74 0.72")  # fmt: skip
        ET.SubElement(asset, "material", name="floor", texture="grid", texrepeat="8 8")
        ET.SubElement(world, "light", name="sun", pos="0 -3 4", dir="0 0.6 -0.8",
                      directional="true", diffuse="0.4 0.4 0.4", specular="0.05 0.05 0.05",
                      castshadow="true")  # fmt: skip
    ET.SubElement(world, "geom", name="floor", type="plane", material="floor",
                  size=_f(FLOOR_HALF_SIZE_M, FLOOR_HALF_SIZE_M, 0.1))  # fmt: skip
    _cameras(world, scene, params)
    if params.look == "cardboard":
        _cartons(world, scene)
    else:
        _coloured(world, scene)
    if arm:
        _add_arm(root, scene, arm_park_position(scene, params))
    return root


def _cardboard_world(asset: ET.Element, world: ET.Element, scene: Scene,
                     params: SimParams) -> None:  # fmt: skip
    """A truck's wall of cartons: a grey wall behind the pile, a grey floor, a lamp up on the
    left in front of the pile (no sun), one textured brown for every carton."""
    ET.SubElement(asset, "texture", name="paper", type="2d", builtin="flat", width="256",
                  height="256", rgb1=CARDBOARD_RGB, mark="random", random="0.25",
                  markrgb="0.55 0.42 0.28")  # fmt: skip
    ET.SubElement(asset, "material", name="carton", texture="paper", texrepeat="6 6",
                  specular="0.05")  # fmt: skip
    ET.SubElement(asset, "material", name="floor", rgba="0.42 0.43 0.44 1")
    view = front_view(scene, params)
    cx, cz = view.centre()
    w, h = view.extent_m
    ET.SubElement(world, "geom", name="wall", type="box", contype="0", conaffinity="0",
                  pos=_f(cx, _back(scene) + WALL_GAP_M, cz + h),
                  size=_f(2 * w, 0.01, 2 * h), rgba="0.6 0.6 0.59 1")  # fmt: skip
    ET.SubElement(world, "light", name="lamp", pos=_f(cx - 1.5, -4.0, cz + 2.5),
                  dir=_f(1.5, 4.0, -2.5), diffuse="0.55 0.55 0.53", specular="0.05 0.05 0.05",
                  attenuation="1 0 0", castshadow="false")  # fmt: skip


def _block(world: ET.Element, scene: Scene, b: Block) -> ET.Element:
    """The block's body, free joint and box as simulated (hidden from cameras; the
    segmentation oracle shows it); what cameras see is added to the body by its look."""
    d = scene.depth_of(b)
    # the front plane is y = -depth/2: a 2D pile's blocks come out centred on y = 0 exactly
    cy = y_span(scene, b)[0] + d / 2
    body = ET.SubElement(world, "body", name=block_body(b.name), pos=_f(b.cx, cy, b.z + b.h / 2))
    ET.SubElement(body, "freejoint", name=block_body(b.name))
    ET.SubElement(body, "geom", name=block_body(b.name), type="box",
                  size=_f(b.w / 2, d / 2, b.h / 2), mass=_f(b.mass),
                  rgba=_rgba(b.color), group=str(COLLISION_GROUP))  # fmt: skip
    return body


_VISUAL = {"type": "box", "mass": "0", "contype": "0", "conaffinity": "0"}  # seen, not simulated


def _coloured(world: ET.Element, scene: Scene) -> None:
    """The default look: each block in its colour, inset so that blocks that touch show a
    seam."""
    for b in scene.blocks:
        inset = _inset(b)
        ET.SubElement(_block(world, scene, b), "geom", name=VISUAL_PREFIX + b.name, type="box",
                      size=_f(b.w / 2 - inset, scene.depth_of(b) / 2, b.h / 2 - inset), mass="0",
                      contype="0", conaffinity="0", rgba=_rgba(b.color))  # fmt: skip


def _inset(b: Block) -> float:
    """How far a face is drawn inside its block's edges: half a seam, or a quarter of a block
    under 8 mm (a 4 mm carton's face had size 0, and MuJoCo refused every scene with one)."""
    return min(SEAM_M / 2, b.w / 4, b.h / 4)


def y_span(scene: Scene, b: Block) -> tuple[float, float]:
    """World y of the block's front and back faces (the front plane is y = -depth/2)."""
    front = -scene.depth / 2 + b.y
    return front, front + scene.depth_of(b)


def _back(scene: Scene) -> float:
    """World y of the pile's back: its deepest block's back face."""
    return max(y_span(scene, b)[1] for b in scene.blocks)


def _cartons(world: ET.Element, scene: Scene) -> None:
    """Each block as a carton: its simulated box hidden as always, and for cameras a textured
    face a hair inside its edges over a dark backing (its seams), a strip of tape across the
    top and a white label, all massless and colliding with nothing."""
    visual = _VISUAL
    for k, b in enumerate(scene.blocks):
        body = _block(world, scene, b)
        half_d = scene.depth_of(b) / 2
        front = -half_d  # its front face, in its body's frame
        inset = _inset(b)
        ET.SubElement(body, "geom", visual, name=VISUAL_PREFIX + b.name, material="carton",
                      size=_f(b.w / 2 - inset, half_d, b.h / 2 - inset))  # fmt: skip
        behind = min(0.001, half_d / 2)  # just behind the face
        backing = _f(b.w / 2, half_d - behind, b.h / 2)
        ET.SubElement(body, "geom", visual, name=f"seam/{b.name}", rgba=SEAM_RGBA,
                      pos=_f(0, behind, 0), size=backing)  # fmt: skip
        tape = min(max(b.h / 8, 0.01), b.h / 4)
        ET.SubElement(body, "geom", visual, name=f"tape/{b.name}", rgba=TAPE_RGBA,
                      pos=_f(0, front - 0.0005, b.h / 2 - b.h / 10 - tape / 2),
                      size=_f(max(b.w / 2 - 0.01, b.w / 4), 0.0005, tape / 2))  # fmt: skip
        if b.w > 0.1 and b.h > 0.1:
            lx = (0.1 + 0.4 * ((k * 37) % 10) / 10) * b.w - b.w / 2
            ET.SubElement(body, "geom", visual, name=f"label/{b.name}", rgba="0.93 0.93 0.94 1",
                          pos=_f(lx + 0.18 * b.w, front - 0.0005, -0.05 * b.h),
                          size=_f(0.18 * b.w, 0.0005, 0.15 * b.h))  # fmt: skip


def arm_tree() -> ET.Element:
    """The arm's own MJCF (assets/iiwa14.xml), shipped inside the package."""
    text = (resources.files("disasm.assets") / ARM_FILE).read_text(encoding="utf-8")
    return ET.fromstring(text)


def _add_arm(root: ET.Element, scene: Scene, park: tuple[float, float, float]) -> None:
    arm = arm_tree()
    # the platform is built where it parks, its slide joints at 0 there and its servos' targets
    # too, so a plain load of scene.xml (arm upright at zero joints, no keyframe, every ctrl 0)
    # stands clear of the pile instead of driving into it
    _child(arm, "worldbody/body[@name='arm/platform']").set("pos", _f(*park))
    _child(root, "default").extend(_child(arm, "default"))
    _child(root, "worldbody").extend(_child(arm, "worldbody"))
    root.append(_child(arm, "actuator"))
    world = _child(root, "worldbody")
    nose = ET.SubElement(world, "body", name=NOSE, mocap="true", pos=_f(*NOSE_PARK))
    ET.SubElement(nose, "geom", name=NOSE, type="box", size=_f(0.3, 0.3, NOSE_THICKNESS_M / 2),
                  contype="4", conaffinity="0", rgba="0.3 0.3 0.32 1",
                  friction="0.3 0.005 0.0001")  # fmt: skip
    for geom in world.iter("geom"):
        if geom.get("name", "").startswith(BLOCK_PREFIX):
            geom.set("conaffinity", str(BLOCK_AFFINITY_WITH_NOSE))
    equality = ET.SubElement(root, "equality")
    for b in scene.blocks:
        weld = {"name": SUCTION_PREFIX + b.name, "body1": "arm/cup", "body2": block_body(b.name)}
        ET.SubElement(equality, "weld", weld, active="false", solref=_f(*WELD_SOLREF))


def _cameras(world: ET.Element, scene: Scene, params: SimParams) -> None:
    view = front_view(scene, params)
    cx, cz = view.centre()
    ET.SubElement(world, "camera", name=FRONT_CAMERA, projection="orthographic",
                  fovy=_f(view.extent_m[1]), pos=_f(cx, -CAMERA_DISTANCE_M, cz),
                  xyaxes="1 0 0 0 0 1")  # fmt: skip
    if params.look != "default":  # the default look's XML is as published
        angled = angled_pose(scene, params)
        ET.SubElement(world, "camera", name=ANGLED_CAMERA, fovy=_f(angled.fovy_deg),
                      pos=_f(*angled.pos), xyaxes=_f(*angled.xyaxes))  # fmt: skip
    span = max(view.extent_m)
    ET.SubElement(world, "camera", name=OVERVIEW_CAMERA, fovy="45",
                  pos=_f(cx - 0.6 * span, -1.6 * span, cz + 0.9 * span),
                  xyaxes=_f(0.94, -0.34, 0, 0.17, 0.47, 0.87))  # fmt: skip


def add_start_keyframe(root: ET.Element, model: mujoco.MjModel, data: mujoco.MjData) -> None:
    """Record `data` (a run's start state: blocks, arm base, joints, servo targets) as the
    model's first keyframe, so that `mj_resetDataKeyframe(model, data, 0)` restores it."""

    def values(a: np.ndarray) -> str:
        return " ".join(f"{v:.10g}" for v in np.ravel(a))

    key = {"name": START_KEY, "time": "0", "qpos": values(data.qpos), "qvel": values(data.qvel)}
    if model.nu:
        key["ctrl"] = values(data.ctrl)
    if model.nmocap:
        key["mpos"], key["mquat"] = values(data.mocap_pos), values(data.mocap_quat)
    ET.SubElement(ET.SubElement(root, "keyframe"), "key", key)


def to_xml(root: ET.Element) -> str:
    ET.indent(root)
    return ET.tostring(root, encoding="unicode") + "\n"


def _child(element: ET.Element, path: str) -> ET.Element:
    """The element at `path`, which the arm's own file always has."""
    found = element.find(path)
    assert found is not None, f"{path} missing from {ARM_FILE}"
    return found
