"""The 2D picture of the pile that the reasoning reads: one integer label per pixel.

Row 0 is the top row (image convention), so a bitmap segmented from a camera image drops in
unchanged. Label 0 is empty space, `GROUND_LABEL` the floor, and k + 1 the block `names[k]`.
"""

from __future__ import annotations

import math
from collections.abc import Iterable
from dataclasses import dataclass

import numpy as np

from ..errors import InputError, Problem
from .scene import MAX_BITMAP_PIXELS, Scene

EMPTY_LABEL = 0
GROUND_LABEL = -1
MARGIN_EXTRA_PX = 2  # empty border beyond the tolerance, so no relation touches the edge


@dataclass(frozen=True, eq=False)
class LabelBitmap:
    """Labels plus the pixel grid's placement in the world (metres)."""

    labels: np.ndarray  # (rows, cols) int32
    names: tuple[str, ...]  # block of label k + 1
    px_per_m: float
    x0: float  # world x of the left edge of column 0
    z0: float  # world z of the bottom edge of the last row

    @property
    def shape(self) -> tuple[int, int]:
        h, w = self.labels.shape
        return h, w

    def col_to_x(self, col: float) -> float:
        """World x of a column *edge* (col may be fractional: col + 0.5 is a pixel centre)."""
        return self.x0 + col / self.px_per_m

    def row_to_z(self, row: float) -> float:
        """World z of a row *edge*, counting rows from the top."""
        return self.z0 + (self.labels.shape[0] - row) / self.px_per_m


def _edge(value_m: float, origin_m: float, px_per_m: float) -> int:
    # Round to the nearest pixel edge, halves up, so blocks that touch share an edge exactly.
    return math.floor((value_m - origin_m) * px_per_m + 0.5)


@dataclass(frozen=True)
class Grid:
    """The pixel grid of a scene's exact bitmap: where its edges fall, without the pixels.
    Columns count from the left, rows (`k`) upwards from the bitmap's bottom edge; for a pile
    in depth, layers (`j`) from the front, on the same scale (`contacts`)."""

    px_per_m: float
    x0: float  # world x of the left edge of column 0
    z0: float  # world z of the bottom edge
    cols: int
    rows: int
    ground_k: int  # the ground's top edge: the rows below it are the floor (z < 0)
    y0: float = 0.0  # world y of the front edge of layer 0

    def col(self, x: float) -> int:
        """The pixel edge nearest to world x."""
        return _edge(x, self.x0, self.px_per_m)

    def row_up(self, z: float) -> int:
        """The pixel edge nearest to world z, counted upwards."""
        return _edge(z, self.z0, self.px_per_m)

    def layer(self, y: float) -> int:
        """The pixel edge nearest to world y, counted from the front."""
        return _edge(y, self.y0, self.px_per_m)

    def y(self, j: float) -> float:
        return self.y0 + j / self.px_per_m

    def x(self, col: float) -> float:
        """World x of a column edge, as `LabelBitmap.col_to_x`."""
        return self.x0 + col / self.px_per_m

    def z(self, k: float) -> float:
        """World z of an edge `k` rows up, as `LabelBitmap.row_to_z` of row `rows - k`."""
        return self.z0 + k / self.px_per_m


def grid_of(scene: Scene) -> Grid:
    """The grid `rasterize` draws the scene on: a margin of c + 2 px around the blocks (and,
    in y, in front of the nearest)."""
    ppm = scene.px_per_m
    margin = scene.tolerance_px + MARGIN_EXTRA_PX
    x0 = min(b.x for b in scene.blocks) - margin / ppm
    z0 = -margin / ppm
    cols = _edge(max(b.right for b in scene.blocks), x0, ppm) + margin
    rows = _edge(max(b.top for b in scene.blocks), z0, ppm) + margin
    y0 = min(b.y for b in scene.blocks) - margin / ppm
    return Grid(ppm, x0, z0, cols, rows, margin, y0)


def rasterize(scene: Scene) -> LabelBitmap:
    """The exact bitmap of a scene: each block fills the pixels whose centres it covers."""
    g = grid_of(scene)
    labels = _painted(scene, g, range(len(scene.blocks)))
    return LabelBitmap(labels=labels, names=scene.names, px_per_m=g.px_per_m, x0=g.x0, z0=g.z0)


def rasterize_front(scene: Scene) -> LabelBitmap:
    """What the front camera of a pile in depth shows, as a bitmap: each block's front face,
    the nearest face winning where faces overlap (drawn farthest first). A block no pixel of
    which is seen is not in it (`names` holds the seen ones, in scene order). A 2D pile's is
    its `rasterize`."""
    g = grid_of(scene)
    # a stable sort: blocks at one depth keep the scene order
    labels = _painted(scene, g, sorted(range(len(scene.blocks)), key=lambda k: -scene.blocks[k].y))
    seen = [k for k in range(len(scene.blocks)) if (labels == k + 1).any()]
    # label -> its label among the seen blocks; the ground's -1 indexes the last entry
    relabel = np.full(len(scene.blocks) + 2, EMPTY_LABEL, dtype=np.int32)
    relabel[-1] = GROUND_LABEL
    for new, k in enumerate(seen):
        relabel[k + 1] = new + 1
    names = tuple(scene.blocks[k].name for k in seen)
    return LabelBitmap(relabel[labels], names, g.px_per_m, g.x0, g.z0)


def _painted(scene: Scene, g: Grid, order: Iterable[int]) -> np.ndarray:
    """The ground below z = 0 and block k (label k + 1) in the pixels it covers, in `order`:
    a later block paints over an earlier one."""
    rows = g.rows
    if rows * g.cols > MAX_BITMAP_PIXELS:  # checked before allocating (a pile in depth's front
        # view at 100 000 px/m asked for 12 GiB); a 2D scene's own check says it first
        why = (f"its bitmap would be {g.cols:,} × {rows:,} px; lower px_per_m (at most "
               f"{MAX_BITMAP_PIXELS:,} pixels)")  # fmt: skip
        raise InputError([Problem(scene.where(), "px_per_m", why)])
    labels = np.zeros((rows, g.cols), dtype=np.int32)
    labels[rows - g.ground_k :, :] = GROUND_LABEL
    for k in order:
        b = scene.blocks[k]
        labels[rows - g.row_up(b.top) : rows - g.row_up(b.z), g.col(b.x) : g.col(b.right)] = k + 1
    return labels
