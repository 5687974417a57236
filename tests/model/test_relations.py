"""Bitmap and relations: lies_on with tolerance c, borders, pivots, mass centres, from pixels."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings

from disasm.model.bitmap import GROUND_LABEL, LabelBitmap, rasterize
from disasm.model.relations import (
    Pile,
    above_star,
    mass_centre,
    pivots,
    projection,
    relations_from_bitmap,
    relations_of,
)
from disasm.model.scene import GROUND

from ..conftest import dropped_piles, scene_of


def hand_bitmap(gap_rows: int) -> LabelBitmap:
    """A 2-block bitmap drawn by hand: b1 (cols 2-7) sits `gap_rows` above b2 (cols 4-11)."""
    rows = 6 + 4 + gap_rows + 3
    labels = np.zeros((rows, 14), dtype=np.int32)
    labels[0:6, 2:8] = 1  # b1
    labels[6 + gap_rows : 10 + gap_rows, 4:12] = 2  # b2
    labels[10 + gap_rows :, :] = GROUND_LABEL
    return LabelBitmap(labels, ("b1", "b2"), px_per_m=100.0, x0=0.0, z0=-0.03)


@pytest.mark.parametrize(
    ("gap", "c", "expected"), [(0, 2, True), (1, 2, False), (1, 3, True), (2, 3, False)]
)
def test_lies_on_tolerance_c(gap, c, expected):
    # Paper: y(p1) < y(p2) < y(p1) + c. Touching pixels differ by 1 row (c = 2 suffices); a gap
    # of g empty rows makes the difference g + 1, which needs c > g + 1.
    rel = relations_from_bitmap(hand_bitmap(gap), {"b1": 1.0, "b2": 1.0}, tolerance_px=c)
    assert (rel.lies_on["b1"] == ("b2",)) is expected


def test_border_pivots_and_centres_come_from_pixels():
    rel = relations_from_bitmap(hand_bitmap(0), {"b1": 1.0, "b2": 3.0}, tolerance_px=3)
    # b1 covers columns 2..7, b2 columns 4..11: the border is columns 4..7, i.e. x in [0.04, 0.08]
    assert rel.border[("b1", "b2")] == pytest.approx((0.04, 0.08))
    assert rel.centre["b1"] == pytest.approx(0.05)  # centroid of columns 2..7 (+0.5 px)
    assert rel.extent["b2"] == pytest.approx((0.04, 0.12))
    assert rel.lies_on["b2"] == (GROUND,)
    assert rel.lies_under["b2"] == ("b1",)
    assert mass_centre(rel, ["b1", "b2"]) == pytest.approx((1 * 0.05 + 3 * 0.08) / 4)


def test_irreflexive_and_asymmetric_for_rectangles(bundled):
    for scene in bundled.values():
        rel = relations_of(scene)
        for upper, lower in rel.pairs():
            assert upper != lower
            assert lower == GROUND or upper not in rel.lies_on[lower]


def test_rasterised_scene_matches_its_geometry():
    scene = scene_of([("a", 0.0, 0.0, 0.4, 0.2, 2.0), ("b", 0.1, 0.2, 0.5, 0.1, 1.0)])
    rel = relations_of(scene)
    assert rel.lies_on == {"a": (GROUND,), "b": ("a",)}
    assert rel.border[("b", "a")] == pytest.approx((0.1, 0.4))
    assert rel.centre["b"] == pytest.approx(0.35)
    assert rel.extent["b"] == pytest.approx((0.1, 0.6))


def test_union_pivots_span_every_pairwise_border(bundled):
    rel = relations_of(bundled["c2"])
    # A_b6 rests on U_b6 = {b3, b5, b9, b12}: leftmost contact b7 on b5, rightmost b14... on b12
    a_b6 = above_star(rel, "b6", set(rel.names) - {"b6"})
    left, right = pivots(rel, a_b6, {"b3", "b5", "b9", "b12"})
    pairs = [
        rel.border[(u, v)] for u in a_b6 for v in rel.lies_on[u] if v in {"b3", "b5", "b9", "b12"}
    ]
    assert left == min(p[0] for p in pairs) and right == max(p[1] for p in pairs)


def test_ground_reaches_everywhere():
    rel = relations_of(scene_of([("a", 0.0, 0.0, 0.4, 0.2, 2.0)]))
    assert projection(rel, [GROUND]) == (-np.inf, np.inf)


def test_a_bitmap_drawn_elsewhere_drops_in_unchanged():
    """Relations only read the label array: redraw a scene's bitmap by hand and compare."""
    scene = scene_of([("a", 0.0, 0.0, 0.4, 0.2, 2.0), ("b", 0.1, 0.2, 0.5, 0.1, 1.0)])
    exact = rasterize(scene)
    copy = LabelBitmap(exact.labels.copy(), exact.names, exact.px_per_m, exact.x0, exact.z0)
    masses = {"a": 2.0, "b": 1.0}
    assert relations_from_bitmap(copy, masses, 3) == relations_from_bitmap(exact, masses, 3)


@settings(max_examples=60, deadline=None)
@given(dropped_piles())
def test_dropped_piles_have_every_block_supported(scene):
    rel = relations_of(scene)
    assert all(rel.lies_on[b] for b in rel.names)  # nothing floats in the bitmap either


def test_a_reduced_pile_keeps_the_relations_of_the_remaining_blocks(bundled):
    pile = Pile.of(relations_of(bundled["c2"])).without(["b6"])
    assert "b6" not in pile.present and pile.ordered(["b10", "b2", "b7"]) == ["b2", "b7", "b10"]


def test_heights_centres_and_side_contacts_come_from_pixels():
    # a (0.1 wide, 0.2 tall) stands on the ground touching b (0.1 x 0.1) on its right; c stands
    # 1 mm right of b: within c = 3 px of b at 1000 px/m, so it touches b too, but not a.
    scene = scene_of(
        [
            ("a", 0.0, 0.0, 0.1, 0.2, 1.0),
            ("b", 0.1, 0.0, 0.1, 0.1, 1.0),
            ("c", 0.201, 0.0, 0.1, 0.05, 1.0),
        ]
    )
    rel = relations_of(scene)
    assert rel.height["a"] == pytest.approx((0.0, 0.2))
    assert rel.centre_z["a"] == pytest.approx(0.1)
    assert rel.centre_z["c"] == pytest.approx(0.025)
    assert rel.beside[("a", "b")] == pytest.approx((0.0, 0.1))  # the rows where both have pixels
    assert rel.beside[("b", "c")] == pytest.approx((0.0, 0.05))
    assert ("a", "c") not in rel.beside and ("b", "a") not in rel.beside
    assert rel.friction == scene.friction


def test_no_side_contact_through_a_third_block():
    # b is 2 px wide between a and c; c is within c = 4 px of a, but b's pixels lie between
    scene = scene_of(
        [
            ("a", 0.0, 0.0, 0.1, 0.1, 1.0),
            ("b", 0.1, 0.0, 0.002, 0.1, 1.0),
            ("c", 0.102, 0.0, 0.1, 0.1, 1.0),
        ],
        tolerance_px=2,
    )
    rel = relations_from_bitmap(rasterize(scene), {"a": 1.0, "b": 1.0, "c": 1.0}, tolerance_px=4)
    assert set(rel.beside) == {("a", "b"), ("b", "c")}
