"""Walls like a truck's (`generate --style wall3d`): cartons in rows several deep.

A wall is drawn on a grid of columns (x, 2-6 of them, 0.2-0.6 m wide) and rows (y, 2-3 deep,
0.2-0.6 m), layer by layer (2-5). Each carton takes a cell, or two side by side or one behind
the other (a carton across two columns or two rows), a little smaller than its cells and
offset in them by a few centimetres, with its own height (0.2-0.6 m; in half the layers one
height for the whole layer, a course). It is *dropped*: it comes
to rest on the highest top under its footprint, so a wall never overlaps or floats, and a
carton across two rows of unequal height is held by one row only. Upper layers leave some
cells empty. Masses are 1-15 kg whatever the size, so light cartons sometimes stand under heavy
ones. Whether a wall stays at rest is the simulation's to say, as for every drawn pile.
"""

from __future__ import annotations

import numpy as np

from ..model.contacts import Contacts
from ..model.scene import GROUND, PALETTE, Block, Scene, scene_problems

COLUMNS, ROWS, LAYERS = (2, 6), (2, 3), (2, 5)
CELL_M = (0.2, 0.6)  # a column's width, a row's depth, a carton's height
SPAN_SHARE = 0.2  # of cartons that span two columns, and (apart) two rows
EMPTY_SHARE = 0.15  # of cells an upper layer leaves empty
COURSE_SHARE = 0.5  # of layers whose cartons all have one height
SLACK_M = 0.03  # a carton is up to this much smaller than its cells, and offset within that
MASS_KG = (1.0, 15.0)
MAX_CARTONS = COLUMNS[1] * ROWS[1] * LAYERS[1]  # one carton a cell: no wall has more


def draw_wall(rng: np.random.Generator, name: str, description: str,
              blocks: tuple[int, int]) -> Scene | None:  # fmt: skip
    """One wall, or None when this draw has a number of cartons outside `blocks`."""
    cols = _cells(rng, COLUMNS)
    rows = _cells(rng, ROWS)
    layers = int(rng.integers(LAYERS[0], LAYERS[1] + 1))
    out: list[Block] = []
    for layer in range(layers):
        taken: set[tuple[int, int]] = set()
        # half the layers are a course: one height for all its cartons, as stacked cartons of
        # one kind are (the next layer's cartons then bridge them)
        course = round(float(rng.uniform(*CELL_M)), 3) if rng.random() < COURSE_SHARE else None
        for r in range(len(rows) - 1):
            for c in range(len(cols) - 1):
                if (c, r) in taken or (layer and rng.random() < EMPTY_SHARE):
                    continue
                c_end = _span(rng, c, len(cols) - 1, not {(c + 1, r)} & taken)
                r_end = _span(rng, r, len(rows) - 1,
                              not {(i, r + 1) for i in range(c, c_end)} & taken)  # fmt: skip
                taken |= {(i, j) for i in range(c, c_end) for j in range(r, r_end)}
                out.append(_carton(rng, out, (cols[c], cols[c_end]), (rows[r], rows[r_end]),
                                   course))  # fmt: skip
    if not blocks[0] <= len(out) <= blocks[1]:
        return None
    depth = max(b.y + (b.d or 0.0) for b in out)
    scene = Scene(name=name, blocks=tuple(out), depth=round(depth, 3), description=description)
    return None if scene_problems(scene) else scene


def bonded_wall(columns: int = 10, layers: int = 8, rows: int = 3) -> Scene:
    """A wall of 0.4 x 0.4 x 0.3 m, 5 kg cartons in running bond, `rows` deep: every other
    layer shifted by half a carton, with a half carton at its left end (make bench's 240-carton
    wall is the default)."""
    w, d, h = 0.4, 0.4, 0.3
    out: list[Block] = []
    for layer in range(layers):
        xs = [(i * w, w) for i in range(columns)]
        if layer % 2:
            xs = [(0.0, w / 2), *[(w / 2 + i * w, w) for i in range(columns - 1)]]
        for row in range(rows):
            for x, width in xs:
                out.append(Block(f"b{len(out) + 1}", round(x, 3), round(layer * h, 3), width, h,
                                 5.0, PALETTE[0], y=round(row * d, 3), d=d))  # fmt: skip
    return Scene(name="bonded_wall", blocks=tuple(out), depth=rows * d)


