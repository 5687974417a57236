"""What the front camera sees of a scene, read without the scene's help: the render's segments
(`segment`) as blocks in metres (`blocks`), named by overlap with the pile as specified
(`track`), and the relations read from the segments' own pixels.

The eye's one direction: picture -> segments -> blocks -> names from look to look -> relations.
This module sits at its end, so no earlier step imports a later one.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from ..errors import InputError, Problem
from ..model.relations import Relations
from ..model.scene import Scene
from ..sim.camera import render_angled, render_front
from ..sim.params import DEFAULT, SimParams
from .blocks import Calibration, relations_of_look, see_world
from .camera import Camera, of_mujoco, own_scale, rectify
from .track import track

# the perspective camera's picture is rectified this much finer than the camera's own scale:
# the warp resamples it once more, and at its own scale an edge moved by up to a pixel (a carton
# 2 mm over the edge of the one below, 1 px, was read as beside it: s0_037)
OVERSAMPLE = 1.5


def front_picture(scene: Scene, params: SimParams = DEFAULT) -> tuple[np.ndarray, Calibration]:
    """The orthographic front camera's render and its calibration."""
    image = render_front(scene, params)
    v = image.view
    return image.rgb, Calibration(v.px_per_m, v.x_left, v.z_top)


def angled_picture(scene: Scene, params: SimParams) -> tuple[np.ndarray, Camera]:
    """The perspective front camera's render (a look other than the default) and its
    calibration for the pile's front plane, as a camera file would give it (with the scale to
    rectify it at, `OVERSAMPLE` times the camera's own, rounded to 10 px/m)."""
    image = render_angled(scene, params)
    size = (image.rgb.shape[1], image.rgb.shape[0])
    camera = of_mujoco(image.pos, image.xmat, image.fovy_deg, size, -scene.depth / 2)
    fine = float(round(OVERSAMPLE * own_scale(camera, *size), -1))
    return image.rgb, replace(camera, px_per_m=fine)


def rectified_angled(scene: Scene, params: SimParams) -> tuple[np.ndarray, Calibration]:
    """The perspective front camera's render rectified onto the front plane by its own
    calibration, and the rectified picture's calibration."""
    rgb, camera = angled_picture(scene, params)
    flat = rectify(rgb, camera, f"{scene.name}'s perspective render")
    return flat.rgb, Calibration(flat.px_per_m, *flat.origin)


def relations_seen(scene: Scene, params: SimParams = DEFAULT, angled: bool = False) -> Relations:
    """The relations read from what the front camera sees, without the scene's help: segments
    read as blocks (`blocks.see`), named by overlap with the pile as specified
    (`track.track`: the state the robot was told), relations from the segments' pixels. Every
    block must have been found, and nothing else. `angled`: through the perspective camera
    (`angled_picture`), rectified by its calibration."""
    rgb, cal = rectified_angled(scene, params) if angled else front_picture(scene, params)
    segments, seen = see_world(rgb, cal, params.look)
    tracked = track({b.name: b for b in scene.blocks}, seen)
    if tracked.missing or tracked.new:
        raise InputError([Problem(
            scene.source or scene.name, "",
            f"perception did not see {scene.name} as the scene has it (missing: "
            f"{', '.join(tracked.missing) or 'none'}; {len(tracked.new)} unmatched "
            f"segments); reason on the geometry instead, or see disasm perceive {scene.name}",
        )])  # fmt: skip
    masses = {b.name: b.mass for b in scene.blocks}
    return relations_of_look(params.look, segments, seen, tracked.names, scene.names, cal,
                             masses, scene.tolerance_px, scene.friction)  # fmt: skip
