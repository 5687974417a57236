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
    for i, u in enumerate(names):
        a = vox[u]
        if 0 <= a.k0 - g.ground_k <= c - 2:
            patch[(u, GROUND)] = (x(a.c0), x(a.c1), y(a.j0), y(a.j1))
        for other in names[i + 1 :]:
            b = vox[other]
            xs = _shared((a.c0, a.c1), (b.c0, b.c1))
            ys = _shared((a.j0, a.j1), (b.j0, b.j1))
            zs = _shared((a.k0, a.k1), (b.k0, b.k1))
            for p, q, n, m in ((u, a, other, b), (other, b, u, a)):
                if xs and ys and 0 <= q.k0 - m.k1 <= c - 2:  # p rests on n
                    patch[(p, n)] = (x(xs[0]), x(xs[1]), y(ys[0]), y(ys[1]))
                if ys and zs and 0 <= m.c0 - q.c1 <= c - 2:  # n stands right of p
                    side_x[(p, n)] = (y(ys[0]), y(ys[1]), z(zs[0]), z(zs[1]))
                if xs and zs and 0 <= m.j0 - q.j1 <= c - 2:  # n stands behind p
                    side_y[(p, n)] = (x(xs[0]), x(xs[1]), z(zs[0]), z(zs[1]))
    order = scene_order(names)
    lies_on = {n: tuple(sorted((lo for (up, lo) in patch if up == n), key=order.__getitem__))
               for n in names}  # fmt: skip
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
    )


def _shared(a: tuple[int, int], b: tuple[int, int]) -> tuple[int, int] | None:
    """The pixels two ranges share, or None when they share none."""
    lo, hi = max(a[0], b[0]), min(a[1], b[1])
    return (lo, hi) if lo < hi else None
