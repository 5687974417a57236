"""The paper's relations, read off a label bitmap: lies_on, borders, pivot points, mass centres.

Definitions (paper, Sect. "Assumptions and Representation"):
- lies_on(b1, b2): b1 != b2 and some pixel p1 of b1 and p2 of b2 share a column with p2 below
  p1 by fewer than c rows (rows grow downwards): y(p1) < y(p2) < y(p1) + c. c = 2 means
  touching pixels; c > 2 absorbs contour errors.
- left_p(b1, b2) / right_p(b1, b2): leftmost / rightmost pixel of the border between b1 and b2,
  i.e. of the columns in which the lies_on condition holds. For sets of blocks treated as one
  object the border is the union of the pairwise borders (exactly what the union of their
  pixels gives). Pivot points are reported at pixel *edges* (left edge of the leftmost border
  pixel, right edge of the rightmost), so a block resting exactly on another gets exactly the
  shared span.
- Mass centre of a block: the centroid of its pixels (mass is uniformly distributed); of a set
  of blocks: the mass-weighted mean of its members' centres (masses come from the scene).

Beyond the paper, for the statics analyzer: each block's vertical extent and centroid height,
and *side* contacts (`beside`), read like lies_on but along rows: a pixel of one block has a
pixel of another fewer than c columns to its right, with only empty pixels between.

The ground is a support that never falls: it has no mass, no centre, and an unbounded extent.
"""

from __future__ import annotations

import math
from collections.abc import Collection, Iterable, Mapping
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Protocol

import numpy as np

from ..errors import InputError, Problem
from .bitmap import EMPTY_LABEL, GROUND_LABEL, LabelBitmap, rasterize, rasterize_front
from .scene import DEFAULT_FRICTION, GROUND, Scene

if TYPE_CHECKING:
    from .contacts import Contacts

Span = tuple[float, float]  # (left, right) in metres


@dataclass(frozen=True)
class Relations:
    """Everything the analyzers read about a pile; built once from a bitmap."""

    names: tuple[str, ...]  # scene order
    mass: Mapping[str, float]  # kg
    centre: Mapping[str, float]  # x of the mass centre, m
    extent: Mapping[str, Span]  # horizontal projection of the block's pixels, m
    lies_on: Mapping[str, tuple[str, ...]]  # b -> what b lies on (blocks or GROUND)
    border: Mapping[tuple[str, str], Span]  # (upper, lower) -> (left_p, right_p), m
    tolerance_px: int
    height: Mapping[str, Span] = field(default_factory=dict)  # (bottom, top) of the pixels, m
    centre_z: Mapping[str, float] = field(default_factory=dict)  # height of the mass centre, m
    beside: Mapping[tuple[str, str], Span] = field(default_factory=dict)  # (left, right) -> z span
    friction: float = DEFAULT_FRICTION  # Coulomb coefficient between blocks (the scene's)
    px_per_m: float = 0.0  # the bitmap's resolution (0: unknown)
    # kg each block may weigh (`Scene.mass_ranges`); a block not in it weighs `mass`
    mass_range: Mapping[str, tuple[float, float]] = field(default_factory=dict)
    # the scene they are of, where they were computed from one (the `sim` analyzer's pile)
    scene: Scene | None = field(default=None, compare=False, repr=False)
    lies_under: Mapping[str, tuple[str, ...]] = field(init=False)  # b -> blocks lying on b
    order: Mapping[str, int] = field(init=False)

    def __post_init__(self) -> None:
        object.__setattr__(self, "order", scene_order(self.names))
        object.__setattr__(self, "lies_under", lying_on_each(self.names, self.lies_on))

    def pairs(self) -> list[tuple[str, str]]:
        """Every lies_on(upper, lower) pair, in scene order."""
        return [(u, low) for u in self.names for low in self.lies_on[u]]


