"""What the analyzers are told of the masses (issue 26): the scene file's ranges, --masses and
--mass-range, each hostile value one line; the world keeps the scene's masses."""
# ruff: noqa: E501 - the table of cases reads best one case a line

from __future__ import annotations

import json

import pytest
from typer.testing import CliRunner

from disasm.cli import app
from disasm.errors import InputError
from disasm.model.geometry import geometric_relations
from disasm.model.masses import parse_masses, told, told_scene
from disasm.model.scene_file import load_scene, parse_scene
from disasm.model.scene_write import scene_yaml

from ..conftest import CORE_ONLY

runner = CliRunner()
PILE = """name: t
{top}blocks:
  - {{name: b1, x: 0, z: 0, w: 0.4, h: 0.3, mass: 4{b1}}}
  - {{name: b2, x: 0, z: 0.3, w: 0.4, h: 0.2, mass: 2}}
"""


def pile(top: str = "", b1: str = "") -> str:
    return PILE.format(top=top, b1=b1)


def test_ranges_in_the_file_read_back_and_a_blocks_own_wins_over_the_factor():
    scene = parse_scene(pile("mass_range_factor: [0.5, 2]\n", ", mass_range: [3, 6]"), "t.yaml")
    assert scene.mass_ranges() == {"b1": (3.0, 6.0), "b2": (1.0, 4.0)}
    assert parse_scene(scene_yaml(scene), "again.yaml") == scene
    assert parse_scene(pile(), "t.yaml").mass_ranges() == {}


@pytest.mark.parametrize(
    ("top", "b1", "message"),
    [
        ("", ", mass_range: [6, 3]", "t.yaml:3 blocks[0].mass_range: [6, 3] kg: the low end is above the high one"),
        ("", ", mass_range: [5, 6]", "t.yaml:3 blocks[0].mass_range: [5, 6] kg does not hold the block's own mass (4 kg), which is what the world weighs"),
        ("", ", mass_range: [.nan, 6]", "t.yaml:3 blocks[0].mass_range[0]: expected a number from 0.001 to 10000 (kg), got .nan"),
        ("", ", mass_range: [-1, 6]", "t.yaml:3 blocks[0].mass_range[0]: expected a number from 0.001 to 10000 (kg), got -1"),
        ("", ", mass_range: 5", "t.yaml:3 blocks[0].mass_range: expected [low, high], two numbers, got '5'"),
        ("", ", mass_range: [1, 2, 3]", "t.yaml:3 blocks[0].mass_range: expected [low, high], two numbers, got a list of 3"),
        ("mass_range_factor: [2, 0.5]\n", "", "t.yaml mass_range_factor: [2, 0.5]: the low end is above the high one"),
        ("mass_range_factor: [0, 2]\n", "", "t.yaml:2 mass_range_factor[0]: expected a number from 0.001 to 1000 (times the mass), got 0"),
    ],
)  # fmt: skip
def test_a_hostile_range_in_the_file_is_one_line(top, b1, message):
    with pytest.raises(InputError) as caught:
        parse_scene(pile(top, b1), "t.yaml")
    assert message in [str(p) for p in caught.value.problems], caught.value.problems


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (["--masses", "dens"], "--masses: 'dens': unknown masses 'dens'; use scene, density[:KG_PER_M3] or jitter:PCT[:SEED]"),
        (["--masses", "density:-5"], "--masses: 'density:-5': '-5' is not a number from 0.001 to 100000 (kg/m^3)"),
        (["--masses", "density:nan"], "--masses: 'density:nan': 'nan' is not a number from 0.001 to 100000 (kg/m^3)"),
        (["--masses", "jitter:120"], "--masses: 'jitter:120': '120' is not a number from 0 to 95 (%)"),
        (["--masses", "jitter:10:-1"], "--masses: 'jitter:10:-1': the seed '-1' is not a whole number from 0 to 4,294,967,295"),
        # issue 33: int() of a superscript was a traceback; 2^32 passed where --seed refuses it
        (["--masses", "jitter:5:²"], "--masses: 'jitter:5:²': the seed '²' is not a whole number from 0 to 4,294,967,295"),
        (["--masses", "jitter:5:4294967296"], "--masses: 'jitter:5:4294967296': the seed '4294967296' is not a whole number from 0 to 4,294,967,295"),
        (["--masses", "jitter:5:٣"], "--masses: 'jitter:5:٣': the seed '٣' is not a whole number from 0 to 4,294,967,295"),
        (["--mass-range", "2,0.5"], "--mass-range: '2,0.5': LO is above HI"),
        (["--mass-range", "nan,2"], "--mass-range: 'nan,2': 'nan' is not a number from 0.001 to 1000 (times the mass)"),
        (["--mass-range", "-1,2"], "--mass-range: '-1,2': '-1' is not a number from 0.001 to 1000 (times the mass)"),
        (["--mass-range", "0.5"], "--mass-range: '0.5': give LO,HI, two factors on the told masses, e.g. 0.5,2"),
    ],
)  # fmt: skip
def test_hostile_masses_options_are_one_line_and_exit_2_before_anything_runs(
    tmp_path, args, message
):
    commands = [["plan", "c2"]]
    if not CORE_ONLY:  # evaluate and benchmark check the renderer first, which loads MuJoCo
        commands += [["evaluate", "c1", "--out", str(tmp_path / "e")],
                     ["benchmark", "--piles", "1", "--out", str(tmp_path / "b")]]  # fmt: skip
    for command in commands:
        result = runner.invoke(app, [*command, *args])
        assert result.exit_code == 2 and result.stderr.strip() == message, (command, result.stderr)
    assert not any(tmp_path.iterdir())  # refused before a folder was made


