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
