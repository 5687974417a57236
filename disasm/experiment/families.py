"""Piles from outside the generator, for the eye (issue 24): the hard families by hand.

`generate` drops cartons in courses; a camera on a truck also meets what people build on
purpose, where one centimetre decides what rests on what: a seesaw (a plank on a post, a box on
each end), a cantilever (a beam held down on its base by a weight), a bridge (a deck on two
posts), a corbel (courses each stepping out over the one below) and a table (a top on two legs,
goods on it). Planks are thin (3-6 cm), posts narrow, overlaps small. Variant k of a family is
drawn from its own stream, so the same (family, k) is always the same scene; every scene is a
valid pile (it need not be at rest: the eye reads geometry, not statics).
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from ..model.scene import PALETTE, Block, Scene, scene_problems

FAMILIES = ("seesaw", "cantilever", "bridge", "corbel", "table")

_Rect = tuple[float, float, float, float]  # x, z, w, h (metres)


def family_pile(family: str, k: int) -> Scene:
    """Variant k of `family` (one of FAMILIES)."""
    if family not in FAMILIES:
        raise ValueError(f"unknown family {family!r}; use one of {', '.join(FAMILIES)}")
    rng = np.random.default_rng([FAMILIES.index(family), k, 24])
    rects = _BUILD[family](rng)
    blocks = tuple(
        Block(f"b{i + 1}", round(x, 3), round(z, 3), round(w, 3), round(h, 3),
              round(20.0 * w * h, 2) or 0.1, PALETTE[i % len(PALETTE)])
        for i, (x, z, w, h) in enumerate(rects)
    )  # fmt: skip
    scene = Scene(f"{family}_{k}", blocks, description=f"{family} {k} (issue 24's families)")
    problems = scene_problems(scene)
    assert not problems, problems  # every family builds on what is below by construction
    return scene


def family_piles(per_family: int) -> list[Scene]:
    return [family_pile(f, k) for f in FAMILIES for k in range(per_family)]


def _u(rng: np.random.Generator, low: float, high: float) -> float:
    return round(float(rng.uniform(low, high)), 3)


def _seesaw(rng: np.random.Generator) -> list[_Rect]:
    post_w, post_h = _u(rng, 0.06, 0.15), _u(rng, 0.15, 0.35)
    plank_w, plank_h = _u(rng, 0.7, 1.2), _u(rng, 0.03, 0.06)
    x0 = 0.3 - plank_w / 2 + post_w / 2 + _u(rng, -0.05, 0.05)
    top = post_h + plank_h
    left_w, right_w = _u(rng, 0.12, 0.25), _u(rng, 0.12, 0.25)
    return [(0.3, 0.0, post_w, post_h), (x0, post_h, plank_w, plank_h),
            (x0, top, left_w, _u(rng, 0.1, 0.25)),
            (x0 + plank_w - right_w, top, right_w, _u(rng, 0.1, 0.25))]  # fmt: skip


def _cantilever(rng: np.random.Generator) -> list[_Rect]:
    base_w, base_h = _u(rng, 0.3, 0.5), _u(rng, 0.2, 0.4)
    beam_w, beam_h = _u(rng, 0.8, 1.2), _u(rng, 0.03, 0.06)
    bx = _u(rng, 0.0, 0.15)
    top = base_h + beam_h
    load_w = _u(rng, 0.1, 0.2)
    return [(0.0, 0.0, base_w, base_h), (bx, base_h, beam_w, beam_h),
            (bx, top, _u(rng, 0.15, 0.25), _u(rng, 0.15, 0.3)),
            (bx + beam_w - load_w, top, load_w, _u(rng, 0.1, 0.2))]  # fmt: skip


def _bridge(rng: np.random.Generator) -> list[_Rect]:
    post_w, post_h = _u(rng, 0.08, 0.2), _u(rng, 0.25, 0.45)
    span = _u(rng, 0.5, 0.9)
    deck_h = _u(rng, 0.03, 0.06)
    deck_x = -_u(rng, 0.0, 0.05)
    deck_w = span + post_w - deck_x + _u(rng, 0.0, 0.05)
    load_w = _u(rng, 0.15, 0.3)
    return [(0.0, 0.0, post_w, post_h), (span, 0.0, post_w, post_h),
            (deck_x, post_h, deck_w, deck_h),
            (deck_x + _u(rng, 0.0, deck_w - load_w), post_h + deck_h, load_w,
             _u(rng, 0.1, 0.25))]  # fmt: skip


def _corbel(rng: np.random.Generator) -> list[_Rect]:
    out: list[_Rect] = []
    x, z = 0.0, 0.0
    for _ in range(int(rng.integers(4, 7))):
        w, h = _u(rng, 0.3, 0.5), _u(rng, 0.06, 0.15)
        out.append((x, z, w, h))
        x, z = x + _u(rng, 0.03, 0.1), z + h  # each course steps out a few centimetres
    return out


def _table(rng: np.random.Generator) -> list[_Rect]:
    leg_w, leg_h = _u(rng, 0.04, 0.08), _u(rng, 0.4, 0.7)
    span = _u(rng, 0.6, 1.0)
    top_h = _u(rng, 0.03, 0.05)
    top_x = -_u(rng, 0.0, 0.1)
    top_w = span + leg_w - 2 * top_x
    goods: list[_Rect] = []
    x = top_x + _u(rng, 0.0, 0.05)
    while True:
        w = _u(rng, 0.1, 0.3)
        if x + w > top_x + top_w:
            break
        goods.append((x, leg_h + top_h, w, _u(rng, 0.08, 0.25)))
        x += w + _u(rng, 0.0, 0.05)
    return [(0.0, 0.0, leg_w, leg_h), (span, 0.0, leg_w, leg_h),
            (top_x, leg_h, top_w, top_h), *goods]  # fmt: skip


_BUILD: dict[str, Callable[[np.random.Generator], list[_Rect]]] = {
    "seesaw": _seesaw, "cantilever": _cantilever, "bridge": _bridge, "corbel": _corbel,
    "table": _table,
}  # fmt: skip
