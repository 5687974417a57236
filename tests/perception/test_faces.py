"""The eye on pictures it did not render (issue 24): boxes read from pixels alone, clutter kept on
its face, nothing grown, a camera that is not square to the pile, and no confident wrong scene."""

from __future__ import annotations

import numpy as np
import pytest
import yaml
from typer.testing import CliRunner

from disasm.cli import app
from disasm.errors import SceneError
from disasm.experiment.eyesight import read_back
from disasm.experiment.families import FAMILIES, family_pile
from disasm.model.scene_file import load_scene
from disasm.perception.blocks import SeenBlock, snapped
from disasm.perception.camera import parse_camera, rectify
from disasm.perception.faces import segment_picture
from disasm.perception.foreign import STYLES, draw_picture

from ..conftest import scene_of

runner = CliRunner()


@pytest.mark.parametrize("style", STYLES)
def test_no_style_gives_a_confident_wrong_scene_of_the_hard_families(style):
    readings = [read_back(draw_picture(family_pile(f, 0), style)) for f in FAMILIES]
    assert [r for r in readings if r.outcome == "confident wrong"] == []
    if style in ("flat", "cardboard", "labelled"):
        assert [r.pile for r in readings if r.outcome != "right"] == []


def test_tape_a_label_and_a_logo_stay_on_their_box():
    box = scene_of([("a", 0.0, 0.0, 0.5, 0.4, 2)])
    drawn = draw_picture(box, "labelled")
    segments = segment_picture(drawn.rgb, drawn.px_per_m)
    assert len(np.unique(segments[segments > 0])) == 1
    reading = read_back(drawn)
    assert (reading.outcome, reading.extra) == ("right", 0) and reading.worst_edge_px <= 1.0


def test_two_boxes_of_one_brown_are_told_apart_by_their_seam_alone():
    pair = scene_of([("a", 0.0, 0.0, 0.4, 0.3, 2), ("b", 0.4, 0.0, 0.4, 0.3, 2)])
    for seed in range(4):  # the tones are drawn at random: some pairs share one
        assert read_back(draw_picture(pair, "cardboard", seed)).outcome == "right", seed


def test_the_box_prior_gives_edges_that_meet_one_height():
    ppm = 400.0
    # two supports whose tops the seam showed 1 px apart, and a block resting on both
    left = SeenBlock(1, 0.0, 0.3, 0.0, 0.2, "#000000", 0, 1.0)
    right = SeenBlock(2, 0.3, 0.6, 0.0, 0.2025, "#000000", 0, 1.0)
    upper = SeenBlock(3, 0.1, 0.5, 0.205, 0.4, "#000000", 0, 1.0)
    out = {b.label: b for b in snapped([left, right, upper], ppm, 5)}
    assert out[1].top == out[2].top == out[3].z
    assert abs(out[3].z - 0.2025) <= 1 / ppm  # the middle of the three edges, on the grid
    # side by side, overlapping by a pixel: they meet in the middle
    a = SeenBlock(1, 0.0, 0.3025, 0.0, 0.2, "#000000", 0, 1.0)
    b = SeenBlock(2, 0.3, 0.6, 0.0, 0.2, "#000000", 0, 1.0)
    a2, b2 = snapped([a, b], ppm, 5)
    assert a2.right == b2.x == pytest.approx(0.30125)


def test_a_perspective_picture_is_read_through_its_camera():
    drawn = draw_picture(load_scene("c2"), "perspective")
    assert drawn.camera is not None
    flat = rectify(drawn.rgb, drawn.camera)
    assert flat.px_per_m == 400.0  # the camera's own scale at the pile, rounded
    assert read_back(drawn).outcome == "right"


CAMERA = "fx: 1200\nfy: 1200\ncx: 489.5\ncy: 299.5\nrvec: [0, 0, 0]\ntvec: [-0.5, 0.6, 3]\n"


def test_a_camera_file_that_is_wrong_is_named_line_by_line():
    text = "fx: 100\nfy: abc\ncx: 1\ncy: 2\nrvec: [0, 0]\ntvec: [0, 0, -1]\nfocal: 3\n"
    with pytest.raises(SceneError) as caught:
        parse_camera(text, "cam.yaml")
    assert [str(p) for p in caught.value.problems] == [
        "cam.yaml:7 focal: unknown key; camera keys are: fx, fy, cx, cy, distortion, rvec, "
        "tvec, size, px_per_m",
        "cam.yaml:2 fy: expected a number from 0.001 to 1e+06 (pixels), got 'abc'",
        "cam.yaml:5 rvec: expected a list of 3 numbers, such as [0, 0, 1]",
        "cam.yaml:6 tvec: the front plane's origin must be in front of the camera (tvec's third "
        "number, its distance along the axis, above 0)",
    ]


def test_a_square_camera_rectifies_to_its_own_scale_and_place():
    camera = parse_camera(CAMERA, "cam.yaml")
    rgb = np.zeros((600, 980, 3), np.uint8)
    flat = rectify(rgb, camera)
    assert flat.px_per_m == 400.0 and flat.rgb.shape[:2] == (600, 980)
    # the picture's left edge is 490 px = 1.225 m left of the camera's centre, at x = 0.5
    assert flat.origin == pytest.approx((0.5 - 490 / 400, 0.6 + 300 / 400), abs=1e-6)


def test_perceive_reads_a_picture_through_its_camera(tmp_path):
    import cv2

    drawn = draw_picture(load_scene("c2"), "perspective")
    pic = tmp_path / "c2.png"
    cv2.imwrite(str(pic), drawn.rgb[:, :, ::-1])
    c = drawn.camera
    cam = tmp_path / "cam.yaml"
    fields = {"size": list(c.size), "fx": c.fx, "fy": c.fy, "cx": c.cx, "cy": c.cy,
              "rvec": list(c.rvec), "tvec": list(c.tvec)}  # fmt: skip
    cam.write_text(yaml.safe_dump(fields))
    out = tmp_path / "seen.yaml"
    result = runner.invoke(app, ["perceive", str(pic), "--camera", str(cam), "--out", str(out)])
    assert result.exit_code == 0, result.output
    assert len(load_scene(out).blocks) == 15
    both = runner.invoke(app, ["perceive", str(pic), "--camera", str(cam), "--px-per-m", "400"])
    assert both.exit_code == 2
    assert "--px-per-m: does not apply to a picture with --camera" in both.stderr
    small = tmp_path / "small.png"
    cv2.imwrite(str(small), drawn.rgb[::2, ::2, ::-1])
    wrong = runner.invoke(app, ["perceive", str(small), "--camera", str(cam)])
    assert wrong.exit_code == 2 and "its camera file is for 980 x 600" in wrong.stderr


def test_the_families_are_valid_piles_and_the_same_every_time():
    for family in FAMILIES:
        for k in range(3):
            assert family_pile(family, k) == family_pile(family, k)
    assert family_pile("corbel", 0) != family_pile("corbel", 1)
