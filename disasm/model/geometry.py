"""The paper's relations computed from the boxes themselves, without drawing the bitmap.

`relations_of` reads a scene given as geometry here; `relations.relations_from_bitmap` stays for
what a camera saw. Both must give the same relations, so the geometry is put on the pixel grid
the bitmap would have (`bitmap.grid_of`: the same origin, the same rounding of every edge to
the nearest pixel edge), and each relation is then the bitmap's definition worked out for two
rectangles of pixels instead of read pixel by pixel:

- lies_on(u, l): in a column they share, a pixel of u is d rows above one of l, 0 < d < c. For
  rectangles the smallest such d is the gap between u's bottom edge and l's top edge plus one,
  so: they share a column and that gap is 0 to c - 2 pixels. No third block can stand in such
  a gap, since every block spans at least c pixels (the scene's check). The ground is every
  row below z = 0, across every column.
- border(u, l): the columns they share; left_p, right_p are its outer pixel edges.
- centre, centre_z: the centroid of the block's pixels, i.e. the middle of its rectangle on the
  grid; extent, height: the rectangle's pixel edges.
- beside(a, b): in a row they share, a pixel of b is 0 < d < c columns right of one of a, with
  only empty pixels between (which the c-pixel minimum again guarantees); its z span is the
  rows they share.

Every comparison is in whole pixels, so the relations are exactly the bitmap's (a property test
compares them on hundreds of piles), at a few microseconds per block pair instead of a raster.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

from .bitmap import Grid, grid_of
from .relations import Relations, Span, scene_order
from .scene import GROUND, Scene


@dataclass(frozen=True)
class _Cells:
    """A block's rectangle on the grid: columns [c0, c1), rows [k0, k1) counted upwards from
    the grid's bottom edge."""

    c0: int
    c1: int
    k0: int
    k1: int


def relations_of_geometry(scene: Scene) -> Relations:
    """The relations of a 2D scene's exact bitmap, computed from its rectangles."""
    grid = grid_of(scene)
    cells = {b.name: _cells(grid, b.x, b.right, b.z, b.top) for b in scene.blocks}
    c = scene.tolerance_px
    border: dict[tuple[str, str], Span] = {}
    beside: dict[tuple[str, str], Span] = {}
    names = scene.names
    for i, u in enumerate(names):
        a = cells[u]
        if 0 <= a.k0 - grid.ground_k <= c - 2:
            border[(u, GROUND)] = (grid.x(a.c0), grid.x(a.c1))
        for low in names[i + 1 :]:
            b = cells[low]
            _vertical(border, u, a, low, b, grid, c)
            _vertical(border, low, b, u, a, grid, c)
            _sideways(beside, u, a, low, b, grid, c)
            _sideways(beside, low, b, u, a, grid, c)
    order = scene_order(names)
    lies_on = {n: tuple(sorted((lo for (up, lo) in border if up == n), key=order.__getitem__))
               for n in names}  # fmt: skip
    return Relations(
        names=names,
        mass={b.name: float(b.mass) for b in scene.blocks},
        # the centroid as the bitmap computes it: the mean pixel index, plus half a pixel
        centre={n: grid.x((k.c0 + k.c1 - 1) / 2 + 0.5) for n, k in cells.items()},
        extent={n: (grid.x(k.c0), grid.x(k.c1)) for n, k in cells.items()},
        lies_on=lies_on,
        border=dict(sorted(border.items())),
        tolerance_px=c,
        height={n: (grid.z(k.k0), grid.z(k.k1)) for n, k in cells.items()},
        centre_z={n: grid.z((k.k0 + k.k1 - 1) / 2 + 0.5) for n, k in cells.items()},
        beside=dict(sorted(beside.items(), key=lambda kv: _label_order(kv[0], names))),
        friction=scene.friction,
        px_per_m=scene.px_per_m,
    )


def _cells(grid: Grid, x0: float, x1: float, z0: float, z1: float) -> _Cells:
    return _Cells(grid.col(x0), grid.col(x1), grid.row_up(z0), grid.row_up(z1))


def _vertical(border: dict[tuple[str, str], Span], u: str, a: _Cells, low: str, b: _Cells,
              grid: Grid, c: int) -> None:  # fmt: skip
    """lies_on(u, low) and its border, if u rests on low within c."""
    first, last = max(a.c0, b.c0), min(a.c1, b.c1)
    if first < last and 0 <= a.k0 - b.k1 <= c - 2:
        border[(u, low)] = (grid.x(first), grid.x(last))


def _sideways(beside: dict[tuple[str, str], Span], left: str, a: _Cells, right: str, b: _Cells,
              grid: Grid, c: int) -> None:  # fmt: skip
    """beside(left, right) and the z span of the rows they share, if right is within c of
    left's right side."""
    bottom, top = max(a.k0, b.k0), min(a.k1, b.k1)
    if bottom < top and 0 <= b.c0 - a.c1 <= c - 2:
        beside[(left, right)] = (grid.z(bottom), grid.z(top))


def _label_order(pair: tuple[str, str], names: Sequence[str]) -> tuple[int, int]:
    """The bitmap lists side contacts by label pair, and a block's label is its scene index."""
    return names.index(pair[0]), names.index(pair[1])
