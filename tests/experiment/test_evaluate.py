"""`disasm evaluate`: counts and matrix cells from trials, the paper comparison, scene
resolution, and a real reduced experiment (C2, vanish mode) through the CLI."""

from __future__ import annotations

import json
from pathlib import Path

import cv2
import numpy as np
import pytest
from mujoco import __version__ as mujoco_version
from typer.testing import CliRunner

from disasm.cli import app
from disasm.errors import InputError, SceneError
from disasm.experiment import Counts, Trial, paper, resolve_suite, results
from disasm.figures import matrix
from disasm.provenance import versions
from disasm.sim.log_reader import read_log

SCENES = Path(__file__).resolve().parents[2] / "scenes"
runner = CliRunner()


def trial(block, predicted=(), observed=(), **displacement_cm):
    return Trial(config="c9", block=block, predicted=tuple(predicted), observed=tuple(observed),
                 displacement_cm=dict(displacement_cm))  # fmt: skip


# ----------------------------------------------------------------------------- pure parts


def test_counts_classify_each_kind_of_trial_once():
    trials = [
        trial("b1"),  # correct safe
        trial("b2", observed=["b5"]),  # dangerous
        trial("b3", predicted=["b6"]),  # over-cautious
        trial("b4", predicted=["b6", "b7"], observed=["b6", "b7"]),  # exact fall
        trial("b5", predicted=["b6"], observed=["b6", "b7"]),  # misses some
        Trial(config="c9", block="b6", predicted=(), observed=(), error="out of reach"),
    ]
    c = Counts.of(trials)
    assert (c.trials, c.errors) == (5, 1)
    assert (c.safe_predicted, c.safe_observed) == (2, 2)
    assert (c.correct_safe, c.dangerous, c.over_cautious, c.exact) == (1, 1, 1, 2)
    assert [results.outcome(t) for t in trials] == [
        "safe", "dangerous", "over-cautious", "exact", "misses some", "error",
    ]  # fmt: skip


def test_matrix_cells_follow_the_papers_three_colours():
    t = trial("b2", predicted=["b5", "b6"], observed=["b6", "b7"])
    assert [results.cell(t, b) for b in ("b2", "b5", "b6", "b7", "b8")] == [
        "pulled", "over", "hit", "miss", "",
    ]  # fmt: skip


def verdict(config, block):
    return next(v for v in paper.VERDICTS if (v.config, v.block) == (config, block))


def test_a_paper_safe_block_that_moved_says_how_far():
    c = paper.compare(verdict("c2", "b3"), trial("b3", observed=["b8"], b8=1.13, b7=0.2), 1.0)
    assert not c.match
    assert c.reason == "in MuJoCo b8 moved 1.1 cm (threshold 1 cm)"


def test_over_prediction_is_not_reproduced_when_the_whole_group_falls():
    group = ["b11", "b14"]
    c = paper.compare(verdict("c1", "b4"), trial("b4", group, group), 1.0)
    assert not c.match and "drops the whole group QS predicts (b11, b14)" in c.reason
    fewer = paper.compare(verdict("c1", "b4"), trial("b4", group, ["b11"]), 1.0)
    assert fewer.match and fewer.reason == ""


def test_the_c2_b10_fact_needs_exactly_b6_and_b7():
    v = verdict("c2", "b10")
    assert paper.compare(v, trial("b10", (), ["b6", "b7"]), 1.0).match
    more = paper.compare(v, trial("b10", (), ["b6", "b7", "b8"]), 1.0)
    assert not more.match and more.reason == "MuJoCo drops b6, b7, b8, the paper b6, b7"
    predicted = paper.compare(v, trial("b10", ["b7"], ["b6", "b7"]), 1.0, " (perceived)")
    assert predicted.reason == "our QS (perceived) predicts b7 falls"


def test_a_collapse_the_paper_saw_that_did_not_happen_names_the_largest_motion():
    c = paper.compare(verdict("c3", "b6"), trial("b6", (), (), b10=0.4, b12=0.05), 1.0)
    assert c.reason == "nothing moved more than 1 cm in MuJoCo (largest: b10, 0.40 cm)"


def test_every_paper_verdict_names_a_block_of_its_configuration(bundled):
    for v in paper.VERDICTS:
        assert v.block in bundled[v.config].names
    assert len({(v.config, v.block) for v in paper.VERDICTS}) == len(paper.VERDICTS)
    for case in paper.PD_CASES:
        assert case.sequence[-1] == case.target


# ----------------------------------------------------------------------------- scenes


def test_the_suite_and_globs_resolve_to_scenes():
    assert resolve_suite(["all-configs"])[0] == "all-configs"
    assert [s.name for s in resolve_suite(["all-configs"])[1]] == ["c1", "c2", "c3"]
    _, scenes = resolve_suite([str(SCENES / "c[23].yaml")])
    assert [s.name for s in scenes] == ["c2", "c3"]


