"""Scene files: every bad input gets one clear line naming file, line and field; exit code 2."""

from __future__ import annotations

import textwrap

import pytest
from typer.testing import CliRunner

from disasm.cli import app
from disasm.errors import SceneError
from disasm.model.scene_file import load_scene, parse_scene

from ..conftest import TRUCK_ROW

GOOD = """\
name: t
depth: 0.2
blocks:
  - {name: b1, x: 0.0, z: 0.0, w: 0.4, h: 0.2, mass: 2.0}
  - {name: b2, x: 0.1, z: 0.2, w: 0.2, h: 0.2, mass: 1.0, color: "#aabbcc"}
"""


def problems(text: str) -> list[str]:
    with pytest.raises(SceneError) as info:
        parse_scene(textwrap.dedent(text), "x.yaml")
    return info.value.lines()


def test_a_good_scene_loads_with_defaults_filled():
    scene = parse_scene(GOOD, "x.yaml")
    assert scene.names == ("b1", "b2")
    assert scene.depth == 0.2 and scene.px_per_m == 1000.0 and scene.tolerance_px == 3
    assert scene.block("b2").color == "#aabbcc"
    assert scene.block("b1").color.startswith("#")  # a palette colour when none is given
    assert scene.block("b2").line == 5


def test_yaml_syntax_error_names_the_line():
    (line,) = problems("name: t\nblocks: [\n  {name: b1\n")
    # the parser's own words differ between libyaml and pure-Python PyYAML; ours do not
    assert line.startswith("x.yaml:4: YAML syntax error: ") and line.endswith("; fix the YAML")
    assert "expected ',' or '}'" in line


def test_missing_key_names_block_and_field():
    text = "name: t\nblocks:\n  - {name: b1, x: 0, z: 0, w: 0.2, h: 0.2}\n"
    assert problems(text) == ["x.yaml:3 blocks[0].mass: missing; block needs 'mass'"]


def test_unknown_key_suggests_the_near_miss():
    text = "name: t\nblocks:\n  - {name: b1, x: 0, z: 0, w: 0.2, h: 0.2, mas: 1}\n"
    assert problems(text)[0] == (
        "x.yaml:3 blocks[0].mas: unknown key (did you mean 'mass'?); "
        "block keys are: name, x, y, z, w, d, h, mass, mass_range, color"
    )


def test_unknown_top_level_key_suggests_the_near_miss():
    text = GOOD.replace("depth: 0.2", "dpth: 0.2")
    assert problems(text)[0].startswith("x.yaml:2 dpth: unknown key (did you mean 'depth'?)")


def test_wrong_type_says_what_was_expected():
    text = "name: t\nblocks:\n  - {name: b1, x: 0, z: 0, w: 0.2, h: 0.2, mass: heavy}\n"
    assert problems(text) == [
        "x.yaml:3 blocks[0].mass: expected a number from 0.001 to 10000 (kg), got 'heavy'"
    ]


@pytest.mark.parametrize(
    ("field", "value", "message"),
    [
        ("w", "0", "blocks[0].w: expected a number from 0.001 to 100 (m), got 0"),
        ("h", "-0.1", "blocks[0].h: expected a number from 0.001 to 100 (m), got -0.1"),
        ("mass", "0", "blocks[0].mass: expected a number from 0.001 to 10000 (kg), got 0"),
    ],
)
def test_non_positive_sizes_and_masses(field, value, message):
    row = {"name": "b1", "x": "0", "z": "0", "w": "0.2", "h": "0.2", "mass": "1", field: value}
    text = "name: t\nblocks:\n  - {" + ", ".join(f"{k}: {v}" for k, v in row.items()) + "}\n"
    assert problems(text) == [f"x.yaml:3 {message}"]


def test_duplicate_names():
    text = GOOD.replace("name: b2", "name: b1")
    assert problems(text) == [
        "x.yaml:5 blocks[1].name: duplicate name 'b1' (also blocks[0]); names must be unique"
    ]


def test_overlapping_blocks_name_both():
    text = GOOD.replace("z: 0.2, w: 0.2", "z: 0.15, w: 0.2")
    assert problems(text) == [
        "x.yaml:5 blocks[1]: block 'b2' overlaps block 'b1' (blocks[0]) by 20.0 cm × 5.0 cm; "
        "blocks may touch but not overlap"
    ]


def test_a_tiny_overlap_is_reported_in_millimetres():
    text = GOOD.replace("x: 0.1, z: 0.2", "x: 0.39, z: 0.1999")
    line = problems(text)[0]
    assert "by 1.0 cm × 0.1 mm" in line


def test_floating_block_says_how_far_above_what():
    text = GOOD.replace("z: 0.2, w: 0.2", "z: 0.25, w: 0.2")
    assert problems(text) == [
        "x.yaml:5 blocks[1].z: block 'b2' rests on nothing: its bottom (z = 0.25 m) is "
        "50.0 mm above 'b1' (top at z = 0.2 m)"
    ]


def test_block_below_ground():
    text = GOOD.replace("x: 0.0, z: 0.0", "x: 0.0, z: -0.05")
    assert (
        "x.yaml:4 blocks[0].z: block 'b1' is below the ground (z = -0.05 m); z must be ≥ 0"
        in problems(text)
    )


def test_empty_block_list():
    assert problems("name: t\nblocks: []\n") == [
        "x.yaml:2 blocks: the list is empty; a scene needs at least one block"
    ]


def test_reserved_ground_name():
    text = GOOD.replace("name: b1,", "name: ground,").replace("name: b2,", "name: b2,")
    assert (
        problems(text)[0]
        == "x.yaml:4 blocks[0].name: 'ground' is reserved for the floor; choose another name"
    )


