"""A world that looks like a truck (issue 24): MuJoCo's cartons in one textured brown with tape and
labels before a grey wall, read by the picture segmenter, with the relations exact."""

from __future__ import annotations

import json

import numpy as np
import pytest
from typer.testing import CliRunner

from disasm.cli import app
from disasm.experiment.generate import Draw, draw_scene
from disasm.model.relations import relations_of
from disasm.model.scene_file import load_scene
from disasm.perception.seen import relations_seen
from disasm.sim.camera import render_front
from disasm.sim.mjcf import build_tree
from disasm.sim.params import DEFAULT, with_look

pytestmark = pytest.mark.render
runner = CliRunner()
CARDBOARD = with_look(DEFAULT, "cardboard")


def _pile(name: str):
    return draw_scene(0, int(name[3:]), Draw()) if name.startswith("s0_") else load_scene(name)


@pytest.mark.parametrize("name", ["c1", "c2", "c3", *(f"s0_{i:03d}" for i in range(8))])
def test_the_eye_reads_cardboard_renders_exactly(name):
    scene = _pile(name)
    seen = relations_seen(scene, CARDBOARD)  # names from the pile as specified, by overlap
    assert set(seen.pairs()) == set(relations_of(scene).pairs())


# s0_037: a carton 2 mm over the edge of the one below (1 px of the camera's own scale)
@pytest.mark.parametrize("name", ["c1", "c2", "c3", "s0_000", "s0_011", "s0_028", "s0_037"])
def test_the_perspective_camera_10_degrees_off_axis_reads_cardboard_renders_exactly(name):
    scene = _pile(name)
    seen = relations_seen(scene, CARDBOARD, angled=True)  # rectified by its own calibration
    assert set(seen.pairs()) == set(relations_of(scene).pairs())


def test_the_perspective_camera_s_calibration_puts_a_carton_where_mujoco_draws_it():
    import mujoco

    from disasm.model.scene_file import parse_scene
    from disasm.perception.seen import angled_picture
    from disasm.sim.mjcf import ANGLED_CAMERA, COLLISION_GROUP, build_tree, to_xml
    from disasm.sim.recorder import open_renderer
    from disasm.sim.world import World

    text = "name: one\nblocks:\n  - {name: b1, x: 0.2, z: 0.0, w: 0.5, h: 0.4, mass: 2}\n"
    scene = parse_scene(text, "one.yaml")
    rgb, camera = angled_picture(scene, CARDBOARD)
    world = World.from_xml(scene, to_xml(build_tree(scene, CARDBOARD)), CARDBOARD)
    renderer = open_renderer(world.model, rgb.shape[1], rgb.shape[0])
    option = mujoco.MjvOption()
    option.geomgroup[:] = 0
    option.geomgroup[COLLISION_GROUP] = 1  # the true box only
    renderer.enable_segmentation_rendering()
    renderer.update_scene(world.data, camera=ANGLED_CAMERA, scene_option=option)
    rows, cols = np.nonzero(renderer.render()[:, :, 0] == world.model.geom("block/b1").id)
    renderer.close()
    # seen from the right and above, the box's left edge and its bottom edge are the front
    # face's: the calibration projects them onto MuJoCo's silhouette within a pixel
    left_bottom, left_top = camera.project(np.array([[0.2, 0.0], [0.2, 0.4]]))
    assert abs(cols.min() - 0.5 - left_bottom[0]) < 1.0
    assert abs(cols.min() - 0.5 - left_top[0]) < 1.0
    edge = rows[cols == cols.min() + 1]  # the front face's left edge, one pixel in
    assert abs(edge.max() + 0.5 - left_bottom[1]) < 1.0
    assert abs(edge.min() - 0.5 - left_top[1]) < 1.0
    assert np.degrees(np.linalg.norm(camera.rvec)) == pytest.approx(10.0, abs=0.01)
    assert np.allclose(np.array(camera.rvec)[[0, 2]], 0.0)  # turned about the vertical alone