def test_bad_scene_arguments_are_clear_errors(tmp_path):
    with pytest.raises(SceneError, match="no such scene file"):
        resolve_suite(["c4"])
    with pytest.raises(InputError, match="the pattern matches no file"):
        resolve_suite([str(tmp_path / "*.yaml")])
    with pytest.raises(InputError, match="scene name 'c2' is also that of c2"):
        resolve_suite(["c2", str(SCENES / "c2.yaml")])


def test_an_unknown_mode_is_one_line():
    result = runner.invoke(app, ["evaluate", "c2", "--mode", "fly"])
    assert result.exit_code == 2
    assert result.stderr == "--mode: unknown mode 'fly'; use arm or vanish\n"


# ----------------------------------------------------------------------------- the experiment


@pytest.fixture(scope="module")
def c2_vanish(tmp_path_factory):
    out = tmp_path_factory.mktemp("ev") / "c2"
    result = runner.invoke(app, ["evaluate", "c2", *C2_ARGS, "--workers", "2", "--out", str(out),
                                 "--json"])  # fmt: skip
    assert result.exit_code == 0, result.output
    return out, json.loads(result.stdout)


C2_ARGS = ("--mode", "vanish", "--analyzer", "qs,lp")


def without_times(summary: dict) -> dict:
    """The summary but for the one measured time in it."""
    out = json.loads(json.dumps(summary))
    for stats in out["analyzers"].values():
        stats.pop("us_per_call")
    return out


@pytest.mark.slow
@pytest.mark.render
def test_c2_in_vanish_mode_gives_a_matrix_of_15_trials_and_the_papers_b10_collapse(c2_vanish):
    out, summary = c2_vanish
    assert summary["schema_version"] == 1 and summary["suite"] == "c2"
    # what made it: the installed versions, in the summary and the manifest alike
    assert summary["versions"] == versions() and summary["versions"]["mujoco"] == mujoco_version
    manifest = json.loads((out / "manifest.json").read_text())
    assert manifest["schema_version"] == 1 and manifest["versions"] == versions()
    assert (summary["mode"], summary["analyzer"], summary["prediction"]) == (
        "vanish", "qs", "perceived",
    )  # fmt: skip
    c2 = summary["configs"]["c2"]
    assert list(c2["trials"]) == [f"b{i}" for i in range(1, 16)] and c2["relations_match"]
    # the paper's C2 facts, now physical: pulling b10 drops exactly b6 and b7, unpredicted
    b10 = c2["trials"]["b10"]
    assert (b10["predicted"], b10["observed"], b10["run"]) == ([], ["b6", "b7"], "trials/c2/b10")
    assert b10["predicted_by"]["qs"] == [] and {"b6", "b7"} <= set(b10["predicted_by"]["lp"])
    assert c2["trials"]["b2"]["predicted"] == ["b5", "b6", "b7"]
    trials = [
        Trial(
            config="c2",
            block=b,
            predicted=tuple(t["predicted"]),
            observed=tuple(t["observed"]),
            cascade=t.get("cascade", False),
        )
        for b, t in c2["trials"].items()
    ]
    assert c2["counts"] == Counts.of(trials).to_json()
    assert c2["counts"]["dangerous"] >= 1  # b10 at least


@pytest.mark.slow
@pytest.mark.render
def test_pd_sequences_are_executed_and_the_papers_c2_b2_case_is_clean(c2_vanish):
    out, summary = c2_vanish
    pd = {r["target"]: r for r in summary["pd"]}
    assert set(pd) == {b for b, t in summary["configs"]["c2"]["trials"].items() if t["predicted"]}
    b2 = pd["b2"]
    assert b2["sequence"] == ["b6", "b7", "b5", "b2"] and b2["paper_case"] and b2["paper_sequence"]
    assert b2["collapsed"] is False and b2["moved_at_step"] == [[], [], [], []]
    # every run left its own log, and each log tells the same story as the summary
    log = read_log(out / b2["run"] / "run.mcap")
    assert [s["block"] for s in log.outcome["steps"]] == ["b6", "b7", "b5", "b2"]
    assert log.outcome["moved"] == [] and log.outcome["completed"]
    assert len(list(out.glob("trials/c2/*/run.mcap"))) == 15
    assert len(list(out.glob("pd/*/run.mcap"))) == len(pd)