def test_every_problem_is_reported_at_once():
    text = (
        "name: t\nblocks:\n  - {name: b1, x: 0, z: 0, w: 0.2, h: 0.2, mass: heavy}\n"
        "  - {name: b2, x: 0, z: 0, w: -1, h: 0.2, mass: 1}\n"
    )
    lines = problems(text)
    assert [line.split(" ")[1].rstrip(":") for line in lines] == ["blocks[0].mass", "blocks[1].w"]


def test_a_block_smaller_than_the_tolerance_is_rejected():
    text = GOOD.replace("w: 0.2, h: 0.2, mass: 1.0", "w: 0.2, h: 0.002, mass: 1.0")
    assert problems(text) == [
        "x.yaml:5 blocks[1].h: 0.002 m is 2.0 px at px_per_m 1000; a block must span at least "
        "tolerance_px = 3 px"
    ]


def test_unknown_scene_name_suggests_a_bundled_one():
    with pytest.raises(SceneError) as info:
        load_scene("c22")
    assert info.value.lines() == [
        "c22: no such scene file (did you mean 'c2'?); give a path to a .yaml file or one of the "
        "bundled scenes: c1, c2, c3"
    ]


runner = CliRunner()


def test_cli_reports_scene_problems_as_lines_with_exit_code_2(tmp_path):
    bad = tmp_path / "bad.yaml"
    bad.write_text("name: t\nblocks:\n  - {name: b1, x: 0, z: 0, w: 0.2, h: 0.2, mass: heavy}\n")
    result = runner.invoke(app, ["plan", str(bad)])
    assert result.exit_code == 2
    assert (
        result.stderr
        == f"{bad}:3 blocks[0].mass: expected a number from 0.001 to 10000 (kg), got 'heavy'\n"
    )
    assert result.stdout == ""
    assert "Traceback" not in result.output


def test_cli_rejects_an_unknown_target_listing_the_valid_names():
    result = runner.invoke(app, ["plan", "c2", "--target", "b99"])
    assert result.exit_code == 2
    assert result.stderr == (
        "--target: unknown block 'b99' (did you mean 'b9'?); blocks of c2 are "
        "b1, b2, b3, b4, b5, b6, b7, b8, b9, b10, b11, b12, b13, b14, b15\n"
    )


def test_cli_rejects_an_unknown_analyzer():
    result = runner.invoke(app, ["plan", "c2", "--analyzer", "qz"])
    assert result.exit_code == 2
    assert result.stderr.startswith(
        "--analyzer: unknown analyzer 'qz' (did you mean 'qs'?); known: qs"
    )


def test_a_pile_in_depth_reads_with_y_and_d_and_writes_back_to_the_same_scene():
    from disasm.model.scene_write import scene_yaml

    scene = parse_scene(TRUCK_ROW, "row.yaml")
    assert scene.in_depth
    b3 = scene.block("b3")
    assert (b3.y, scene.depth_of(b3)) == (0.1, 0.6)
    text = scene_yaml(scene)
    assert "y: 0.100, z: 0.500, w: 0.400, d: 0.600, h: 0.300" in text
    assert parse_scene(text, "again.yaml") == scene
    flat = parse_scene(GOOD, "x.yaml")  # a 2D pile's file has neither, as it always had
    assert not flat.in_depth and "y:" not in scene_yaml(flat) and "d:" not in scene_yaml(flat)
    # y 0 and the scene's own depth on every block is the same 2D pile
    same = GOOD.replace("w: 0.4,", "y: 0, d: 0.2, w: 0.4,")
    assert parse_scene(same, "x.yaml") == flat


def test_in_depth_blocks_overlap_only_in_volume_and_rest_only_on_an_area():
    beside = TRUCK_ROW.replace("x: 0.0, y: 0.3, z: 0.0", "x: 0.0, y: 0.35, z: 0.0")
    # b2 moved 5 cm back: b3 still rests on it; blocks one behind the other do not overlap
    assert parse_scene(beside, "row.yaml").block("b2").y == 0.35
    assert problems(TRUCK_ROW.replace("y: 0.3, z: 0.0", "y: 0.25, z: 0.0")) == [
        "x.yaml:5 blocks[1]: block 'b2' overlaps block 'b1' (blocks[0]) by 40.0 cm × 5.0 cm × "
        "30.0 cm (x, y, z); blocks may touch but not overlap"
    ]
    # b3 moved to the front row only: b1's top is 0.2 m below it, so it rests on nothing
    floating = TRUCK_ROW.replace("y: 0.1, z: 0.5, w: 0.4, d: 0.6", "y: 0.0, z: 0.5, w: 0.4, d: 0.3")
    assert problems(floating) == [
        "x.yaml:6 blocks[2].z: block 'b3' rests on nothing: its bottom (z = 0.5 m) is 200.0 mm "
        "above 'b1' (top at z = 0.3 m)"
    ]
    assert problems(TRUCK_ROW.replace("y: 0.0, z: 0.0", "y: -0.1, z: 0.0")) == [
        "x.yaml:4 blocks[0].y: block 'b1' stands in front of the pile's front plane (y = -0.1 m); "
        "y is measured from it into the pile and must be ≥ 0"
    ]
    assert problems(TRUCK_ROW.replace("d: 0.3,", "d: 0.002,"))[0].startswith(
        "x.yaml:4 blocks[0].d: 0.002 m is 2.0 px at px_per_m 1000; a block must span at least"
    )
