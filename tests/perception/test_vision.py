"""Perception: renders segmented with OpenCV, scored against MuJoCo's segmentation (the oracle)."""

from __future__ import annotations

import dataclasses
import json

import mujoco
import numpy as np
import pytest
from typer.testing import CliRunner

from disasm.cli import app
from disasm.model.bitmap import GROUND_LABEL, LabelBitmap
from disasm.model.relations import Pile, relations_from_bitmap, relations_of
from disasm.model.scene import GROUND
from disasm.perception import segment as vision
from disasm.planning import pile_dec
from disasm.reasoning import QS
from disasm.sim.camera import render_front
from disasm.sim.mjcf import FRONT_CAMERA, build_tree, to_xml
from disasm.sim.world import World

pytestmark = pytest.mark.render
QS_PAPER = QS()


def one_colour(scene):
    """The same pile as cartons that all look alike: told apart only by their seams."""
    blocks = tuple(dataclasses.replace(b, color="#c8a064") for b in scene.blocks)
    return dataclasses.replace(scene, name=scene.name + "-brown", blocks=blocks)


@pytest.fixture(scope="module")
def perceived(bundled):
    scenes = {**bundled, "c2-brown": one_colour(bundled["c2"])}
    return {name: (scene, *vision.perceive(scene, oracle=True)) for name, scene in scenes.items()}


@pytest.mark.parametrize("name", ["c1", "c2", "c3", "c2-brown"])
def test_every_block_is_found_with_its_outline(perceived, name):
    scene, perception, image = perceived[name]
    assert perception.missing == () and perception.extra == ()
    iou = vision.oracle_iou(perception, image.oracle)
    assert set(iou) == set(scene.names)
    assert min(iou.values()) >= 0.97, iou


@pytest.mark.parametrize("name", ["c1", "c2", "c3", "c2-brown"])
def test_perceived_relations_equal_the_geometric_ones(perceived, name):
    scene, perception, _ = perceived[name]
    assert set(vision.perceived_relations(scene, perception).pairs()) == set(
        relations_of(scene).pairs()
    )


@pytest.mark.parametrize("name", ["c1", "c2", "c3"])
def test_the_plan_from_the_render_is_the_geometric_plan_for_every_block(perceived, name):
    scene, perception, _ = perceived[name]
    seen = Pile.of(vision.perceived_relations(scene, perception))
    exact = Pile.of(relations_of(scene))
    for b in scene.names:
        a = pile_dec(b, seen, QS_PAPER, all_solutions=True)
        e = pile_dec(b, exact, QS_PAPER, all_solutions=True)
        assert (a.falls, a.sequence, a.solutions, a.failed) == (
            e.falls,
            e.sequence,
            e.solutions,
            e.failed,
        ), b


def test_a_block_the_camera_cannot_see_is_reported_missing(bundled):
    scene = bundled["c2"]
    dark = tuple(
        dataclasses.replace(b, color="#050505") if b.name == "b7" else b for b in scene.blocks
    )
    perception, _ = vision.perceive(dataclasses.replace(scene, blocks=dark))
    assert perception.missing == ("b7",)
    assert "b7" not in perception.bitmap.names


def test_something_in_view_that_is_no_block_is_reported_extra(bundled):
    scene = bundled["c3"]
    world = World.from_xml(scene, to_xml(build_tree(scene)))
    world.park_arm()
    world.arm.place(world.data, np.array((scene.block("b4").x - 0.4, -1.0, 0.0)))  # into view
    mujoco.mj_forward(world.model, world.data)
    image = render_front(scene)
    with mujoco.Renderer(world.model, image.view.height_px, image.view.width_px) as r:
        r.update_scene(world.data, camera=FRONT_CAMERA)
        rgb = r.render()
    perception = vision.identify(
        vision.segment(
            rgb, vision.seam_px(image.view.px_per_m), vision.inset_px(image.view.px_per_m)
        ),
        scene,
        image.view,
    )
    assert perception.missing == ()
    assert len(perception.extra) >= 1  # the arm's segments match no block


