"""Contacts in depth: the paper's relations for a pile several rows deep, from its boxes.

A pile in depth has no front bitmap that tells the truth, so its relations are read from the
boxes directly, with the paper's definitions carried into the third axis and put on a pixel
grid of the scene's `px_per_m` in x, y and z alike (`bitmap.grid_of`, the bitmap's own grid in x
and z; `geometry` reads a 2D pile's relations off these contacts):

- lies_on(u, l): u's bottom is 0 to c - 2 pixels above l's top and they share an area in x and
  y. Their contact **patch** is that shared rectangle (x0, x1, y0, y1); on the ground, the whole
  of u's bottom. This is the paper's lies_on with a column of pixels become a column of voxels.
- side contacts: vertical faces that meet within c - 2 pixels, sharing an area: in x (`side_x`,
  keyed (left, right), the shared y-z rectangle) and in y (`side_y`, keyed (front, back), the
  shared x-z rectangle).
- the mass centre of a block is the middle of its box on the grid.

On a 2D pile every block spans the same y, so lies_on and the patches' x spans are exactly the
relations' (`relations_of`: tested on generated piles), and every patch spans the whole depth.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field

import numpy as np

from .bitmap import grid_of
from .relations import lying_on_each, scene_order
from .scene import GROUND, Scene

Rect = tuple[float, float, float, float]  # two spans, metres: (a0, a1, b0, b1)
Box = tuple[float, float, float, float, float, float]  # x0, x1, y0, y1, z0, z1 (metres)


@dataclass(frozen=True)
class Contacts:
    """What the analyzers in depth read about a pile: boxes, centres, and who touches whom."""

    names: tuple[str, ...]  # scene order
    mass: Mapping[str, float]  # kg
    box: Mapping[str, Box]  # on the grid
    centre: Mapping[str, tuple[float, float, float]]  # (x, y, z) of the mass centre
    lies_on: Mapping[str, tuple[str, ...]]  # b -> what b lies on (blocks, then GROUND)
    patch: Mapping[tuple[str, str], Rect]  # (upper, lower) -> (x0, x1, y0, y1)
    side_x: Mapping[tuple[str, str], Rect]  # (left, right) -> (y0, y1, z0, z1)
    side_y: Mapping[tuple[str, str], Rect]  # (front, back) -> (x0, x1, z0, z1)
    tolerance_px: int
    friction: float
    px_per_m: float
    scene: Scene = field(compare=False, repr=False)  # what the contacts are of (qs-front's view)
    # kg each block may weigh (`Scene.mass_ranges`); a block not in it weighs `mass`
    mass_range: Mapping[str, tuple[float, float]] = field(default_factory=dict)
    lies_under: Mapping[str, tuple[str, ...]] = field(init=False)  # b -> blocks lying on b
    order: Mapping[str, int] = field(init=False)

    def __post_init__(self) -> None:
        object.__setattr__(self, "order", scene_order(self.names))
        object.__setattr__(self, "lies_under", lying_on_each(self.names, self.lies_on))


@dataclass(frozen=True)
class _Voxels:
    """A box on the grid: [c0, c1) in x, [j0, j1) in y, [k0, k1) in z, in whole pixels."""

    c0: int
    c1: int
    j0: int
    j1: int
    k0: int
    k1: int


def contacts_of(scene: Scene) -> Contacts:
    """The contacts of any pile, 2D or in depth, from its geometry."""
    g, c = grid_of(scene), scene.tolerance_px
    vox = {b.name: _Voxels(g.col(b.x), g.col(b.right), g.layer(b.y),
                           g.layer(b.y + scene.depth_of(b)), g.row_up(b.z), g.row_up(b.top))
           for b in scene.blocks}  # fmt: skip
    x, y, z = g.x, g.y, g.z
    patch: dict[tuple[str, str], Rect] = {}
    side_x: dict[tuple[str, str], Rect] = {}
    side_y: dict[tuple[str, str], Rect] = {}
    names = scene.names
    for u in names:
        a = vox[u]
        if 0 <= a.k0 - g.ground_k <= c - 2:
            patch[(u, GROUND)] = (x(a.c0), x(a.c1), y(a.j0), y(a.j1))
    edges = np.array([[v.c0, v.c1, v.j0, v.j1, v.k0, v.k1] for v in vox.values()]).reshape(-1, 6)
    for i, j, axis, p0, p1, q0, q1 in _touching(edges, c):
        p, n = names[i], names[j]
        if axis == 2:  # p rests on n: the x-y rectangle they share
            patch[(p, n)] = (x(p0), x(p1), y(q0), y(q1))
        elif axis == 0:  # n stands right of p: the y-z one
            side_x[(p, n)] = (y(p0), y(p1), z(q0), z(q1))
        else:  # n stands behind p: the x-z one
            side_y[(p, n)] = (x(p0), x(p1), z(q0), z(q1))
    order = scene_order(names)
    below: dict[str, list[str]] = {n: [] for n in names}
    for up, lo in patch:
        below[up].append(lo)
    lies_on = {n: tuple(sorted(below[n], key=order.__getitem__)) for n in names}
    return Contacts(
        names=names,
        mass={b.name: float(b.mass) for b in scene.blocks},
        box={n: (x(v.c0), x(v.c1), y(v.j0), y(v.j1), z(v.k0), z(v.k1)) for n, v in vox.items()},
        centre={
            n: (x((v.c0 + v.c1) / 2), y((v.j0 + v.j1) / 2), z((v.k0 + v.k1) / 2))
            for n, v in vox.items()
        },
        lies_on=lies_on,
        patch=dict(sorted(patch.items())),
        side_x=dict(sorted(side_x.items())),
        side_y=dict(sorted(side_y.items())),
        tolerance_px=c,
        friction=scene.friction,
        px_per_m=scene.px_per_m,
        scene=scene,
        mass_range=scene.mass_ranges(),
    )


def _touching(edges: np.ndarray, c: int) -> list[tuple[int, ...]]:
    """Every pair of boxes (their pixel edges c0, c1, j0, j1, k0, k1 as rows) whose faces meet
    across 0 to c - 2 pixels, sharing an area: (i, j, axis, the shared pixel ranges of the other
    two axes), axis 2 when i rests on j, 0 when j stands right of i, 1 when j stands behind i;
    in the order of i, then j, then the axis. All pairs at once (a 240-box wall has 28 680)."""
    lo = np.maximum(edges[:, None, 0::2], edges[None, :, 0::2])  # (n, n, 3): x, y, z
    hi = np.minimum(edges[:, None, 1::2], edges[None, :, 1::2])
    shared = lo < hi
    out: list[tuple[int, ...]] = []
    for axis in (0, 1, 2):
        near, far = edges[:, 2 * axis + 1], edges[:, 2 * axis]  # i's far face, j's near one
        gap = far[None, :] - near[:, None] if axis < 2 else far[:, None] - near[None, :]
        others = [k for k in (0, 1, 2) if k != axis]
        meet = (gap >= 0) & (gap <= c - 2) & shared[:, :, others[0]] & shared[:, :, others[1]]
        np.fill_diagonal(meet, False)
        i, j = np.nonzero(meet)
        a, b = others
        spans = np.stack([lo[i, j, a], hi[i, j, a], lo[i, j, b], hi[i, j, b]], axis=1)
        out += [(i0, j0, axis, *span) for i0, j0, span in
                zip(i.tolist(), j.tolist(), spans.tolist(), strict=True)]  # fmt: skip
    return out