def relations_from_bitmap(
    bitmap: LabelBitmap,
    masses: Mapping[str, float],
    tolerance_px: int,
    friction: float = DEFAULT_FRICTION,
    mass_range: Mapping[str, tuple[float, float]] | None = None,
) -> Relations:
    """Compute lies_on, borders, extents and centres from a label bitmap (exact or perceived)."""
    names = bitmap.names
    centre, extent = _block_columns(bitmap)
    centre_z, height = _block_rows(bitmap)

    def name(label: int) -> str:
        return GROUND if label == GROUND_LABEL else names[label - 1]

    spans = _border_columns(bitmap.labels, tolerance_px)
    border = {
        (name(u), name(lo)): (bitmap.col_to_x(a), bitmap.col_to_x(b + 1))
        for (u, lo), (a, b) in spans.items()
    }
    order = scene_order(names)
    below = {n: [lo for (u, lo) in border if u == n] for n in names}
    lies_on = {n: sorted(v, key=order.__getitem__) for n, v in below.items()}
    return Relations(
        names=names,
        mass={n: float(masses[n]) for n in names},
        centre=centre,
        extent=extent,
        lies_on={n: tuple(v) for n, v in lies_on.items()},
        border=dict(sorted(border.items())),
        tolerance_px=tolerance_px,
        height=height,
        centre_z=centre_z,
        beside=_side_contacts(bitmap, tolerance_px),
        friction=friction,
        px_per_m=bitmap.px_per_m,
        mass_range={n: r for n, r in (mass_range or {}).items() if n in names},
    )


def _border_columns(
    labels: np.ndarray, tolerance_px: int
) -> dict[tuple[int, int], tuple[int, int]]:
    """(upper, lower) label pairs in lies_on, with the first and last column of their border.

    A pixel of `upper` lies on a pixel of `lower` when it is d rows above it, 0 < d < c.
    """
    spans: dict[tuple[int, int], tuple[int, int]] = {}
    for d in range(1, tolerance_px):
        upper, lower = labels[:-d], labels[d:]
        hit = (upper > 0) & (lower != EMPTY_LABEL) & (upper != lower)
        for key, (a, b) in _first_last(upper[hit], lower[hit], np.nonzero(hit)[1]).items():
            old = spans.get(key, (a, b))
            spans[key] = (min(old[0], a), max(old[1], b))
    return spans


def _side_contacts(bitmap: LabelBitmap, tolerance_px: int) -> dict[tuple[str, str], Span]:
    """(left, right) block pairs touching side by side, with the z span of the touching rows."""
    labels = bitmap.labels
    rows_of: dict[tuple[int, int], tuple[int, int]] = {}
    for d in range(1, tolerance_px):
        left, right = labels[:, :-d], labels[:, d:]
        hit = (left > 0) & (right > 0) & (left != right)
        for k in range(1, d):  # only empty pixels in between: no contact through a third block
            hit &= labels[:, k : labels.shape[1] - d + k] == EMPTY_LABEL
        for (a, b), span in _first_last(left[hit], right[hit], np.nonzero(hit)[0]).items():
            old = rows_of.get((a, b), span)
            rows_of[(a, b)] = (min(old[0], span[0]), max(old[1], span[1]))
    names = bitmap.names
    return {
        (names[a - 1], names[b - 1]): (bitmap.row_to_z(last + 1), bitmap.row_to_z(first))
        for (a, b), (first, last) in sorted(rows_of.items())
    }


def _first_last(
    a: np.ndarray, b: np.ndarray, where: np.ndarray
) -> dict[tuple[int, int], tuple[int, int]]:
    """For each (a, b) label pair, the least and greatest `where` it occurs at."""
    if not a.size:
        return {}
    keys, inverse = np.unique(np.stack([a, b], axis=1), axis=0, return_inverse=True)
    first = np.full(len(keys), np.iinfo(np.int64).max)
    last = np.full(len(keys), -1)
    np.minimum.at(first, inverse.ravel(), where)
    np.maximum.at(last, inverse.ravel(), where)
    return {
        (u, v): (f, g)
        for (u, v), f, g in zip(keys.tolist(), first.tolist(), last.tolist(), strict=True)
    }


