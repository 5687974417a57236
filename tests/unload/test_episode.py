"""Unload episodes: look, decide, pull, look again, in MuJoCo with the camera (issue 15)."""

from __future__ import annotations

import json

import pytest
from typer.testing import CliRunner

from disasm import api
from disasm.cli import app
from disasm.model.scene_file import load_scene
from disasm.unload import Nudge

from ..conftest import SEESAW

runner = CliRunner()


def test_getting_c2s_b2_out_pulls_pds_sequence_with_nothing_else_moving(tmp_path):
    result = runner.invoke(
        app, ["unload", "c2", "--target", "b2", "--out", str(tmp_path), "--json"]
    )
    assert result.exit_code == 0, result.output
    doc = json.loads(result.stdout)
    assert doc["pulled"] == ["b6", "b7", "b5", "b2"] and doc["stop"] == "done"
    assert all(s["moved"] == [] and s["seen"] == [] and not s["replanned"] for s in doc["steps"])
    assert set(doc) >= {"schema_version", "scene", "target", "analyzer", "steps", "pulled",
                        "remaining", "stop"}  # fmt: skip
    assert sorted(doc["remaining"]) == sorted(set(load_scene("c2").names) - set(doc["pulled"]))
    assert json.loads((tmp_path / "episode.json").read_text())["pulled"] == doc["pulled"]
    assert (tmp_path / "strip.png").stat().st_size > 0 and "| 1 | b6 |" in (
        tmp_path / "report.md").read_text()  # fmt: skip


def test_a_nudged_block_is_noticed_and_the_episode_replans_and_goes_on():
    episode = api.unload(load_scene("c2"), "b2", nudges=[Nudge("b7", -0.05)])
    first, second = episode.steps[:2]
    assert first.block == "b6" and first.moved == () and first.nudged == "b7 shifted -5.0 cm"
    assert first.seen == ("b7 moved 5.0 cm",)  # what the camera saw, not what the hook did
    assert second.replanned and episode.stop == "done" and episode.pulled[-1] == "b2"
    assert not episode.clean  # something moved that no pull explains


def test_a_nudge_stops_where_a_neighbour_is_in_the_way():
    episode = api.unload(load_scene("c2"), "b2", nudges=[Nudge("b7", 0.05)])
    assert episode.steps[0].nudged == "b7 shifted +1.0 cm of +5.0 cm asked: a block is in the way"


def test_a_seesaw_holding_two_weights_stops_at_once_and_says_why():
    episode = api.unload(SEESAW, analyzer="lp")
    assert episode.pulled == () and episode.stop == "no safe block"
    assert episode.blocked_by["left"] == ("plank", "right")
    risky = api.unload(SEESAW, analyzer="lp", accept_risk=True, max_pulls=1)
    assert risky.steps[0].risk and risky.steps[0].predicted and risky.stop == "max pulls"


@pytest.mark.slow
def test_lp_nominal_unloads_c2_and_its_b10_step_drops_b6_and_b7_as_the_paper_says():
    episode = api.unload(load_scene("c2"), analyzer="lp-nominal")
    b10 = next(s for s in episode.steps if s.block == "b10")
    assert set(b10.moved) == {"b6", "b7"} and b10.predicted == ()
    assert {"b6 moved", "b7 moved"} <= {" ".join(w.split()[:2]) for w in b10.seen}
    after = episode.steps[episode.steps.index(b10) + 1]
    assert after.replanned  # the camera's surprise made it search again
    assert episode.stop == "done" and not episode.clean


@pytest.mark.slow
def test_lp_cannot_empty_c2_and_names_the_step_that_blocks_it():
    episode = api.unload(load_scene("c2"), analyzer="lp")
    assert episode.stop == "no safe block" and not episode.clean
    assert all(s.moved == () for s in episode.steps)  # every pull it did make was safe
    assert set(episode.blocked_by) == set(episode.remaining) and all(episode.blocked_by.values())


@pytest.mark.slow
@pytest.mark.parametrize("mass_range", ["1,1", "0.9,1.1"])
def test_lp_robust_told_the_true_masses_as_a_range_drops_nothing_from_c2(mass_range):
    """Issue 33 (e0f61da): with the range 1-1 (or 0.9-1.1, which holds C2's true masses)
    lp-robust searched the corners without lp's margin, called b10 safe, and pulling it
    dropped b6 and b7 in MuJoCo. Now it answers as lp: every pull it makes moves nothing."""
    episode = api.unload(load_scene("c2"), analyzer="lp-robust", mass_range=mass_range,
                         log=False)  # fmt: skip
    assert all(s.moved == () for s in episode.steps), [(s.block, s.moved) for s in episode.steps]


