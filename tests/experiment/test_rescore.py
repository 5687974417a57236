"""`disasm benchmark --from`: a benchmark's piles judged again by analyzers told other masses,
against the same simulated trials (issue 26)."""

from __future__ import annotations

import json

import pytest
from typer.testing import CliRunner

from disasm.cli import app

runner = CliRunner()
PILES = ("--piles", "3", "--seed", "0", "--blocks", "8..12", "--analyzer", "qs,lp")

pytestmark = pytest.mark.sim


@pytest.fixture(scope="module")
def source(tmp_path_factory):
    out = tmp_path_factory.mktemp("source")
    result = runner.invoke(app, ["benchmark", *PILES, "--out", str(out), "--workers", "1"])
    assert result.exit_code == 0, result.stderr
    return out


def judged(source, out, *args):
    result = runner.invoke(app, ["benchmark", "--from", str(source), "--out", str(out),
                                 "--workers", "1", *args])  # fmt: skip
    assert result.exit_code == 0, result.stderr
    return json.loads((out / "summary.json").read_text()), result


def test_told_the_scene_the_analyzers_say_what_they_said_and_sim_is_the_truth(source, tmp_path):
    before = json.loads((source / "summary.json").read_text())
    after, _ = judged(source, tmp_path / "scene", "--analyzer", "qs,lp,sim")
    assert after["masses"] == {"masses": "scene", "mass_range_factor": None}
    for config, c in after["configs"].items():
        for block, t in c["trials"].items():
            old = before["configs"][config]["trials"][block]
            assert t["observed"] == old["observed"]  # the same trials, not simulated again
            for a in ("qs", "lp"):
                assert t["predicted_by"][a] == old["predicted_by"][a], (config, block, a)
            assert t["predicted_by"]["sim"] == t["observed"], (config, block)


def test_told_density_and_a_range_lp_robust_has_witnesses_and_every_file_says_so(source, tmp_path):
    out = tmp_path / "range"
    after, result = judged(source, out, "--analyzer", "lp,lp-robust", "--masses", "density:110",
                           "--mass-range", "0.5,2")  # fmt: skip
    told = {"masses": "density", "density_kg_m3": 110.0, "mass_range_factor": [0.5, 2.0]}
    assert after["masses"] == told
    assert json.loads((out / "manifest.json").read_text())["masses"] == told
    witness = json.loads((out / "witness.json").read_text())
    assert witness["masses"] == told and set(witness["analyzers"]) <= {"lp-robust"}
    robust, lp = after["analyzers"]["lp-robust"], after["analyzers"]["lp"]
    assert robust["dangerous"] <= lp["dangerous"]  # the ranges can only add falls
    assert "masses told: density:110, range 0.5-2" in result.stdout


def test_from_never_writes_over_the_benchmark_it_judges(source, tmp_path):
    before = {p.name: p.read_bytes() for p in source.iterdir() if p.is_file()}
    result = runner.invoke(app, ["benchmark", "--from", str(source), "--out", str(source),
                                 "--analyzer", "lp"])  # fmt: skip
    assert result.exit_code == 2, result.stderr
    assert result.stderr.strip().startswith(f"--out: '{source}' would write over the benchmark")
    assert {p.name: p.read_bytes() for p in source.iterdir() if p.is_file()} == before


def test_from_refuses_resume_and_a_folder_with_no_benchmark(tmp_path):
    result = runner.invoke(app, ["benchmark", "--from", str(tmp_path), "--resume",
                                 "--out", str(tmp_path / "o")])  # fmt: skip
    assert result.exit_code == 2 and "--resume continues a benchmark" in result.stderr
    result = runner.invoke(app, ["benchmark", "--from", str(tmp_path), "--out",
                                 str(tmp_path / "o")])  # fmt: skip
    assert result.exit_code == 2 and len(result.stderr.strip().splitlines()) == 1
    assert "piles.jsonl" in result.stderr and not (tmp_path / "o").exists()
    result = runner.invoke(app, ["benchmark", "--from", str(tmp_path), "--piles", "3",
                                 "--seed", "2", "--out", str(tmp_path / "o")])  # fmt: skip
    assert result.exit_code == 2 and result.stderr.strip() == (
        "--piles, --seed: do not apply to --from: the piles, their draw and their trials are the "
        "earlier benchmark's")  # fmt: skip


# Issue 33: hostile streams. Each was a traceback, a wrong count or a silent answer (e0f61da).
def hostile(source, tmp_path, edit):
    """A copy of the source's piles.jsonl with its lines edited by `edit(lines)`."""
    lines = (source / "piles.jsonl").read_text().splitlines()
    folder = tmp_path / "edited"
    folder.mkdir()
    (folder / "piles.jsonl").write_text(edit([json.loads(line) for line in lines]))
    return folder


def joined(docs, torn=""):
    return "".join(json.dumps(d) + "\n" for d in docs) + torn


def _no_params(docs):
    del docs[0]["benchmark"]["params"]
    return joined(docs)