def lying_on_each(
    names: tuple[str, ...], lies_on: Mapping[str, tuple[str, ...]]
) -> dict[str, tuple[str, ...]]:
    """lies_on turned round: each block (and the ground) -> the blocks lying on it."""
    above: dict[str, list[str]] = {n: [] for n in (*names, GROUND)}
    for upper in names:
        for lower in lies_on[upper]:
            above[lower].append(upper)
    return {n: tuple(v) for n, v in above.items()}


def scene_order(names: tuple[str, ...]) -> dict[str, int]:
    """Position of each block in the scene; the ground comes last."""
    return {**{n: i for i, n in enumerate(names)}, GROUND: len(names)}


def _pixel_spread(bitmap: LabelBitmap, axis: int) -> dict[str, tuple[float, int, int]]:
    """Per block: the centroid (in pixels) and first and last index of its pixels along an
    axis (0: rows, from the top; 1: columns)."""
    out: dict[str, tuple[float, int, int]] = {}
    index = np.arange(bitmap.labels.shape[axis])
    for k, name in enumerate(bitmap.names):
        count = (bitmap.labels == k + 1).sum(axis=1 - axis)
        present = np.flatnonzero(count)
        if present.size == 0:
            raise ValueError(f"block '{name}' has no pixels in the bitmap")
        out[name] = (float((count * index).sum() / count.sum()), present[0], present[-1])
    return out


def _block_columns(bitmap: LabelBitmap) -> tuple[dict[str, float], dict[str, Span]]:
    """Per block: centroid abscissa and horizontal extent of its pixels."""
    spread = _pixel_spread(bitmap, 1)
    centre = {n: bitmap.col_to_x(c + 0.5) for n, (c, _, _) in spread.items()}
    extent = {n: (bitmap.col_to_x(a), bitmap.col_to_x(b + 1)) for n, (_, a, b) in spread.items()}
    return centre, extent


def _block_rows(bitmap: LabelBitmap) -> tuple[dict[str, float], dict[str, Span]]:
    """Per block: centroid height and vertical extent (bottom, top) of its pixels."""
    spread = _pixel_spread(bitmap, 0)
    centre = {n: bitmap.row_to_z(c + 0.5) for n, (c, _, _) in spread.items()}
    height = {n: (bitmap.row_to_z(b + 1), bitmap.row_to_z(a)) for n, (_, a, b) in spread.items()}
    return centre, height


def relations_of(scene: Scene) -> Relations:
    """Relations of a scene's exact bitmap, computed from its geometry (`geometry`: the same
    relations as `relations_from_bitmap(rasterize(scene))`, without drawing it)."""
    from .geometry import relations_of_geometry  # it builds on this module's Relations

    if scene.in_depth:
        why = (
            "a pile several rows deep (blocks with y or d) has no 2D relations; its "
            "contacts (contacts_of) are what plan, evaluate --geometry and simulate read "
            "(docs/depth.md)"
        )
        raise InputError([Problem(scene.where(), "", why)])
    return relations_of_geometry(scene)


def relations_of_front(scene: Scene) -> Relations:
    """The relations the front view of a pile (in depth or not) shows: of the blocks seen,
    read from `bitmap.rasterize_front` (the nearest face wins; a 2D pile's is its bitmap)."""
    bitmap = rasterize_front(scene)
    masses = {b.name: b.mass for b in scene.blocks if b.name in bitmap.names}
    return relations_from_bitmap(bitmap, masses, scene.tolerance_px, scene.friction,
                                 scene.mass_ranges())  # fmt: skip