def test_degradation_is_deterministic_per_seed(bundled):
    scene = bundled["c2"]
    a, _ = vision.perceive(scene, noise_sigma=10, blur=3, seed=4)
    b, _ = vision.perceive(scene, noise_sigma=10, blur=3, seed=4)
    assert np.array_equal(a.bitmap.labels, b.bitmap.labels)


def test_a_concave_corner_is_not_filled_between_two_blocks():
    # Two faces seen from the front: a low one (left) and a tall one (right), a 2-px seam
    # between them. The dark corner above the low one, beside the tall one, must stay empty:
    # filling it would put the tall block's label over the low one (a lies_on that is not there).
    rgb = np.zeros((60, 60, 3), np.uint8)
    rgb[30:50, 5:28] = 200  # low face
    rgb[5:50, 30:55] = 150  # tall face
    labels = vision.segment(rgb, max_seam_px=3, inset_px=1)
    low, tall = labels[40, 10], labels[20, 40]
    assert low and tall and low != tall
    assert labels[40, 28] == low and labels[40, 29] == tall  # the seam is split in its middle
    named = np.where(labels == low, 1, np.where(labels == tall, 2, 0)).astype(np.int32)
    named[50:, :] = GROUND_LABEL
    rel = relations_from_bitmap(
        LabelBitmap(named, ("low", "tall"), 100.0, 0.0, 0.0), {"low": 1, "tall": 1}, 3
    )
    assert rel.lies_on == {"low": (GROUND,), "tall": (GROUND,)}  # neither lies on the other


runner = CliRunner()


def test_perceive_writes_its_files_and_json(tmp_path):
    result = runner.invoke(app, ["perceive", "c2", "--out", str(tmp_path), "--json"])
    assert result.exit_code == 0, result.output
    doc = json.loads(result.stdout)
    assert doc["schema_version"] == 1 and doc["scene"] == "c2" and doc["relations_match"] is True
    assert set(doc["blocks"]) == {f"b{i}" for i in range(1, 16)}
    assert min(b["iou"] for b in doc["blocks"].values()) >= 0.97
    assert ["b7", "b5"] in doc["lies_on"] and doc["missing"] == [] and doc["extra"] == []
    for name in ("render.png", "labels.png", "relations.json"):
        assert (tmp_path / name).stat().st_size > 1000


def test_plan_from_render_gives_the_same_json_as_the_geometric_plan():
    geometric = json.loads(runner.invoke(app, ["plan", "c3", "-t", "b11", "--json"]).stdout)
    seen = json.loads(
        runner.invoke(app, ["plan", "c3", "-t", "b11", "--json", "--from-render"]).stdout
    )
    assert seen == geometric


def test_a_smaller_camera_still_sees_every_block_and_says_so(tmp_path):
    result = runner.invoke(
        app, ["perceive", "c3", "--resolution", "640x480", "--out", str(tmp_path), "--json"]
    )
    assert result.exit_code == 0, result.output
    doc = json.loads(result.stdout)
    assert doc["camera"]["size_px"] == [640, 480] and doc["camera"]["px_per_m"] == 200
    assert doc["relations_match"] is True and "warning" not in result.stderr


def test_a_camera_too_coarse_for_the_seams_is_warned_about_and_fails(tmp_path):
    result = runner.invoke(
        app, ["perceive", "c3", "--resolution", "320x240", "--out", str(tmp_path)]
    )
    assert result.exit_code == 1
    assert "0.4 px, under the 0.8 px" in result.stderr and "missing:" in result.stdout
    # the size the warning names as enough is enough
    enough = result.stderr.rsplit(";", 1)[1].split()[0]
    again = runner.invoke(app, ["perceive", "c3", "--resolution", enough, "--out", str(tmp_path)])
    assert again.exit_code == 0 and "warning" not in again.stderr, again.output
