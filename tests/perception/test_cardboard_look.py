"""A world that looks like a truck (issue 24): MuJoCo's cartons in one textured brown with tape and
labels before a grey wall, read by the picture segmenter, with the relations exact."""

from __future__ import annotations

import json

import numpy as np
import pytest
from typer.testing import CliRunner

from disasm.cli import app
from disasm.experiment.generate import Draw, draw_scene
from disasm.perception.seen import relations_seen
from disasm.relations import relations_of
from disasm.scene_file import load_scene
from disasm.sim.camera import render_front
from disasm.sim.mjcf import build_tree
from disasm.sim.params import DEFAULT, with_look

pytestmark = pytest.mark.render
runner = CliRunner()
CARDBOARD = with_look(DEFAULT, "cardboard")


@pytest.mark.parametrize("name", ["c1", "c2", "c3", *(f"s0_{i:03d}" for i in range(8))])
def test_the_eye_reads_cardboard_renders_exactly(name):
    scene = draw_scene(0, int(name[3:]), Draw()) if name.startswith("s0_") else load_scene(name)
    seen = relations_seen(scene, CARDBOARD)  # names from the pile as specified, by overlap
    assert set(seen.pairs()) == set(relations_of(scene).pairs())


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