def straight_wall(columns: int = 10, layers: int = 8, rows: int = 3, size: float = 0.3) -> Scene:
    """A wall of `size` m cubes of 5 kg stacked straight, column on column, `rows` deep (issue
    33's 240-carton wall is the default): no carton bonds two below it, so a pull drops the
    column above it, and lp's near-the-pull LPs meet a fall on most pulls."""
    out: list[Block] = []
    for layer in range(layers):
        for row in range(rows):
            for i in range(columns):
                x, y, z = (round(k * size, 3) for k in (i, row, layer))
                out.append(Block(f"b{len(out) + 1}", x, z, size, size, 5.0, PALETTE[0], y=y,
                                 d=size))  # fmt: skip
    return Scene(name="straight_wall", blocks=tuple(out), depth=rows * size)


def _cells(rng: np.random.Generator, count: tuple[int, int]) -> list[float]:
    """The edges of 2-6 (or 2-3) cells side by side, from 0."""
    n = int(rng.integers(count[0], count[1] + 1))
    sizes = rng.uniform(*CELL_M, size=n)
    return [0.0, *np.round(np.cumsum(sizes), 3).tolist()]


def _span(rng: np.random.Generator, first: int, cells: int, free: bool) -> int:
    """The cell after the carton's last: now and then it takes the next one too, when there
    is one and it is `free`."""
    wide = first + 1 < cells and rng.random() < SPAN_SHARE
    return first + 2 if wide and free else first + 1


def _carton(rng: np.random.Generator, below: list[Block], xs: tuple[float, float],
            ys: tuple[float, float], course: float | None) -> Block:  # fmt: skip
    """A carton in the cells [xs] x [ys], a little smaller and offset, dropped onto `below`."""
    w, d = (round(hi - lo - float(rng.uniform(0.005, SLACK_M)), 3) for lo, hi in (xs, ys))
    x = round(xs[0] + float(rng.uniform(0.0, xs[1] - xs[0] - w)), 3)
    y = round(ys[0] + float(rng.uniform(0.0, ys[1] - ys[0] - d)), 3)
    h = course if course is not None else round(float(rng.uniform(*CELL_M)), 3)
    z = max((b.top for b in below if _shares_area(b, x, x + w, y, y + d)), default=0.0)
    k = len(below)
    mass = round(float(rng.uniform(*MASS_KG)), 2)
    return Block(f"b{k + 1}", x, round(z, 3), w, h, mass, PALETTE[k % len(PALETTE)], y=y, d=d)


def _shares_area(b: Block, x0: float, x1: float, y0: float, y1: float) -> bool:
    assert b.d is not None  # every carton of a wall has its own depth
    return min(b.right, x1) - max(b.x, x0) > 1e-9 and min(b.y + b.d, y1) - max(b.y, y0) > 1e-9


def wall_features(k: Contacts) -> dict[str, int]:
    """`generate.features`' overhangs, bridges and counterweights of a pile in depth, from its
    contacts: a bridge lies on two or more cartons, an overhang reaches beyond the boxes under
    it in x or y, a counterweight is needed where a carton's centre is outside the rectangle
    its patches span."""
    bridge = overhang = counterweight = 0
    for b in k.names:
        under = [u for u in k.lies_on[b] if u != GROUND]
        bridge += len(under) >= 2
        if under and len(under) == len(k.lies_on[b]):
            x0, x1, y0, y1, _, _ = k.box[b]
            boxes = [k.box[u] for u in under]
            outside_x = x0 < min(u[0] for u in boxes) - 1e-9 or x1 > max(u[1] for u in boxes) + 1e-9
            outside_y = y0 < min(u[2] for u in boxes) - 1e-9 or y1 > max(u[3] for u in boxes) + 1e-9
            overhang += outside_x or outside_y
            patches = [k.patch[(b, u)] for u in under]
            cx, cy, _ = k.centre[b]
            inside = (min(p[0] for p in patches) < cx < max(p[1] for p in patches)
                      and min(p[2] for p in patches) < cy < max(p[3] for p in patches))  # fmt: skip
            counterweight += not inside
    return {"overhang": overhang, "bridge": bridge, "counterweight": counterweight}
