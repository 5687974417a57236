"""The episode's eye: the fixed front camera on the live world, and what it sees, named by tracking.

Each look renders the world as it is now, segments the picture (`perception.blocks.see`) and
carries the names of the previous look over (`perception.track`); the first look's previous
state is the pile as specified, the one thing the robot was told. The relations the analyzers
read come from the segments' pixels, as `plan --from-render` reads them; masses come from the
scene by name, and a segment nothing carried a name over to gets a new name (new1, ...) and a
mass from the density.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, field, replace

import cv2
import mujoco
import numpy as np

from ..model.masses import SCENE, MassKnowledge, told_scene
from ..model.relations import Relations
from ..model.scene import Scene
from ..perception.blocks import Calibration, SeenBlock, relations_of_look, see_world
from ..perception.segment import BACKGROUND_V, seam_px
from ..perception.track import Box, track
from ..sim.mjcf import FRONT_CAMERA, FrontView, front_view
from ..sim.recorder import open_renderer
from ..sim.world import World


@dataclass(frozen=True, eq=False)
class Look:
    """What one look saw."""

    rgb: np.ndarray = field(repr=False)
    blocks: dict[str, SeenBlock]  # name -> its rectangle now
    missing: tuple[str, ...]  # names the previous look had and this one does not
    new: tuple[str, ...]  # names given now to segments that carry no earlier name
    relations: Relations

    @property
    def names(self) -> frozenset[str]:
        return frozenset(self.blocks)


class Eye:
    """One renderer for a whole episode (making one takes longer than a look)."""

    def __init__(self, world: World, density: float, depth: float,
                 masses: MassKnowledge = SCENE):  # fmt: skip
        self.world = world
        scene = world.scene
        self.view: FrontView = front_view(scene, world.params)
        self.calibration = Calibration(self.view.px_per_m, self.view.x_left, self.view.z_top)
        self.renderer = open_renderer(world.model, self.view.width_px, self.view.height_px)
        # shadows cost 3x the render and change C1-C3's pixels by one grey level at most, their
        # segments not at all (measured): the eye renders without them
        self.renderer.scene.flags[mujoco.mjtRndFlag.mjRND_SHADOW] = False
        self.margin_px = scene.tolerance_px + seam_px(self.view.px_per_m) + 4
        known = told_scene(scene, masses)  # what the analyzer is told, not what the world weighs
        self.masses = {b.name: b.mass for b in known.blocks}
        self.ranges = known.mass_ranges()
        self.factor = masses.range_factor(scene)  # for blocks it finds new
        self.density, self.depth = density, depth
        self.news = 0

    def close(self) -> None:
        self.renderer.close()

    def render(self) -> np.ndarray:
        self.renderer.update_scene(self.world.data, camera=FRONT_CAMERA)
        return self.renderer.render().copy()

    def look(self, previous: Mapping[str, Box]) -> Look:
        rgb = self.render()
        r0, r1, c0, c1 = self._crop(rgb)
        v = self.view
        window = Calibration(v.px_per_m, v.x_left + c0 / v.px_per_m, v.z_top - r0 / v.px_per_m)
        segments, seen = see_world(rgb[r0:r1, c0:c1], window, self.world.params.look)
        tracked = track(previous, seen)
        names = dict(tracked.names)
        new = []
        for s in tracked.new:
            self.news += 1
            names[s.label] = f"new{self.news}"
            new.append(names[s.label])
            mass = self.masses[names[s.label]] = self.density * s.w * s.h * self.depth
            if self.factor is not None:
                self.ranges[names[s.label]] = (self.factor[0] * mass, self.factor[1] * mass)
        blocks = {names[s.label]: s for s in seen}
        relations = self._relations(segments, seen, names, window)
        return Look(rgb, blocks, tracked.missing, tuple(new), relations)

    def _crop(self, rgb: np.ndarray) -> tuple[int, int, int, int]:
        """Rows and columns of what is not background, with a margin and the ground below:
        segmenting the black around the pile is most of the work otherwise. A look with a wall
        is read whole: its segmenter learns the background from the frame's border."""
        if self.world.params.look != "default":
            return 0, rgb.shape[0], 0, rgb.shape[1]
        bright = cv2.max(cv2.max(rgb[:, :, 0], rgb[:, :, 1]), rgb[:, :, 2]) > BACKGROUND_V
        x, y, w, h = cv2.boundingRect(bright.astype(np.uint8))
        m, rows, cols = self.margin_px, bright.shape[0], bright.shape[1]
        ground = self._ground_row()
        return max(0, y - m), min(rows, max(y + h, ground) + m), max(0, x - m), min(cols, x + w + m)

    def _ground_row(self) -> int:
        """The first image row below z = 0."""
        return math.floor(self.view.z_top * self.view.px_per_m + 0.5)

    def _relations(self, segments: np.ndarray, seen: list[SeenBlock], names: dict[int, str],
                   window: Calibration) -> Relations:  # fmt: skip
        scene: Scene = self.world.scene
        order = [n for n in scene.names if n in names.values()]
        order += sorted(n for n in names.values() if n not in scene.names)
        rel = relations_of_look(self.world.params.look, segments, seen, names, order, window,
                                self.masses, scene.tolerance_px, scene.friction)  # fmt: skip
        if not self.ranges:
            return rel
        return replace(rel, mass_range={n: self.ranges[n] for n in rel.names if n in self.ranges})


def changes(before: Look, after: Look, pulled: str, moved_m: float) -> list[tuple[str, str]]:
    """What the camera saw change that pulling `pulled` alone would not change: (the block's
    name, what happened to it in words)."""
    out = []
    if pulled in after.blocks:
        out.append((pulled, f"{pulled} is still there"))
    out += [(n, f"{n} is gone") for n in after.missing if n != pulled]
    for n in after.new:
        s = after.blocks[n]
        where = f"x = {(s.x + s.right) / 2:.2f} m, z = {s.z:.2f} m"
        out.append((n, f"something new ({n}) at {where}"))
    for n, s in after.blocks.items():
        if n in before.blocks and n != pulled:
            shift = _shift(before.blocks[n], s)
            if shift > moved_m:
                out.append((n, f"{n} moved {shift * 100:.1f} cm"))
    return out


def _shift(a: SeenBlock, b: SeenBlock) -> float:
    """How far a rectangle's corners went, the farthest of the four edges (a turn shows too)."""
    return max(abs(a.x - b.x), abs(a.right - b.right), abs(a.z - b.z), abs(a.top - b.top))