def test_the_same_episode_twice_is_the_same_episode():
    a, b = (api.unload(load_scene("c3"), "b11", analyzer="qs").to_json() for _ in range(2))
    a.pop("wall_s"), b.pop("wall_s")
    assert a == b


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (("--nudge", "b7"), "--nudge: expected B:DX[@K] such as b7:0.05 or b7:-0.05@2"),
        (("--nudge", "zz:0.1"), "--nudge: unknown block 'zz'"),
        (("--target", "b99"), "--target: unknown block 'b99'"),
        (("--mode", "fly"), "--mode: unknown mode 'fly'; use arm or vanish"),
    ],
)
def test_bad_unload_options_get_one_clear_line(args, message, tmp_path):
    result = runner.invoke(app, ["unload", "c2", "--out", str(tmp_path), *args])
    assert result.exit_code == 2
    assert result.stderr.splitlines()[0].startswith(message) and "Traceback" not in result.output


def test_the_episode_log_holds_every_decision_and_is_valid_for_foxglove(tmp_path):
    from jsonschema import Draft202012Validator

    from disasm.sim.log import EPISODE_TOPICS, SCHEMAS, TOPICS

    from ..sim.test_foxglove import read_all

    api.unload(load_scene("c2"), "b2", nudges=[Nudge("b13", -0.05)], out_dir=tmp_path)
    schemas, messages, _ = read_all(tmp_path / "episode.mcap")
    for topic, schema_name in {**TOPICS, **EPISODE_TOPICS}.items():
        assert json.loads(schemas[schema_name]) == SCHEMAS[schema_name]
        validator = Draft202012Validator(SCHEMAS[schema_name])
        for doc in messages.get(topic, []):
            errors = sorted(validator.iter_errors(doc), key=str)
            assert not errors, f"{topic}: {errors[0].message} at {list(errors[0].path)}"
    assert len(messages["/camera/decision"]) == len(messages["/disasm/step"]) == 4
    second = messages["/camera/decision/segments"][1]  # the look after the nudge
    red = [p for p in second["points"] if p["outline_color"]["g"] < 0.5]
    assert len(red) == 1  # b13, outlined in red where the camera saw it moved
    assert min(p["x"] for p in red[0]["points"]) == pytest.approx(
        (0.88 - 0.05 + 0.3) * 500, abs=1.5
    )  # its left edge, 5 cm left: C2's camera, 500 px/m
    (episode,) = messages["/disasm/episode"]
    assert episode == json.loads((tmp_path / "episode.json").read_text())
    logged = runner.invoke(app, ["log", str(tmp_path / "episode.mcap")])
    assert logged.exit_code == 0, logged.output
    assert "episode: done; something moved unexpectedly" in logged.stdout
    assert "nudge (test hook): b13 shifted -5.0 cm" in logged.stdout


@pytest.mark.slow
def test_the_arm_gets_c2s_b2_out_driving_between_pulls_with_nothing_else_moving():
    episode = api.unload(load_scene("c2"), "b2", mode="arm")
    assert episode.pulled == ("b6", "b7", "b5", "b2") and episode.clean
    # the platform drove there and back (out of the camera's view) for every pull
    assert all(s.drove_m > 1.0 for s in episode.steps)


def test_several_piles_and_analyzers_make_a_benchmark_table(tmp_path):
    out = tmp_path / "bench"
    args = ["unload", "c3", "c1", "--analyzer", "qs,none", "--out", str(out), "--workers", "2"]
    result = runner.invoke(app, args)
    assert result.exit_code == 0, result.output
    lines = result.stdout.splitlines()
    assert lines[0].startswith("| analyzer | piles unloaded, no collapse | blocks lost")
    rows = {r["analyzer"]: r for r in json.loads((out / "summary.json").read_text())["rows"]}
    assert set(rows) == {"qs", "none"} and rows["qs"]["piles"] == 2
    assert rows["qs"]["pulls"] == 30 and rows["qs"]["clean"] == 2  # C1 and C3: 15 blocks each
    episode = json.loads((out / "episodes" / "c1" / "none.json").read_text())
    assert episode["pulled"][:3] == ["b15", "b13", "b14"]  # the baseline: the highest first


def test_a_benchmark_takes_no_target():
    result = runner.invoke(app, ["unload", "c1", "c2", "--target", "b2"])
    assert result.exit_code == 2
    assert result.stderr.startswith("--target/--nudge: a benchmark (several scenes or analyzers)")


def test_a_block_the_arm_cannot_reach_stops_the_episode_and_says_why():
    from ..conftest import scene_of

    tall = scene_of([(f"t{k}", 0.0, 0.7 * k, 0.5, 0.7, 3.0) for k in range(4)], name="tall")
    episode = api.unload(tall, mode="arm")
    (step,) = episode.steps
    assert step.block == "t3" and "cannot be reached" in step.failed
    assert episode.stop == "pull failed" and episode.pulled == () and not episode.clean
    assert set(episode.remaining) == {"t0", "t1", "t2", "t3"}  # seen again, all still there
