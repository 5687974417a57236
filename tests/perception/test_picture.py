"""Perception without the scene: a picture alone, read back into a scene file (issue 15)."""

from __future__ import annotations

import dataclasses
import json

import cv2
import pytest
from typer.testing import CliRunner

from disasm.cli import app
from disasm.experiment.generate import Draw, draw_scene
from disasm.model.relations import relations_of
from disasm.model.scene_file import load_scene
from disasm.perception.blocks import SeenBlock
from disasm.perception.picture import scene_from_picture
from disasm.perception.track import track
from disasm.sim.camera import render_front
from disasm.sim.mjcf import SEAM_M

pytestmark = pytest.mark.render
runner = CliRunner()

GENERATED = 50


def _scene(name):
    if name.startswith("s0_"):
        return draw_scene(0, int(name[3:]), Draw())
    scene = load_scene(name.removesuffix("-brown"))
    if name.endswith("-brown"):
        blocks = tuple(dataclasses.replace(b, color="#c8a064") for b in scene.blocks)
        scene = dataclasses.replace(scene, name=scene.name + "-brown", blocks=blocks)
    return scene


def _photo(scene, folder):
    """The front camera's render, saved as a PNG a user could have taken; and its scale."""
    image = render_front(scene)
    path = folder / f"{scene.name}.png"
    cv2.imwrite(str(path), image.rgb[:, :, ::-1])
    return path, image.view


def _read(scene, folder):
    picture, view = _picture(scene, folder)
    return picture.scene, view


def _picture(scene, folder):
    path, view = _photo(scene, folder)
    return scene_from_picture(path, view.px_per_m, (view.x_left, view.z_top)), view


@pytest.mark.parametrize(
    "name", ["c1", "c2", "c3", "c2-brown", *(f"s0_{i:03d}" for i in range(GENERATED))]
)
def test_a_picture_alone_reads_back_as_the_pile(name, tmp_path):
    truth = _scene(name)
    picture, view = _picture(truth, tmp_path)
    seen = picture.scene
    # the test alone knows the truth: it names what was seen after the scene, by overlap
    tracked = track({b.name: b for b in truth.blocks}, [_as_seen(i, b) for i, b in
                                                       enumerate(seen.blocks)])  # fmt: skip
    assert tracked.missing == () and tracked.new == ()
    rename = {seen.blocks[i].name: n for i, n in tracked.names.items()}
    px, inset = 1 / view.px_per_m + 1e-6, SEAM_M / 2  # 1 um: rounding
    for i, name_of in tracked.names.items():
        got, want = seen.blocks[i], truth.block(name_of)
        # a picture's faces are read as they are: the render's inset faces are never grown back
        # (only the box prior closes the seams between blocks resting on each other)
        assert want.x - px <= got.x <= want.x + inset + px, (name_of, got.x, want.x)
        assert want.right - inset - px <= got.right <= want.right + px, (name_of, got, want)
        assert want.z - px <= got.z <= want.z + inset + px, (name_of, got.z, want.z)
        assert want.top - inset - px <= got.top <= want.top + px, (name_of, got.top, want.top)
    pairs = {(rename[a], rename.get(b, b)) for a, b in relations_of(seen).pairs()}
    # a contact of less than the two insets is not in the picture; it must be warned about
    unsure = {(rename[w.split()[0]], rename[w.split()[w.split().index("on") + 1]])
              for w in picture.warnings if "too close to call" in w}  # fmt: skip
    assert pairs ^ set(relations_of(truth).pairs()) <= unsure, picture.warnings


def _as_seen(label, block):
    return SeenBlock(label, block.x, block.right, block.z, block.top, block.color, 0, 1.0)


def test_without_an_origin_the_lowest_block_stands_on_the_ground(tmp_path):
    truth = load_scene("c2")
    path, view = _photo(truth, tmp_path)
    picture = scene_from_picture(path, view.px_per_m)
    seen = picture.scene
    assert min(b.z for b in seen.blocks) == 0.0 and min(b.x for b in seen.blocks) > 0
    shift = min(b.x for b in truth.blocks) - min(b.x for b in seen.blocks)
    assert sorted(round(b.x + shift, 3) for b in seen.blocks) == sorted(b.x for b in truth.blocks)