def relations_of_bitmap(scene: Scene) -> Relations:
    """Relations of a scene's exact bitmap, read pixel by pixel (what `relations_of` must equal;
    the figures and the benchmark's ratio use it)."""
    masses = {b.name: b.mass for b in scene.blocks}
    return relations_from_bitmap(rasterize(scene), masses, scene.tolerance_px, scene.friction,
                                 scene.mass_ranges())  # fmt: skip


# ----------------------------------------------------------------------------- a pile view


@dataclass(frozen=True)
class Pile:
    """The blocks still in the pile, with the relations of the full bitmap.

    Removing a block removes its pixels; the relations among the remaining blocks are those of
    the full bitmap restricted to them (identical to re-reading the reduced bitmap, since a
    lies_on pair needs no pixels of a third block and every block spans at least c pixels).
    """

    relations: Relations | Contacts
    present: frozenset[str]

    @staticmethod
    def of(relations: Relations | Contacts) -> Pile:
        return Pile(relations, frozenset(relations.names))

    def without(self, blocks: Iterable[str]) -> Pile:
        return Pile(self.relations, self.present - frozenset(blocks))

    @property
    def flat(self) -> Relations:
        """The pile's 2D relations, for what reasons on 2D piles only; a pile in depth (its
        relations are `contacts.Contacts`) is refused in one line."""
        if not isinstance(self.relations, Relations):
            why = ("this analyzer or planner reasons on 2D piles only; for a pile several rows "
                   "deep use qs, qs+, lp or lp-nominal (docs/depth.md)")  # fmt: skip
            raise InputError([Problem("analyzer", "", why)])
        return self.relations

    def ordered(self, blocks: Iterable[str]) -> list[str]:
        """Blocks in scene order (the ground last): the one order every algorithm iterates in."""
        return sorted(blocks, key=self.relations.order.__getitem__)


class Stacked(Protocol):
    """Who lies on whom: what `under`, `on` and `above_star` read (2D relations, or contacts in
    depth)."""

    @property
    def lies_on(self) -> Mapping[str, tuple[str, ...]]: ...

    @property
    def lies_under(self) -> Mapping[str, tuple[str, ...]]: ...


def under(rel: Stacked, b: str, alive: Collection[str]) -> list[str]:
    """Blocks (and the ground) that b lies on, among `alive`."""
    return [x for x in rel.lies_on[b] if x == GROUND or x in alive]


def on(rel: Stacked, b: str, alive: Collection[str]) -> list[str]:
    """Blocks lying on b, among `alive`."""
    return [x for x in rel.lies_under[b] if x in alive]


def above_star(rel: Stacked, b: str, alive: Collection[str]) -> set[str]:
    """lies_on*(., b): blocks lying on b directly or through other alive blocks."""
    seen: set[str] = set()
    stack = [b]
    while stack:
        for x in on(rel, stack.pop(), alive):
            if x not in seen:
                seen.add(x)
                stack.append(x)
    return seen


def pivots(rel: Relations, uppers: Collection[str], lowers: Collection[str]) -> Span | None:
    """(left_p, right_p) of the border between the union of `uppers` resting on `lowers`."""
    left, right = math.inf, -math.inf
    for u in uppers:
        for low in rel.lies_on[u]:
            if low in lowers:
                a, b = rel.border[(u, low)]
                left, right = min(left, a), max(right, b)
    return (left, right) if left <= right else None


def mass_centre(rel: Relations, blocks: Iterable[str]) -> float:
    """Mass-weighted mean of the members' centre abscissas."""
    total = moment = 0.0
    for b in blocks:
        total += rel.mass[b]
        moment += rel.mass[b] * rel.centre[b]
    return moment / total


def projection(rel: Relations, blocks: Iterable[str]) -> Span:
    """Horizontal extent of the union of the blocks' pixels; the ground reaches everywhere."""
    left, right = math.inf, -math.inf
    for b in blocks:
        if b == GROUND:
            return (-math.inf, math.inf)
        a, c = rel.extent[b]
        left, right = min(left, a), max(right, c)
    return (left, right)