def test_cardboard_is_one_brown_before_a_wall_and_the_default_look_is_as_it_was():
    c2 = load_scene("c2")
    default = build_tree(c2, DEFAULT)
    assert default.find(".//geom[@name='wall']") is None
    assert default.find(".//light[@name='sun']") is not None
    cardboard = build_tree(c2, CARDBOARD)
    assert cardboard.find(".//geom[@name='wall']") is not None
    faces = cardboard.findall(".//geom[@material='carton']")
    assert len(faces) == len(c2.blocks)  # every carton wears the one textured brown
    rgb = render_front(c2, CARDBOARD).rgb
    corner = rgb[:20, :20].reshape(-1, 3).astype(int)
    assert np.ptp(corner.mean(axis=0)) < 6 and corner.mean() > 100  # a grey wall, not black
    assert render_front(c2, DEFAULT).rgb[:20, :20].max() <= 25  # the default look: black


def test_an_unknown_look_is_one_line():
    result = runner.invoke(app, ["unload", "c1", "--look", "cardbord"])
    assert result.exit_code == 2
    assert "unknown look 'cardbord'; use one of default, cardboard" in result.output


@pytest.mark.slow
@pytest.mark.parametrize("name", ["c1", "c3"])
def test_lp_empties_c1_and_c3_cleanly_from_the_cardboard_camera(name, tmp_path):
    args = ["unload", name, "--look", "cardboard", "--analyzer", "lp", "--no-log", "--json",
            "--out", str(tmp_path / "u")]  # fmt: skip
    result = runner.invoke(app, args)
    assert result.exit_code == 0, result.output
    doc = json.loads(result.stdout)
    assert doc["stop"] == "done" and doc["remaining"] == []
    assert all(s["moved"] == [] and s["seen"] == [] for s in doc["steps"])
    assert len(doc["pulled"]) == len(load_scene(name).blocks)


def test_the_cli_offers_the_looks_the_simulation_has_and_the_library_refuses_others():
    from disasm.cli.options import LOOKS as OFFERED
    from disasm.errors import InputError
    from disasm.sim.params import LOOKS

    assert OFFERED == LOOKS  # the CLI keeps its own copy so that parsing loads no MuJoCo
    with pytest.raises(InputError, match="unknown look 'wood'"):
        with_look(DEFAULT, "wood")


def test_perceive_writes_the_perspective_render_and_its_camera_file_and_reads_them_back(tmp_path):
    from disasm.perception.blocks import SeenBlock
    from disasm.perception.track import track

    out = tmp_path / "c1"
    result = runner.invoke(app, ["perceive", "c1", "--look", "cardboard", "--out", str(out)])
    assert result.exit_code == 0, result.output
    assert "perceived lies_on relations equal the scene's" in result.stdout
    summary = json.loads((out / "relations.json").read_text())
    assert summary["relations_match"] and summary["look"] == "cardboard"
    # the render and its camera file, read as a user's picture: the same pile
    seen = tmp_path / "seen.yaml"
    args = ["perceive", str(out / "angled.png"), "--camera", str(out / "angled_camera.yaml")]
    read = runner.invoke(app, [*args, "--out", str(seen)])
    assert read.exit_code == 0, read.output
    c1, picture = load_scene("c1"), load_scene(seen)
    tracked = track({b.name: b for b in c1.blocks},
                    [SeenBlock(k, b.x, b.right, b.z, b.top, b.color, 0, 1.0)
                     for k, b in enumerate(picture.blocks)])  # fmt: skip
    assert not tracked.missing and not tracked.new
    named = {picture.blocks[k].name: n for k, n in tracked.names.items()} | {"ground": "ground"}
    pairs = {(named[a], named[b]) for a, b in relations_of(picture).pairs()}
    assert pairs == set(relations_of(c1).pairs())


def test_the_perspective_camera_is_no_option_for_a_picture_or_a_sweep(tmp_path):
    pic = tmp_path / "p.png"
    pic.write_bytes(b"")
    on_picture = runner.invoke(app, ["perceive", str(pic), "--look", "cardboard"])
    assert on_picture.exit_code == 2 and "--look: does not apply to a picture" in on_picture.stderr
    swept = runner.invoke(app, ["perceive", "c1", "c2", "--sweep", "--look", "cardboard"])
    assert swept.exit_code == 2 and "--sweep: measures the default look" in swept.stderr