def test_perceive_writes_a_scene_file_every_command_reads(tmp_path):
    truth = load_scene("c2")
    path, view = _photo(truth, tmp_path)
    out = tmp_path / "c2-seen.yaml"
    origin = f"{view.x_left},{view.z_top}"
    args = ["perceive", str(path), "--px-per-m", f"{view.px_per_m:g}", "--origin", origin,
            "--density", "200", "--out", str(out), "--json"]  # fmt: skip
    result = runner.invoke(app, args)
    assert result.exit_code == 0, result.output
    doc = json.loads(result.stdout)
    assert doc["blocks"] == len(truth.blocks) and doc["scene"] == str(out) and doc["warnings"] == []
    seen = load_scene(out)
    b1 = seen.block("b1")  # the lowest, leftmost carton: 0.2 x 0.2 m, 0.3 m deep
    assert b1.mass == pytest.approx(200 * b1.w * b1.h * 0.3, abs=0.005)
    planned = runner.invoke(app, ["plan", str(out), "--target", "b1", "--json"])
    assert planned.exit_code in (0, 1), planned.output


@pytest.mark.parametrize(
    ("args", "message"),
    [
        ((), "--px-per-m: a picture needs its scale: how many pixels one metre spans"),
        (("--px-per-m", "500", "--origin", "1"),
         "--origin: expected X,Z in metres (each -1000 to 1000), such as 0,1.2; got '1'"),
        (("--px-per-m", "500", "--origin", "0,-5"),
         "--origin: it puts b1's bottom at z = -6.614 m, below the ground"),
    ],
)  # fmt: skip
def test_bad_picture_options_get_one_clear_line(tmp_path, args, message):
    path, _ = _photo(load_scene("c3"), tmp_path)
    result = runner.invoke(app, ["perceive", str(path), *args])
    assert result.exit_code == 2
    assert message in result.stderr.splitlines()[0] and "Traceback" not in result.output


def test_a_file_that_is_no_picture_is_named(tmp_path):
    bad = tmp_path / "notes.png"
    bad.write_text("not an image")
    result = runner.invoke(app, ["perceive", str(bad), "--px-per-m", "500"])
    assert result.exit_code == 2
    assert result.stderr.strip() == f"{bad}: cannot read it as an image (PNG, JPEG, ...)"


def test_the_eye_imports_one_way():
    """picture -> segments -> blocks -> names from look to look -> relations (issue 24): no
    module of the eye imports one later in this chain, not even inside a function."""
    import ast
    from pathlib import Path

    chain = ["segment", "blocks", "track", "picture", "seen"]
    folder = Path(__file__).resolve().parents[2] / "disasm" / "perception"
    for k, name in enumerate(chain):
        tree = ast.parse((folder / f"{name}.py").read_text())
        imported = {n.module.rsplit(".", 1)[-1] for n in ast.walk(tree)
                    if isinstance(n, ast.ImportFrom) and n.level == 1 and n.module}  # fmt: skip
        assert not imported & set(chain[k:]), (name, imported & set(chain[k:]))


@pytest.mark.slow
def test_a_picture_at_the_quoted_limits_is_read_within_100_s_and_2_gb(tmp_path):
    """Issue 33: a camera file with px_per_m 4000, under the limit then quoted (50 MP), took
    373 s and 2.9 GB (e0f61da). Rectified to just under today's limit (25 MP), C3's angled
    cardboard picture is read within 100 s and 2 GB, and just over it is refused at once."""
    import re

    from disasm.perception.camera import MAX_RECTIFIED_PX

    from ..conftest import run_measured

    assert runner.invoke(app, ["perceive", "c3", "--look", "cardboard",
                               "--out", str(tmp_path / "look")]).exit_code == 0  # fmt: skip
    original = (tmp_path / "look" / "angled_camera.yaml").read_text()
    picture = tmp_path / "look" / "angled.png"
    # C3's picture covers about 2.77 x 1.92 m of the front plane: px_per_m for the limit
    for ppm, refused in ((2160, False), (2200, True)):
        camera = tmp_path / f"camera{ppm}.yaml"
        camera.write_text(re.sub(r"px_per_m: \d+", f"px_per_m: {ppm}", original))
        code, err, kib, seconds = run_measured(["perceive", picture, "--camera", camera,
                                                "--out", tmp_path / f"seen{ppm}.yaml"])  # fmt: skip
        assert seconds < 100 and kib < 2_000_000, (ppm, seconds, kib)
        if refused:
            assert code == 2 and f"at most {MAX_RECTIFIED_PX / 1e6:.0f} MP" in err, err
            assert seconds < 5
        else:
            assert code == 0, err


