"""Random piles: valid, deterministic, described, and at rest in the real simulation."""

from __future__ import annotations

import json

import pytest
from typer.testing import CliRunner

from disasm.cli import app
from disasm.experiment.generate import STYLES, Draw, draw_scene, features
from disasm.model.scene import scene_problems
from disasm.model.scene_file import load_scene, parse_scene
from disasm.model.scene_write import scene_yaml

from ..conftest import BRIDGE, COUNTERWEIGHT, TOWER

runner = CliRunner()


@pytest.mark.parametrize("style", STYLES)
def test_draws_are_valid_and_the_same_for_the_same_seed(style):
    draw = Draw((8, 20), style)
    for index in range(6):
        scene = draw_scene(3, index, draw)
        assert not scene_problems(scene)
        assert 8 <= len(scene.blocks) <= 20
        assert scene == draw_scene(3, index, draw)
    assert draw_scene(3, 0, draw) != draw_scene(3, 1, draw)
    assert draw_scene(3, 0, draw) != draw_scene(3, 0, draw, attempt=1)


def test_a_scene_file_reads_back_to_the_same_scene():
    scene = draw_scene(0, 4)
    again = parse_scene(scene_yaml(scene), "x.yaml")
    assert again == scene
    assert again.description == scene.description


def test_features_of_hand_worked_piles():
    assert features(TOWER)["tower"] == 1
    assert features(BRIDGE)["bridge"] == 1  # the plank on both posts
    cw = features(COUNTERWEIGHT)
    assert cw["counterweight"] == 1 and cw["overhang"] == 1  # the beam, held by w


def test_bad_options_are_one_line_each(tmp_path):
    cases = [
        (["--blocks", "1..5"], "--blocks: expected N..M with 2 <= N <= M <= 200, got '1..5'"),
        (["--blocks", "9..x"], "--blocks: expected N..M with 2 <= N <= M <= 200, got '9..x'"),
        (["--style", "pyramid"], "--style: unknown style 'pyramid'; use packed, shifted, "
         "irregular, mixed or wall3d"),
    ]  # fmt: skip
    for args, message in cases:
        result = runner.invoke(app, ["generate", "--out", str(tmp_path / "x"), *args])
        assert result.exit_code == 2 and result.stderr == message + "\n"
    a_file = tmp_path / "file"
    a_file.write_text("")
    result = runner.invoke(app, ["generate", "--out", str(a_file)])
    assert result.exit_code == 2
    why = "is a file, not a folder; name a new or empty folder"
    assert result.stderr == f"--out: '{a_file}' {why}\n"


@pytest.mark.slow
def test_generated_piles_stay_at_rest_and_do_not_depend_on_the_workers(tmp_path):
    from disasm.sim.runner import rest_problem

    outs = []
    for workers in ("1", "2"):
        out = tmp_path / workers
        args = ["generate", "--n", "4", "--seed", "7", "--blocks", "8..12", "--out", str(out),
                "--workers", workers]  # fmt: skip
        result = runner.invoke(app, args)
        assert result.exit_code == 0, result.output
        assert "wrote 4 piles" in result.stdout
        outs.append(out)
    index = json.loads((outs[0] / "index.json").read_text())
    assert [p["style"] for p in index["piles"]] == ["packed", "shifted", "irregular", "packed"]
    for pile in index["piles"]:
        first, second = ((o / pile["file"]).read_text() for o in outs)
        assert first == second
        scene = load_scene(outs[0] / pile["file"])
        assert rest_problem(scene) is None  # MuJoCo itself: the pile stays put
        assert pile["features"] == features(scene)


def test_walls_in_depth_are_valid_two_or_three_rows_deep_and_the_same_every_time():
    from disasm.experiment.generate import WALL_STYLE

    draw = Draw((6, 40), WALL_STYLE)
    spans = 0
    for index in range(30):
        wall = draw_scene(5, index, draw)
        assert not scene_problems(wall) and wall.in_depth
        assert 6 <= len(wall.blocks) <= 40 and wall == draw_scene(5, index, draw)
        ground = [b for b in wall.blocks if b.z == 0.0]
        assert any(b.y >= 0.2 - 0.03 for b in ground)  # a second row, behind the first
        assert max(b.y + wall.depth_of(b) for b in wall.blocks) <= 3 * 0.6  # three at most
        spans += sum(b.w > 0.6 or wall.depth_of(b) > 0.6 for b in wall.blocks)
        assert all(1.0 <= b.mass <= 15.0 for b in wall.blocks)
        assert parse_scene(scene_yaml(wall), "w.yaml") == wall
    assert spans > 0  # some cartons span two columns or two rows


