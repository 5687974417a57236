"""Pictures drawn outside the renderer (issue 24's yardstick): they show exactly their truth, and
the scorer tells a right reading from a refusal and from a confident wrong one."""

from __future__ import annotations

import numpy as np
import pytest

from disasm.experiment.eyesight import read_back, table
from disasm.model.scene_file import load_scene
from disasm.perception.foreign import STYLES, draw_picture

from ..conftest import scene_of

APART = [("a", 0.0, 0.0, 0.3, 0.2, 2), ("b", 0.5, 0.0, 0.2, 0.4, 2), ("c", 0.9, 0.0, 0.4, 0.3, 2)]


def test_a_flat_picture_is_its_truth_pixel_for_pixel():
    c2 = load_scene("c2")
    drawn = draw_picture(c2, "flat")
    x_left, z_top = drawn.origin
    inside = np.zeros(drawn.rgb.shape[:2], bool)
    for b in c2.blocks:
        c0, c1 = round((b.x - x_left) * drawn.px_per_m), round((b.right - x_left) * drawn.px_per_m)
        r0, r1 = round((z_top - b.top) * drawn.px_per_m), round((z_top - b.z) * drawn.px_per_m)
        rgb = tuple(int(b.color[i : i + 2], 16) for i in (1, 3, 5))
        assert (drawn.rgb[r0:r1, c0:c1] == rgb).all(), b.name  # no seam inset: the whole face
        inside[r0:r1, c0:c1] = True
    assert (drawn.rgb[~inside] == 18).all()


def test_every_style_is_deterministic_and_low_res_is_a_third():
    c1 = load_scene("c1")
    for style in STYLES:
        a, b = draw_picture(c1, style, seed=3), draw_picture(c1, style, seed=3)
        assert np.array_equal(a.rgb, b.rgb), style
    full, low = draw_picture(c1, "labelled"), draw_picture(c1, "low-res")
    assert low.px_per_m == pytest.approx(full.px_per_m / 3)
    assert low.rgb.shape[:2] == (full.rgb.shape[0] // 3, full.rgb.shape[1] // 3)
    assert not np.array_equal(draw_picture(c1, "cardboard").rgb, draw_picture(c1, "labelled").rgb)


def test_boxes_standing_apart_on_a_dark_ground_are_read_right():
    reading = read_back(draw_picture(scene_of(APART), "flat"))
    assert (reading.outcome, reading.found, reading.extra) == ("right", 3, 0)
    assert reading.worst_edge_px is not None and reading.worst_edge_px <= 1.5


def test_a_reading_that_misses_the_truth_is_not_right():
    drawn = draw_picture(scene_of(APART), "flat")
    moved = scene_of([*APART[:2], ("c", 0.9, 0.0, 0.4, 0.15, 2)])  # the truth says c is lower
    reading = read_back(type(drawn)(drawn.rgb, moved, "flat", drawn.px_per_m, drawn.origin))
    assert reading.outcome != "right" and reading.found == 2


@pytest.mark.parametrize("style", STYLES[1:])
def test_no_confident_wrong_scene_of_c2_on_a_grey_wall(style):
    reading = read_back(draw_picture(load_scene("c2"), style))
    assert reading.outcome in ("right", "refused", "warned"), reading


def test_the_table_has_a_row_per_style():
    readings = [read_back(draw_picture(scene_of(APART), s)) for s in STYLES]
    rows = table(readings)
    assert len(rows) == 2 + len(STYLES) and rows[2].startswith("| flat | 1 | 1 | 3 of 3 | 0 |")