def test_density_and_jitter_change_what_is_told_not_the_scene():
    scene = load_scene("c2")
    rel = geometric_relations(scene)
    dense = told(rel, scene, parse_masses("density:200"))
    b1 = scene.block("b1")
    assert dense.mass["b1"] == pytest.approx(200 * b1.w * b1.h * scene.depth)
    assert rel.mass["b1"] == b1.mass and dense.extent == rel.extent  # geometry and input untouched
    jittered = told(rel, scene, parse_masses("jitter:20:7"))
    shares = [jittered.mass[b] / rel.mass[b] for b in scene.names]
    assert all(0.8 <= s <= 1.2 for s in shares) and len(set(shares)) == len(shares)
    assert told(rel, scene, parse_masses("jitter:20:7")).mass == jittered.mass  # the same draw
    assert told(rel, scene, parse_masses("jitter:20:8")).mass != jittered.mass
    assert told(rel, scene, parse_masses("scene")) is rel
    ranged = told_scene(scene, parse_masses("density", "0.5,2"))
    assert ranged.mass_ranges()["b1"] == pytest.approx((0.5 * 100 * b1.w * b1.h * scene.depth,
                                                        2 * 100 * b1.w * b1.h * scene.depth))  # fmt: skip


def test_plan_says_what_it_was_told_and_json_records_it():
    result = runner.invoke(app, ["plan", "c2", "--analyzer", "lp-robust", "--masses", "density",
                                 "--mass-range", "0.5,2"])  # fmt: skip
    assert result.exit_code == 0
    assert result.stdout.splitlines()[1] == ("masses told: density:100, range 0.5-2 (the "
                                             "simulation weighs the scene's)")  # fmt: skip
    doc = json.loads(runner.invoke(app, ["plan", "c2", "-t", "b1", "--json", "--masses",
                                         "density:110"]).stdout)  # fmt: skip
    assert (doc["masses"], doc["density_kg_m3"], doc["mass_range_factor"]) == ("density", 110, None)
    plain = json.loads(runner.invoke(app, ["plan", "c2", "-t", "b1", "--json"]).stdout)
    assert "masses" not in plain  # a plain run's answer is what it always was


def test_a_common_factor_on_the_told_masses_changes_no_verdict():
    """Issue 33: density:0.01 floored every told mass at 1 g, so C2's blocks all weighed the
    same and b4 was called safe (density:1 and sim say it drops six). Told densities five
    orders apart, every analyzer's survey of C2 is the same."""
    scene = load_scene("c2")
    rel = geometric_relations(scene)
    from disasm.model.relations import Pile
    from disasm.reasoning import get_analyzer

    tiny = told(rel, scene, parse_masses("density:0.01"))
    assert tiny.mass["b1"] == pytest.approx(0.01 * scene.block("b1").w * scene.block("b1").h
                                            * scene.depth)  # fmt: skip
    for name in ("qs", "qs+", "lp", "lp-nominal", "lp-maxset", "lp-robust", "lp-sampled"):
        analyzer = get_analyzer(name)
        verdicts = []
        for density in ("0.01", "1", "100000"):
            rel_told = told(rel, scene, parse_masses(f"density:{density}", "0.5,2"))
            verdicts.append([analyzer.falls(Pile.of(rel_told), b) for b in rel.names])
        assert verdicts[0] == verdicts[1] == verdicts[2], name
    lp = get_analyzer("lp")
    assert lp.falls(Pile.of(tiny), "b4") == {"b9", "b11", "b12", "b13", "b14", "b15"}


def test_help_names_both_options():
    text = runner.invoke(app, ["plan", "--help"]).stdout
    assert "--masses" in text and "--mass-range" in text and "jitter:PCT[:SEED]" in text
