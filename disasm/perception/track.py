"""Who is who from one look to the next: names carried over by overlap, never by the scene.

`track` matches the blocks seen now to the blocks of the previous look (or, at the first look,
to the pile as it was specified: that is the previous state the robot knew). Pairs are taken
greedily by IoU of their rectangles, best first, down to MIN_IOU; a block that moved too far
for that (it slid off, it lies on its side) is then paired with a leftover of the same size and
colour, nearest first. What stays unpaired is missing (it was there, it is not now) or new.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Protocol

from .blocks import SeenBlock

MIN_IOU = 0.3  # a 20 cm carton shifted by 10 cm still overlaps its old place by 0.33
SIZE_TOL = 0.15  # leftovers pair when their sides agree within this share (turned or not)
COLOUR_TOL = 40  # and their colours within this many grey levels per channel


class Box(Protocol):
    @property
    def x(self) -> float: ...
    @property
    def right(self) -> float: ...
    @property
    def z(self) -> float: ...
    @property
    def top(self) -> float: ...
    @property
    def color(self) -> str: ...


@dataclass(frozen=True)
class Tracked:
    names: dict[int, str]  # segment label -> the name it carries on
    missing: tuple[str, ...]  # names of the previous look that nothing seen now carries
    new: tuple[SeenBlock, ...]  # seen blocks that carry no previous name


def track(previous: Mapping[str, Box], seen: Sequence[SeenBlock]) -> Tracked:
    """Carry the previous look's names over to the blocks seen now (module docstring)."""
    pairs = sorted(((_iou(p, s), name, s.label) for name, p in previous.items() for s in seen),
                   key=lambda t: (-t[0], t[1], t[2]))  # fmt: skip
    names: dict[int, str] = {}
    taken: set[str] = set()
    for iou, name, label in pairs:
        if iou >= MIN_IOU and name not in taken and label not in names:
            names[label], taken = name, taken | {name}
    left = [s for s in seen if s.label not in names]
    for name in sorted(set(previous) - taken):
        alike = [s for s in left if _alike(previous[name], s)]
        if alike:
            best = min(alike, key=lambda s: (_distance(previous[name], s), s.label))
            names[best.label] = name
            left.remove(best)
    missing = tuple(n for n in previous if n not in names.values())
    return Tracked(names, missing, tuple(left))


def _iou(a: Box, b: Box) -> float:
    w = min(a.right, b.right) - max(a.x, b.x)
    h = min(a.top, b.top) - max(a.z, b.z)
    if w <= 0 or h <= 0:
        return 0.0
    inter = w * h
    return inter / (_area(a) + _area(b) - inter)


def _area(a: Box) -> float:
    return (a.right - a.x) * (a.top - a.z)


def _alike(a: Box, b: Box) -> bool:
    sides_a = sorted((a.right - a.x, a.top - a.z))
    sides_b = sorted((b.right - b.x, b.top - b.z))
    same_size = all(abs(p - q) <= SIZE_TOL * p for p, q in zip(sides_a, sides_b, strict=True))
    return same_size and _colour_gap(a.color, b.color) <= COLOUR_TOL


def _colour_gap(a: str, b: str) -> int:
    return max(abs(int(a[i : i + 2], 16) - int(b[i : i + 2], 16)) for i in (1, 3, 5))


def _distance(a: Box, b: Box) -> float:
    return abs((a.x + a.right) - (b.x + b.right)) + abs((a.z + a.top) - (b.z + b.top))