def test_a_pose_or_a_scale_that_is_off_is_named_as_such(tmp_path):
    """Issue 33 (e0f61da): a pitched camera pose was blamed on --origin, which was never given,
    and --px-per-m 1 was told to lower px_per_m and asked whether the background is darker
    (the segmenter no longer assumes that)."""
    import re

    assert runner.invoke(app, ["perceive", "c3", "--look", "cardboard",
                               "--out", str(tmp_path / "look")]).exit_code == 0  # fmt: skip
    picture = tmp_path / "look" / "angled.png"
    text = (tmp_path / "look" / "angled_camera.yaml").read_text()
    pitched = tmp_path / "pitched.yaml"
    pitched.write_text(re.sub(r"rvec: \[0, ", "rvec: [-0.3, ", text))
    result = runner.invoke(app, ["perceive", str(picture), "--camera", str(pitched),
                                 "--out", str(tmp_path / "seen.yaml")])  # fmt: skip
    assert result.exit_code == 2
    assert result.stderr.startswith(f"{picture}: the camera file's pose puts b1's bottom at z = ")
    assert "check its rvec (a camera pitched down or up) and tvec" in result.stderr
    assert "--origin" not in result.stderr
    for ppm in ("1", "10"):
        result = runner.invoke(app, ["perceive", str(picture), "--px-per-m", ppm,
                                     "--out", str(tmp_path / "seen.yaml")])  # fmt: skip
        assert result.exit_code == 2, result.stderr
        assert re.search(r"is (its|the) scale right", result.stderr), result.stderr
        assert "darker" not in result.stderr and "lower px_per_m" not in result.stderr
    assert not (tmp_path / "seen.yaml").exists()


@pytest.mark.parametrize(("change", "message"), [
    ("tvec: [-0.133, 0.1, 0.0001]", "under a pixel at 600 px/m: check the pose (tvec's third "
     "number is the camera's distance) or raise px_per_m"),
    ("px_per_m: 1", "under a pixel at 1 px/m"),
    ("fx: 0.001", "px (it covers 1.6e+05 x 0.2 m of the front plane), and disasm rectifies to "
     "at most 25 MP; lower its px_per_m, or check fx, fy and the pose"),
])  # fmt: skip
def test_a_camera_file_whose_rectified_picture_cannot_be_made_says_why(tmp_path, change,
                                                                      message):  # fmt: skip
    """Found attacking --camera after issue 33's list: a picture covering under a pixel was
    told to lower px_per_m (its size read 0 x 0), and a wrong focal length was blamed on
    px_per_m alone."""
    import numpy as np

    img = np.full((120, 160, 3), 30, np.uint8)
    img[40:100, 50:110] = (60, 120, 200)
    cv2.imwrite(str(tmp_path / "pic.png"), img)
    camera = {"fx": "600", "fy": "600", "cx": "79.5", "cy": "59.5", "rvec": "[0, 0, 0]",
              "tvec": "[-0.133, 0.1, 1.0]", "size": "[160, 120]", "px_per_m": "600"}  # fmt: skip
    key, value = change.split(": ", 1)
    camera[key] = value
    (tmp_path / "camera.yaml").write_text("".join(f"{k}: {v}\n" for k, v in camera.items()))
    args = ["perceive", tmp_path / "pic.png", "--camera", tmp_path / "camera.yaml", "--out",
            tmp_path / "s.yaml"]  # fmt: skip
    result = runner.invoke(app, [str(a) for a in args])
    assert result.exit_code == 2 and message in result.stderr, result.stderr
    assert "lower" not in result.stderr or "fx" in change