@pytest.mark.slow
@pytest.mark.render
def test_the_report_shows_the_matrix_and_the_paper_comparison(c2_vanish):
    out, summary = c2_vanish
    text = (out / "report.md").read_text()
    assert "![c2 classification matrix](matrix_c2.png)" in text
    assert (
        "| c2 | b10 | QS: safe; simulation: b6 and b7 fall | QS: safe; sim: b6, b7 | yes |" in text
    )
    mismatches = [r for r in summary["paper"] if not r["match"]]
    assert all(r["reason"] for r in mismatches)  # every mismatch says why
    for r in mismatches:
        assert f"| {r['config']} | {r['block']} |" in text and r["reason"] in text
    img = cv2.imread(str(out / "matrix_c2.png"))
    # row b10 (the 10th), columns b6 and b7: red, "seen but not predicted"; b8: white
    y = matrix.TITLE_PX + matrix.LABEL_PX + 9 * matrix.CELL_PX + 5
    xs = [matrix.LABEL_PX + j * matrix.CELL_PX + 5 for j in (5, 6, 7)]
    assert [tuple(int(v) for v in img[y, x]) for x in xs] == [matrix.MISS, matrix.MISS, (255,) * 3]


@pytest.mark.slow
@pytest.mark.render
def test_the_same_seed_gives_the_same_summary_with_one_worker(c2_vanish, tmp_path):
    first, summary = c2_vanish
    result = runner.invoke(
        app, ["evaluate", "c2", *C2_ARGS, "--workers", "1", "--out", str(tmp_path), "--json"]
    )
    assert result.exit_code == 0, result.output
    assert without_times(json.loads(result.stdout)) == without_times(summary)
    assert without_times(json.loads((tmp_path / "summary.json").read_text())) == without_times(
        summary
    )
    assert np.array_equal(
        cv2.imread(str(first / "matrix_c2.png")), cv2.imread(str(tmp_path / "matrix_c2.png"))
    )


@pytest.mark.slow
@pytest.mark.render
def test_analyzers_are_compared_on_the_same_trials(c2_vanish):
    out, summary = c2_vanish
    trials = summary["configs"]["c2"]["trials"]
    stats = summary["analyzers"]
    assert list(stats) == ["qs", "lp"]
    for name, s in stats.items():
        counted = Counts.of(
            [Trial(config="c2", block=b, predicted=tuple(t["predicted_by"][name]),
                   observed=tuple(t["observed"]))
             for b, t in trials.items()]
        ).to_json()  # fmt: skip
        assert {k: s[k] for k in ("trials", "exact", "dangerous", "over_cautious")} == {
            k: counted[k] for k in ("trials", "exact", "dangerous", "over_cautious")
        }
        assert s["us_per_call"] > 0
    # QS misses the b10 collapse the paper reports; statics sees b6 and b7 go
    b10 = trials["b10"]["predicted_by"]
    assert b10["qs"] == [] and {"b6", "b7"} <= set(b10["lp"])
    assert stats["lp"]["dangerous"] < stats["qs"]["dangerous"]
    # both plan (b6, b7, b5, b2) for b2: one run answers both
    lp_pd = stats["lp"]["pd"]
    assert lp_pd["executed"] >= 1 and lp_pd["clean"] == lp_pd["executed"]
    assert not (out / "pd" / "lp" / "c2_b2").exists()
    text = (out / "report.md").read_text()
    assert "## Analyzers compared" in text and (out / "analyzers.png").is_file()
    # the paper's documented QS mistake, and what lp says there instead
    row = "| c2/b10 | QS: safe; simulation: b6 and b7 fall | b6, b7 | *safe* (dangerous) |"
    assert f"{row} {', '.join(b10['lp'])} |" in text


def test_an_analyzer_list_names_each_once():
    result = runner.invoke(app, ["evaluate", "c2", "--analyzer", "qs,lp,qs"])
    assert result.exit_code == 2
    assert result.stderr == "--analyzer: 'qs,lp,qs': name each analyzer once\n"
    result = runner.invoke(app, ["evaluate", "c2", "--analyzer", "qs,lq"])
    assert result.exit_code == 2 and "unknown analyzer 'lq'" in result.stderr


def test_evaluate_runs_in_memory_and_reports_progress_through_hooks(tmp_path, monkeypatch):
    import disasm
    from disasm.experiment import Hooks

    monkeypatch.chdir(tmp_path)
    seen: dict[str, list] = {"jobs": [], "done": [], "planning": []}
    hooks = Hooks(planning=lambda n, names: seen["planning"].append((n, names)),
                  jobs=seen["jobs"].append, done=seen["done"].append)  # fmt: skip
    ev = disasm.evaluate(["c2"], analyzers="qs,qs+", mode="vanish", geometry=True, hooks=hooks)
    trials = {t.block: t for t in ev.configs["c2"].trials}
    assert trials["b10"].predicted_by["qs"] == ()  # the paper's QS calls b10 safe...
    assert set(trials["b10"].observed) == {"b6", "b7"}  # ... and they fall (the paper's Fig. 4)
    assert trials["b10"].predicted_by["qs+"]  # qs+ sees it
    assert seen["planning"] == [(1, "qs, qs+")] and len(seen["done"]) == seen["jobs"][0]
    assert ev.runs == seen["jobs"][0]  # what the report counts, derived from the results
    assert list(tmp_path.iterdir()) == []  # out_dir=None: not a file written
