"""Piles in depth in MuJoCo (issue 25): blocks at their depths, physics that sees the rows the
front view does not, the arm refused a block with others in front of it, and every command
that reads the front camera refusing such a pile in one line."""

from __future__ import annotations

import json

import mujoco
import pytest
from typer.testing import CliRunner

from disasm.cli import app
from disasm.model.scene_file import parse_scene
from disasm.sim.mjcf import block_body, build_tree, to_xml
from disasm.sim.params import DEFAULT

from ..conftest import DEPTH_PULLS, TRUCK_ROW

runner = CliRunner()


@pytest.fixture
def row(tmp_path):
    path = tmp_path / "row.yaml"
    path.write_text(TRUCK_ROW)
    return path


def test_a_block_in_depth_is_built_where_its_y_and_d_put_it():
    scene = parse_scene(TRUCK_ROW, "row.yaml")
    model = mujoco.MjModel.from_xml_string(to_xml(build_tree(scene, DEFAULT)))
    b3 = model.body(block_body("b3"))
    assert b3.pos == pytest.approx([0.2, -0.25 + 0.1 + 0.3, 0.65])  # (x+w/2, -D/2+y+d/2, z+h/2)
    assert model.geom(block_body("b3")).size == pytest.approx([0.2, 0.3, 0.15])


@pytest.mark.parametrize(("pulled", "moved"), [("b1", []), ("b2", ["b3"])])
def test_the_box_on_the_back_row_stays_when_the_front_one_goes_and_falls_with_its_own(
    row, tmp_path, pulled, moved
):
    # from the front, b3 sits over b1 and b2 alike; in depth it rests on b2 alone
    args = ["simulate", str(row), "--block", pulled, "--mode", "vanish", "--json", "--no-log",
            "--out", str(tmp_path / "run")]  # fmt: skip
    result = runner.invoke(app, args)
    assert result.exit_code == (1 if moved else 0), result.output  # 1: something moved
    assert json.loads(result.stdout)["steps"][0]["moved"] == moved


def test_the_arm_is_refused_a_block_with_another_in_front_of_it_before_anything_moves(
    row, tmp_path
):
    """Refused where the pile stands when its turn comes (issue 34: from the world, not the
    file), reported as a pull not made: exit 1, never 2, which is for bad input."""
    result = runner.invoke(app, ["simulate", str(row), "--block", "b2", "--out",
                                 str(tmp_path / "run")])  # fmt: skip
    assert result.exit_code == 1, result.output
    assert ("  b2: NOT PULLED: " + str(row) + ":5 block 'b2' cannot be pulled: b1 stands in front "
            "of it now; take it out first (--sequence b1,b2), or use --mode vanish"
            ) in result.stdout.splitlines()  # fmt: skip
    outcome = json.loads((tmp_path / "run" / "outcome.json").read_text())
    assert outcome["failed"] == ["b2"] and outcome["moved"] == [] and not outcome["clean"]


@pytest.mark.parametrize(
    "args",
    [["perceive", "ROW"], ["plan", "ROW", "--from-render"], ["unload", "ROW", "--no-log"],
     ["evaluate", "ROW", "--mode", "vanish"]],
)  # fmt: skip
def test_what_reads_the_front_camera_refuses_a_pile_in_depth_in_one_line(row, tmp_path, args):
    args = [str(row) if a == "ROW" else a for a in args]
    out = ["--out", str(tmp_path / "out")] if args[0] != "plan" else []
    result = runner.invoke(app, [*args, *out])
    assert result.exit_code == 2, result.output
    last = result.stderr.strip().splitlines()[-1]
    assert "cannot see a pile several rows deep (blocks with y or d)" in last
    assert "evaluate --geometry" in last


@pytest.mark.parametrize(("text", "pulled", "moved"), DEPTH_PULLS)
def test_hand_made_piles_in_depth_in_mujoco(tmp_path, text, pulled, moved):
    path = tmp_path / "pile.yaml"
    path.write_text(text)
    args = ["simulate", str(path), "--block", pulled, "--mode", "vanish", "--json", "--no-log",
            "--out", str(tmp_path / "run")]  # fmt: skip
    result = runner.invoke(app, args)
    assert result.exit_code == (1 if moved else 0), result.output
    assert sorted(json.loads(result.stdout)["steps"][0]["moved"]) == sorted(moved)


@pytest.mark.slow
def test_the_platform_finishes_a_pull_longer_than_the_arms_reach(row, tmp_path):
    """b3 is 0.6 m deep from 0.1 m behind the front plane: a 0.8 m pull. The arm pulls it 0.15 m
    (`arm.ARM_PULL_M`) onto the conveyor nose, and the platform backs away with it for the rest;
    b1, in front of b2, comes out first, and the arm reaches b3 through where b1 stood."""
    from mcap.reader import make_reader

    out = tmp_path / "run"
    result = runner.invoke(app, ["simulate", str(row), "--sequence", "b1,b3", "--out", str(out),
                                 "--no-images", "--json"])  # fmt: skip
    assert result.exit_code == 0, result.output
    doc = json.loads(result.stdout)
    assert doc["completed"] and [s["moved"] for s in doc["steps"]] == [[], []]
    with open(out / "run.mcap", "rb") as f:
        events = [json.loads(m.data)["message"]
                  for _, _, m in make_reader(f).iter_messages(topics=["/events"])]  # fmt: skip
    suction = [e for e in events if e.startswith("suction")]
    assert suction == ["suction on: b1 (6 of pad-3x2's cups)",
                       "suction off: b1 released on the conveyor nose",
                       "suction on: b3 (6 of pad-3x2's cups)",
                       "suction off: b3 released on the conveyor nose"]  # fmt: skip
    assert "b3 taken away by the conveyor" in events


@pytest.mark.slow
def test_evaluate_geometry_judges_a_pile_in_depth_against_mujoco(row, tmp_path):
    """`evaluate --geometry` reads a pile in depth from its contacts (the front camera cannot):
    every block's verdict, in vanish mode, against the simulated pull."""
    out = tmp_path / "ev"
    args = ["evaluate", str(row), "--geometry", "--mode", "vanish", "--analyzer", "lp,qs-front",
            "--workers", "1", "--out", str(out)]  # fmt: skip
    result = runner.invoke(app, args)
    assert result.exit_code == 0, result.stderr
    summary = json.loads((out / "summary.json").read_text())
    trials = summary["configs"]["truck_row"]["trials"]
    assert {b: t["observed"] for b, t in trials.items()} == {"b1": [], "b2": ["b3"], "b3": []}
    assert {b: t["predicted"] for b, t in trials.items()} == {"b1": [], "b2": ["b3"], "b3": []}
    # the front view sees b2's face above b1's, as if it lay on it
    assert summary["analyzers"]["qs-front"]["over_cautious"] == 1