def test_the_bonded_wall_is_a_valid_pile_three_rows_deep():
    """make bench's 240-carton wall: 0.4 m deep cartons in three rows that touch and never
    overlap (it once gave them the scene's 1.2 m, and the rows overlapped in volume)."""
    from disasm.experiment.walls import bonded_wall
    from disasm.model.contacts import contacts_of

    wall = bonded_wall()
    assert len(wall.blocks) == 240 and not scene_problems(wall)
    assert parse_scene(scene_yaml(wall), "wall.yaml") == wall
    con = contacts_of(wall)
    assert con.lies_on["b31"] == ("b1",)  # the half carton at the left end of the second course
    assert ("b1", "b11") in con.side_y  # the front row's carton against the one behind it


@pytest.mark.sim
def test_a_wall_whose_carton_leans_onto_a_neighbour_is_redrawn():
    """Pile 60 of seed 0, attempt 3: carton b7 rests 4.8 cm past its support's back edge, and
    b9 stands 17 mm behind it. MuJoCo tips b7 about 1.8 degrees onto b9, within the at-rest
    check's 1 cm and 5 degrees, so the check alone keeps the wall; its file would describe a
    b7 touching nothing behind. The generator redraws it, and what it keeps does not lean."""
    from disasm.experiment.generate import LEAN_DEG, WALL_STYLE, leans, settled_pile
    from disasm.sim.settled import Settled

    draw = Draw((6, 40), WALL_STYLE)
    leaning = draw_scene(0, 60, draw, attempt=3)
    settled = Settled.of(leaning)
    assert settled.problem is None and 1.0 < settled.turned_deg < 5.0
    assert leans(leaning, settled)
    kept, world = settled_pile(0, 60, draw, 200)
    assert kept.attempts == 5 and kept.scene != leaning  # attempt 3 was the old pick
    assert world.turned_deg <= LEAN_DEG and not leans(kept.scene, world)


def test_generate_wall3d_writes_walls_at_rest(tmp_path):
    out = tmp_path / "walls"
    args = ["generate", "--n", "2", "--style", "wall3d", "--blocks", "6..16", "--workers", "1",
            "--out", str(out)]  # fmt: skip
    result = runner.invoke(app, args)
    assert result.exit_code == 0, result.output
    walls = [load_scene(p) for p in sorted(out.glob("s0_*.yaml"))]
    assert len(walls) == 2 and all(w.in_depth for w in walls)
    assert "y: " in (out / "s0_000.yaml").read_text()
    # the default analyzers include lp-maxset, which reasons on 2D piles only: refused up front
    refused = runner.invoke(app, ["benchmark", "--piles", "1", "--style", "wall3d", "--out",
                                  str(tmp_path / "b")])  # fmt: skip
    assert refused.exit_code == 2 and not (tmp_path / "b").exists()
    from disasm.reasoning import IN_DEPTH

    assert refused.stderr.strip().splitlines()[-1] == (
        "--analyzer: lp-maxset, lp-maxset-nominal reason on 2D piles only; for piles several "
        f"rows deep use {', '.join(IN_DEPTH)} (docs/depth.md)")  # fmt: skip
    assert "lp-robust" in IN_DEPTH and "sim" in IN_DEPTH


def test_wall_counts_no_wall_can_have_are_refused_before_anything_runs(tmp_path):
    """Issue 33: `--style wall3d --blocks 100..200 --max-attempts 1` ran for ever (e0f61da): a
    wall has at most 90 cells, and the draw loop ignored --max-attempts."""
    for command in (["generate", "--n", "1"], ["benchmark", "--piles", "1"]):
        out = tmp_path / command[0]
        result = runner.invoke(app, [*command, "--style", "wall3d", "--blocks", "100..200",
                                     "--max-attempts", "1", "--out", str(out)])  # fmt: skip
        assert result.exit_code == 2, result.output
        assert result.stderr.startswith("--blocks: 100..200: a wall3d wall has at most 90 cartons")
        assert not out.exists()


def test_counts_a_style_rarely_draws_give_up_after_a_bounded_number_of_draws():
    from disasm.experiment.generate import MAX_DRAWS, WALL_STYLE, NoPileAtRest

    with pytest.raises(NoPileAtRest, match=f"no wall3d draw had 85..90 blocks in {MAX_DRAWS} "):
        draw_scene(0, 0, Draw((85, 90), WALL_STYLE))
