"""Blocks from the picture alone: every segment becomes a rectangle in metres, named by where it is.

Nothing here knows the scene. What the camera's calibration gives (`Calibration`: the scale and
where the image's top-left corner is in the world) turns pixels into metres; a segment's edges
are the first and last columns (rows) that hold at least half of its widest row (column), so
a stray pixel a closed seam gave it does not widen it. Names come from position (bottom to top,
then left to right: b1, b2, ...), masses from a density; `track` carries names from one look
to the next.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass, replace

import numpy as np

from ..model.bitmap import GROUND_LABEL, LabelBitmap
from ..model.relations import Relations, relations_from_bitmap, relations_of
from ..model.scene import (
    DEFAULT_DENSITY,
    DEFAULT_DEPTH_M,
    DEFAULT_FRICTION,
    DEFAULT_PX_PER_M,
    DEFAULT_TOLERANCE_PX,
    Block,
    Scene,
)  # fmt: skip
from .faces import seam_px as seam_px_of_picture
from .faces import segment_picture

EDGE_SHARE = 0.5  # a column belongs to the block when it holds this share of its tallest column
SNAP_PX = 1.5  # a bottom this close to a top (or to z = 0) rests on it: the camera's pixel grid


@dataclass(frozen=True)
class Calibration:
    """Where a fronto-parallel image sits in the world: pixels map to metres by one scale."""

    px_per_m: float
    x_left: float  # world x of the image's left edge
    z_top: float  # world z of the image's top edge

    def x(self, col: float) -> float:
        return self.x_left + col / self.px_per_m

    def z(self, row: float) -> float:
        return self.z_top - row / self.px_per_m


@dataclass(frozen=True)
class SeenBlock:
    """One segment read as an axis-aligned rectangle (metres), before it has a name. The edges
    are kept, not the sizes, so blocks that share a pixel edge share it exactly."""

    label: int  # its label in the segment image
    x: float
    right: float
    z: float
    top: float
    color: str  # "#rrggbb", the segment's median colour
    area_px: int
    fill: float  # IoU of the segment with its rectangle: well below 1, no upright box

    @property
    def w(self) -> float:
        return self.right - self.x

    @property
    def h(self) -> float:
        return self.top - self.z


def see(rgb: np.ndarray, cal: Calibration) -> tuple[np.ndarray, list[SeenBlock]]:
    """Segment a fronto-parallel picture of a pile (anyone's: `faces`) and read each segment
    as a block."""
    segments = segment_picture(rgb, cal.px_per_m)
    return segments, read_blocks(segments, rgb, cal)


def see_world(rgb: np.ndarray, cal: Calibration,
              look: str = "default") -> tuple[np.ndarray, list[SeenBlock]]:  # fmt: skip
    """What a MuJoCo camera shows, read by the segmenter its look needs: the default look's
    inset faces on black by `see_render`, the cardboard look (a wall, one brown, seams of
    their own) like anyone's picture, by `see`."""
    return see_render(rgb, cal) if look == "default" else see(rgb, cal)


def see_render(rgb: np.ndarray, cal: Calibration) -> tuple[np.ndarray, list[SeenBlock]]:
    """As `see`, for MuJoCo's own render in the default look: its segmenter (`segment`) knows
    that the renderer draws faces inset by half a seam, and undoes it. Never for a picture."""
    from .segment import inset_px, seam_px, segment  # the render's segmenter loads MuJoCo

    segments = segment(rgb, seam_px(cal.px_per_m), inset_px(cal.px_per_m))
    return segments, read_blocks(segments, rgb, cal)


def read_blocks(segments: np.ndarray, rgb: np.ndarray, cal: Calibration) -> list[SeenBlock]:
    """Every segment (label > 0) as a rectangle, in label order."""
    out = []
    for label, (rows, cols) in _pixels_by_label(segments):
        c0, c1 = _span(cols)
        r0, r1 = _span(rows)
        colour = np.median(rgb[rows, cols], axis=0).astype(int)
        inside = int(((rows >= r0) & (rows < r1) & (cols >= c0) & (cols < c1)).sum())
        fill = inside / (rows.size + (c1 - c0) * (r1 - r0) - inside)  # IoU with its rectangle
        edges = (_um(cal.x(c0)), _um(cal.x(c1)), _um(cal.z(r1)), _um(cal.z(r0)))
        out.append(SeenBlock(label, *edges, _hex(colour), rows.size, fill))
    return out


def _pixels_by_label(segments: np.ndarray) -> list[tuple[int, tuple[np.ndarray, np.ndarray]]]:
    """Each label present (> 0), in order, with its pixels' rows and columns in reading order.
    One pass over the image, not one per label (and no SciPy: its import cost a worker 0.3 s
    before it could read a single render)."""
    rows, cols = np.nonzero(segments)
    labels = segments[rows, cols]
    order = np.argsort(labels, kind="stable")  # stable: each label keeps the reading order
    rows, cols, labels = rows[order], cols[order], labels[order]
    present, starts = np.unique(labels, return_index=True)
    ends = np.append(starts[1:], labels.size).astype(int) if present.size else starts
    return [(int(k), (rows[a:b], cols[a:b])) for k, a, b in zip(present, starts, ends, strict=True)]


def _span(index: np.ndarray) -> tuple[int, int]:
    """[first, last + 1) of the indices that occur at least EDGE_SHARE as often as the most."""
    counts = np.bincount(index - index.min())
    full = np.flatnonzero(counts >= EDGE_SHARE * counts.max())
    return int(index.min() + full[0]), int(index.min() + full[-1] + 1)


def _hex(rgb: np.ndarray) -> str:
    return "#" + "".join(f"{int(v):02x}" for v in rgb)


def snapped(blocks: Sequence[SeenBlock], px_per_m: float,
            seam_px: float = SNAP_PX) -> list[SeenBlock]:  # fmt: skip
    """The box prior on rectangles read from pixels: a bottom within `seam_px` of a top below
    (or of z = 0) rests on it, lowest first (scene files reject floating blocks), and blocks
    side by side that overlap by at most `seam_px` meet in the middle of the overlap (a seam
    whose two rims the picture showed unequally)."""
    tol = seam_px / px_per_m
    parent: dict[tuple[str, int], tuple[str, int]] = {}

    def root(k: tuple[str, int]) -> tuple[str, int]:
        while parent.setdefault(k, k) != k:
            k = parent[k]
        return k

    ground = ("ground", 0)
    for b in blocks:  # edges that meet across a seam are one edge of the pile
        if abs(b.z) <= tol:
            parent[root(("bottom", b.label))] = root(ground)
        for o in blocks:
            if o is not b and _overlap(o, b) > 0 and abs(o.top - b.z) <= tol:
                parent[root(("top", o.label))] = root(("bottom", b.label))
    level = _levels(blocks, root, ground, px_per_m)
    out = [replace(b, z=level.get(root(("bottom", b.label)), b.z),
                   top=level.get(root(("top", b.label)), b.top)) for b in blocks]  # fmt: skip
    return sorted(_side_by_side(out, tol), key=lambda s: s.label)


def _levels(blocks: Sequence[SeenBlock], root: Callable[[tuple[str, int]], tuple[str, int]],
            ground: tuple[str, int], px_per_m: float) -> dict[tuple[str, int], float]:  # fmt: skip
    """One height per set of meeting edges: the ground's 0, else their mean on the pixel grid."""
    heights: dict[tuple[str, int], list[float]] = {}
    for b in blocks:
        heights.setdefault(root(("bottom", b.label)), []).append(b.z)
        heights.setdefault(root(("top", b.label)), []).append(b.top)
    level = {k: _um(round(sum(v) / len(v) * px_per_m) / px_per_m) for k, v in heights.items()
             if len(v) > 1}  # fmt: skip
    level[root(ground)] = 0.0
    return level


def _side_by_side(blocks: list[SeenBlock], tol: float) -> list[SeenBlock]:
    out = list(blocks)
    for i in range(len(out)):
        for j in range(len(out)):
            a, b = out[i], out[j]
            rows = min(a.top, b.top) - max(a.z, b.z)
            if i == j or rows <= a.right - b.x or not (a.x < b.x < a.right <= b.x + tol):
                continue
            middle = _um((b.x + a.right) / 2)
            out[i], out[j] = replace(a, right=middle), replace(b, x=middle)
    return out


def _overlap(a: SeenBlock, b: SeenBlock) -> float:
    return min(a.right, b.right) - max(a.x, b.x)


def by_position(blocks: Sequence[SeenBlock], px_per_m: float) -> list[SeenBlock]:
    """Bottom to top, then left to right (bottoms within a pixel count as one course)."""
    return sorted(blocks, key=lambda s: (round(s.z * px_per_m), s.x))


@dataclass(frozen=True)
class SceneSettings:
    """What a picture cannot tell: the pile's depth, the goods' density and the reasoning's
    bitmap (scale, tolerance) and friction."""

    name: str = "perceived"
    density: float = DEFAULT_DENSITY  # kg/m^3
    depth: float = DEFAULT_DEPTH_M
    px_per_m: float = DEFAULT_PX_PER_M
    tolerance_px: int = DEFAULT_TOLERANCE_PX
    friction: float = DEFAULT_FRICTION
    description: str = ""


def as_scene(blocks: Sequence[SeenBlock], names: Sequence[str], settings: SceneSettings,
             masses: dict[str, float] | None = None) -> Scene:  # fmt: skip
    """A Scene of the seen blocks: masses from `masses` by name, else density x volume."""
    masses = masses or {}
    out = []
    for b, name in zip(blocks, names, strict=True):
        mass = masses.get(name, settings.density * b.w * b.h * settings.depth)
        out.append(Block(name, b.x, b.z, b.w, b.h, mass, b.color))
    return Scene(settings.name, tuple(out), settings.depth, settings.px_per_m,
                 settings.tolerance_px, settings.friction, settings.description)  # fmt: skip


def _um(metres: float) -> float:
    return round(metres, 6)  # a micrometre: far below any camera's pixel, above float noise


def relations_of_segments(
    segments: np.ndarray, names: dict[int, str], order: Sequence[str], cal: Calibration,
    masses: dict[str, float], tolerance_px: int, friction: float,
) -> Relations:  # fmt: skip
    """The relations the analyzers read, from the segments' own pixels (named by `names`, in
    the scene order `order`); everything below z = 0 is the ground."""
    labels = np.zeros(segments.shape, np.int32)
    for label, name in names.items():
        labels[segments == label] = order.index(name) + 1
    ppm = cal.px_per_m
    ground = math.floor(cal.z_top * ppm + 0.5)  # rows from here down lie below z = 0
    below = labels[max(ground, 0) :, :]
    below[below == 0] = GROUND_LABEL
    bitmap = LabelBitmap(labels, tuple(order), ppm, cal.x_left, cal.z_top - len(labels) / ppm)
    return relations_from_bitmap(bitmap, {n: masses[n] for n in order}, tolerance_px, friction)


def relations_of_look(
    look: str, segments: np.ndarray, seen: Sequence[SeenBlock], names: dict[int, str],
    order: Sequence[str], cal: Calibration, masses: dict[str, float], tolerance_px: int,
    friction: float,
) -> Relations:  # fmt: skip
    """The relations the analyzers read from a MuJoCo camera in `look`: from the segments' own
    pixels in the default look (its segmenter already made touching faces touch), from the
    rectangles after the box prior (`snapped`) in a look read as anyone's picture, whose seams
    are split by growth, not drawn to the pixel."""
    if look == "default" or not seen:  # (nothing seen: no rectangles to rasterise)
        return relations_of_segments(segments, names, order, cal, masses, tolerance_px, friction)
    ppm = cal.px_per_m
    boxes = {names[s.label]: s for s in snapped(seen, ppm, seam_px_of_picture(ppm))
             if s.label in names}  # fmt: skip
    blocks = tuple(Block(n, boxes[n].x, boxes[n].z, boxes[n].w, boxes[n].h, masses[n],
                         boxes[n].color) for n in order if n in boxes)  # fmt: skip
    scene = Scene("seen", blocks, px_per_m=ppm, tolerance_px=tolerance_px, friction=friction)
    return relations_of(scene)
