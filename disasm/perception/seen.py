"""What the front camera sees of a scene, read without the scene's help: the render's segments
(`segment`) as blocks in metres (`blocks`), named by overlap with the pile as specified
(`track`), and the relations read from the segments' own pixels.

The eye's one direction: picture -> segments -> blocks -> names from look to look -> relations.
This module sits at its end, so no earlier step imports a later one.
"""

from __future__ import annotations

from ..errors import InputError, Problem
from ..relations import Relations
from ..scene import Scene
from ..sim.camera import render_front
from ..sim.params import DEFAULT, SimParams
from .blocks import Calibration, relations_of_look, see_world
from .track import track


def relations_seen(scene: Scene, params: SimParams = DEFAULT) -> Relations:
    """The relations read from what the front camera sees, without the scene's help: segments
    read as blocks (`blocks.see`), named by overlap with the pile as specified
    (`track.track`: the state the robot was told), relations from the segments' pixels. Every
    block must have been found, and nothing else."""
    image = render_front(scene, params)
    v = image.view
    cal = Calibration(v.px_per_m, v.x_left, v.z_top)
    segments, seen = see_world(image.rgb, cal, params.look)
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