def _string_seed(docs):
    docs[0]["benchmark"]["seed"] = "zero"
    return joined(docs)


def _string_index(docs):
    docs[1]["index"] = "one"
    return joined(docs)


def _nested(docs):
    return joined(docs[:1]) + "[" * 5000 + "]" * 5000 + "\n"


def _stray_block(docs):
    docs[1]["trials"][0]["block"] = "b99"
    return joined(docs)


def _twice(docs):
    return joined([*docs, docs[1]])


@pytest.mark.parametrize(("edit", "line", "message"), [
    (_no_params, 1, "benchmark.params: expected a mapping, got missing"),
    (_string_seed, 1, 'benchmark.seed: expected a whole number, got str "zero"'),
    (_string_index, 2, 'not a pile result (index "one" is not a whole number)'),
    (_nested, 2, "not a benchmark line: nested too deeply"),
    (_stray_block, 2, "a trial names b99, which its scene does not have"),
    (_twice, 5, "is given twice (first on line 2); a benchmark has each pile once"),
])  # fmt: skip
def test_a_hostile_stream_is_one_line_naming_its_line_and_nothing_is_written(
    source, tmp_path, edit, line, message
):
    folder = hostile(source, tmp_path, edit)
    out = tmp_path / "out"
    result = runner.invoke(app, ["benchmark", "--from", str(folder), "--out", str(out),
                                 "--analyzer", "lp", "--workers", "1"])  # fmt: skip
    assert result.exit_code == 2, result.output
    assert result.stderr.startswith(f"{folder / 'piles.jsonl'}:{line}"), result.stderr
    assert message in result.stderr and len(result.stderr.strip().splitlines()) == 1
    assert not out.exists()


def test_a_torn_last_line_and_other_versions_are_said_and_recorded(source, tmp_path):
    def edit(docs):
        docs[0]["benchmark"]["versions"]["mujoco"] = "3.9.0"
        return joined(docs, torn='{"index": 7, "na')

    folder = hostile(source, tmp_path, edit)
    out = tmp_path / "out"
    after, result = judged(folder, out, "--analyzer", "lp")
    said = result.stderr
    assert "warning: " in said and "last line was cut off" in said
    assert "warning: its trials were simulated with mujoco 3.9.0 (today " in said
    manifest = json.loads((out / "manifest.json").read_text())
    assert manifest["trials_simulated_with"]["mujoco"] == "3.9.0"
    assert manifest["source_torn_line_left_out"] is True
    assert len(after["configs"]) == 3


def test_from_refuses_another_benchmark_or_evaluation_as_its_out(source, tmp_path):
    """`--from A --out B`, B another benchmark: its summary, report and manifest were
    replaced (only the source was protected)."""
    other = tmp_path / "other"
    assert (
        runner.invoke(
            app,
            [
                "benchmark",
                "--piles",
                "1",
                "--seed",
                "4",
                "--blocks",
                "8..9",
                "--analyzer",
                "qs",
                "--out",
                str(other),
            ],
        ).exit_code
        == 0
    )
    before = {p.name: p.read_bytes() for p in other.iterdir() if p.is_file()}
    result = runner.invoke(app, ["benchmark", "--from", str(source), "--out", str(other),
                                 "--analyzer", "lp"])  # fmt: skip
    assert result.exit_code == 2 and "holds a benchmark (piles.jsonl)" in result.stderr
    assert {p.name: p.read_bytes() for p in other.iterdir() if p.is_file()} == before
    evaluated = tmp_path / "evaluated"
    assert runner.invoke(app, ["evaluate", "c1", "--geometry", "--mode", "vanish",
                               "--out", str(evaluated)]).exit_code in (0, 1)  # fmt: skip
    result = runner.invoke(app, ["benchmark", "--from", str(source), "--out", str(evaluated),
                                 "--analyzer", "lp"])  # fmt: skip
    assert result.exit_code == 2 and "holds the results of `disasm evaluate" in result.stderr
    again = tmp_path / "again"  # a judgement's own folder may be judged into again
    judged(source, again, "--analyzer", "lp")
    judged(source, again, "--analyzer", "qs")


def test_from_an_empty_folder_name_is_refused(tmp_path):
    result = runner.invoke(app, ["benchmark", "--from", "", "--out", str(tmp_path / "o")])
    assert result.exit_code == 2 and "is empty (an unset variable?)" in result.stderr
    assert not (tmp_path / "o").exists()


def test_a_second_judgement_into_a_folder_in_use_is_refused_at_once(source, tmp_path):
    from disasm.outputs import claim

    out = tmp_path / "busy"
    with claim(out, ("summary.json",), command="disasm benchmark --from elsewhere"):
        result = runner.invoke(app, ["benchmark", "--from", str(source), "--out", str(out),
                                     "--analyzer", "sim"])  # fmt: skip
    assert result.exit_code == 2 and "is in use by disasm benchmark --from elsewhere" in (
        result.stderr)  # fmt: skip
    assert "judging" not in result.stderr  # refused before a pile was judged
