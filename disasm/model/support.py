"""The geometric questions QS asks, on a 2D pile and on a pile in depth.

Alg. 1-3 ask three things of the geometry: the pivot points of a border (FALL lines 9, 21),
whether a mass centre lies between them (lines 10, 22), and whether a block and what lies on it
protrude beyond its supports from one side (CHECK line 6, and line 22's counterbalance, R6).
On a 2D pile (`Relations`) these are intervals of x and the comparisons are the paper's,
verbatim. On a pile in depth (`contacts.Contacts`) the same questions are asked on the ground
plane (docs/algorithms.md, "QS in depth"):

- the pivots of a border are the convex hull of its contact patches (a `Hull`);
- "between the pivot points" is strictly inside that hull (R3: a centre on its edge falls);
- a projection (of LU_b, LO_b) is the convex hull of the blocks' footprints; the ground's is
  the whole plane;
- "entirely beyond it from one side" is: beyond one edge of the hull, closed (R5), i.e. the
  centre and every corner of the load's projection on the outer side of one edge's line. On a
  line this is the paper's left or right; on the plane a side is an edge.
"""

from __future__ import annotations

from collections.abc import Collection, Iterable
from dataclasses import dataclass

from . import relations as flat
from .contacts import Contacts
from .relations import Relations, Span
from .scene import GROUND

Point2 = tuple[float, float]
Point = float | Point2  # a mass centre: its x (2D), or its ground projection (in depth)


@dataclass(frozen=True)
class Hull:
    """A convex polygon on the ground plane, counter-clockwise; no vertices: the whole plane
    (the ground's projection)."""

    vertices: tuple[Point2, ...]

    def edges(self) -> Iterable[tuple[Point2, Point2]]:
        v = self.vertices
        return zip(v, v[1:] + v[:1], strict=True)


Support = Span | Hull
EVERYWHERE = Hull(())


def pivots(rel: Relations | Contacts, uppers: Collection[str],
           lowers: Collection[str]) -> Support | None:  # fmt: skip
    """The pivot points of the border between `uppers` resting on `lowers` (None: no border)."""
    if isinstance(rel, Relations):
        return flat.pivots(rel, uppers, lowers)
    corners = [(x, y) for u in uppers for low in rel.lies_on[u] if low in lowers
               for x0, x1, y0, y1 in [rel.patch[(u, low)]]
               for x, y in ((x0, y0), (x1, y0), (x1, y1), (x0, y1))]  # fmt: skip
    return hull(corners) if corners else None


def projection(rel: Relations | Contacts, blocks: Iterable[str]) -> Support:
    """Where the blocks stand over the ground: their extent (2D) or their footprints' hull."""
    if isinstance(rel, Relations):
        return flat.projection(rel, blocks)
    corners: list[Point2] = []
    for b in blocks:
        if b == GROUND:
            return EVERYWHERE
        x0, x1, y0, y1, _, _ = rel.box[b]
        corners += [(x0, y0), (x1, y0), (x1, y1), (x0, y1)]
    return hull(corners)


def own_centre(rel: Relations | Contacts, b: str) -> Point:
    if isinstance(rel, Relations):
        return rel.centre[b]
    x, y, _ = rel.centre[b]
    return (x, y)


def mass_centre(rel: Relations | Contacts, blocks: Iterable[str]) -> Point:
    """The mass-weighted mean of the members' centres."""
    if isinstance(rel, Relations):
        return flat.mass_centre(rel, blocks)
    total = mx = my = 0.0
    for b in blocks:
        m, (x, y, _) = rel.mass[b], rel.centre[b]
        total, mx, my = total + m, mx + m * x, my + m * y
    return (mx / total, my / total)


def between(support: Support, point: Point) -> bool:
    """FALL lines 10 and 22: strictly between the pivot points (R3)."""
    if isinstance(support, Hull):
        assert isinstance(point, tuple)
        return bool(support.vertices) and all(_cross(a, b, point) > 0 for a, b in support.edges())
    assert isinstance(point, float)
    return support[0] < point < support[1]


def protrudes(support: Support, point: Point, load: Support | None) -> str | None:
    """CHECK line 6 (R5) and line 22's counterbalance (R6): the side of `support` beyond which
    `point` and all of `load` (None: no load) lie, closed; None when there is none. On a line
    the side is "left" or "right", on the plane an edge of the hull."""
    if isinstance(support, Hull):
        assert isinstance(point, tuple) and (load is None or isinstance(load, Hull))
        corners = load.vertices if load is not None else ()
        for a, b in support.edges():
            if _cross(a, b, point) <= 0 and all(_cross(a, b, c) <= 0 for c in corners):
                return f"the edge {_pt(a)}-{_pt(b)}"
        return None
    assert isinstance(point, float) and (load is None or not isinstance(load, Hull))
    left, right = support
    lo_left, lo_right = load if load is not None else (right, left)
    if point <= left and lo_right <= left:
        return "left"
    if point >= right and lo_left >= right:
        return "right"
    return None


def hull(points: Iterable[Point2]) -> Hull:
    """The convex hull, counter-clockwise (Andrew's monotone chain), collinear points dropped."""
    pts = sorted(set(points))
    if len(pts) < 3:
        return Hull(tuple(pts))

    def half(seq: list[Point2]) -> list[Point2]:
        out: list[Point2] = []
        for p in seq:
            while len(out) >= 2 and _cross(out[-2], out[-1], p) <= 0:
                out.pop()
            out.append(p)
        return out[:-1]

    return Hull(tuple(half(pts) + half(pts[::-1])))


def shown_support(support: Support | None) -> str:
    """A support in a trace line, as the paper's spans are shown: [left, right]."""
    if support is None:
        return "(no border)"
    if isinstance(support, Hull):
        return "the whole ground" if not support.vertices else " ".join(map(_pt, support.vertices))
    return f"[{support[0]:.3f}, {support[1]:.3f}]"


def shown_point(point: Point) -> str:
    return f"{point:.3f}" if isinstance(point, float) else _pt(point)


def _cross(a: Point2, b: Point2, p: Point2) -> float:
    """> 0 when p is left of the line a -> b (inside a counter-clockwise hull)."""
    return (b[0] - a[0]) * (p[1] - a[1]) - (b[1] - a[1]) * (p[0] - a[0])


def _pt(p: Point2) -> str:
    return f"({p[0]:.3f}, {p[1]:.3f})"
