"""`disasm benchmark`: generate and evaluate in one command, streamed, resumable, the same summary
however it was run."""

from __future__ import annotations

import json
import os
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest
from typer.testing import CliRunner

from disasm.cli import app
from disasm.experiment.stream import STREAM_FILE, read_stream

from .test_evaluate import without_times

runner = CliRunner()
PILES = ("--piles", "3", "--seed", "0", "--blocks", "8..12", "--analyzer", "qs,lp")


def bench(out: Path, *args: str) -> tuple[int, str]:
    result = runner.invoke(app, ["benchmark", *PILES, "--out", str(out), *args])
    return result.exit_code, result.stderr


@pytest.fixture(scope="module")
def whole(tmp_path_factory):
    """The three piles benchmarked in one go, on 2 workers."""
    out = tmp_path_factory.mktemp("whole")
    code, err = bench(out, "--workers", "2")
    assert code == 0, err
    return out


def test_the_benchmark_is_generate_and_evaluate_of_the_same_piles(whole, tmp_path):
    piles = tmp_path / "piles"
    assert runner.invoke(app, ["generate", "--n", "3", "--seed", "0", "--blocks", "8..12",
                               "--out", str(piles)]).exit_code == 0  # fmt: skip
    ev = runner.invoke(app, ["evaluate", f"{piles}/*.yaml", "--analyzer", "qs,lp", "--mode",
                             "vanish", "--geometry", "--pd-budget", "2000", "--out",
                             str(tmp_path / "ev"), "--json"])  # fmt: skip
    assert ev.exit_code == 0, ev.stderr
    evaluated = without_times(json.loads(ev.stdout))
    benchmarked = json.loads((whole / "summary.json").read_text())
    assert "us_per_call" not in benchmarked["analyzers"]["lp"]  # measured: in the manifest
    evaluated.pop("suite"), benchmarked.pop("suite")
    assert benchmarked == evaluated
    for f in sorted(piles.glob("[!.]*")):  # the same scene files, index.json included
        assert (whole / "piles" / f.name).read_text() == f.read_text()
    stream = read_stream(whole / STREAM_FILE)  # the summary is made of the stream alone
    assert sorted(stream.piles) == [0, 1, 2]
    assert [len(stream.piles[i].trials) for i in range(3)] == [
        len(c["trials"]) for c in benchmarked["configs"].values()
    ]


def test_one_worker_gives_the_same_summary(whole, tmp_path):
    code, err = bench(tmp_path, "--workers", "1")
    assert code == 0, err
    assert (tmp_path / "summary.json").read_bytes() == (whole / "summary.json").read_bytes()


def test_a_torn_last_line_is_dropped_and_resume_runs_that_pile_again(whole, tmp_path):
    lines = (whole / STREAM_FILE).read_text().splitlines(keepends=True)
    assert len(lines) == 4  # the header and three piles
    shutil.copytree(whole, tmp_path, dirs_exist_ok=True)  # a copied folder is still disasm's
    (tmp_path / STREAM_FILE).write_text("".join(lines[:3]) + lines[3][: len(lines[3]) // 2])
    stream = read_stream(tmp_path / STREAM_FILE)
    assert stream.torn and len(stream.piles) == 2
    code, err = bench(tmp_path, "--resume")
    assert code == 0, err
    assert "resuming: 2 of 3 piles already in" in err
    assert (tmp_path / "summary.json").read_bytes() == (whole / "summary.json").read_bytes()
    assert not read_stream(tmp_path / STREAM_FILE).torn


def test_resume_refuses_another_benchmarks_folder(whole, tmp_path):
    (tmp_path / STREAM_FILE).write_text((whole / STREAM_FILE).read_text())
    code, err = bench(tmp_path, "--resume", "--pd-budget", "50")
    assert code == 2
    assert err.splitlines()[-1] == (
        f"{tmp_path / STREAM_FILE}: --resume: this folder holds another benchmark (its "
        "pd_budget differ); use another --out, or run without --resume to start over"
    )
    header = (whole / STREAM_FILE).read_text().splitlines(keepends=True)[0]
    (tmp_path / STREAM_FILE).write_text(header + "not json\n")
    code, err = bench(tmp_path, "--resume")
    assert code == 2
    assert err.splitlines()[-1].startswith(f"{tmp_path / STREAM_FILE}:2: not JSON")
    (tmp_path / STREAM_FILE).write_text('{"benchmark": {}}\n')
    code, err = bench(tmp_path, "--resume")
    assert code == 2
    assert err.splitlines()[-1] == (f"{tmp_path / STREAM_FILE}:1: benchmark.seed: expected a "
                                    "whole number, got missing")  # fmt: skip


def test_resume_needs_the_folder():
    result = runner.invoke(app, ["benchmark", *PILES, "--resume"])
    assert result.exit_code == 2
    assert "--resume needs the --out of the benchmark to continue" in result.output


@pytest.mark.slow
def test_a_benchmark_killed_half_way_resumes_to_the_same_summary(whole, tmp_path):
    """SIGKILL, which leaves the process no chance to tidy up, half-way through."""
    env = {**os.environ, "MUJOCO_GL": "egl"}
    cmd = [sys.executable, "-m", "disasm", "benchmark", *PILES, "--workers", "1",
           "--out", str(tmp_path)]  # fmt: skip
    proc = subprocess.Popen(cmd, env=env, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    stream = tmp_path / STREAM_FILE
    deadline = time.monotonic() + 120
    while time.monotonic() < deadline and proc.poll() is None:
        if stream.exists() and stream.read_text().count("\n") >= 2:  # one pile finished
            break
        time.sleep(0.05)
    proc.send_signal(signal.SIGKILL)
    proc.wait()
    kept = read_stream(stream)
    assert 1 <= len(kept.piles) < 3, "the run was not killed half-way"
    assert not (tmp_path / "summary.json").exists()
    code, err = bench(tmp_path, "--resume", "--workers", "2")
    assert code == 0, err
    assert f"resuming: {len(kept.piles)} of 3 piles" in err
    assert (tmp_path / "summary.json").read_bytes() == (whole / "summary.json").read_bytes()


@pytest.mark.slow
def test_on_a_dask_cluster_with_a_worker_killed_mid_run_the_summary_is_the_same(whole, tmp_path):
    distributed = pytest.importorskip("distributed", reason="needs disasm's cluster extra")
    from disasm import api

    with (
        distributed.LocalCluster(
            n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None
        ) as cluster,
        distributed.Client(cluster) as client,
    ):
        killed = []

        def kill_a_worker(_: object) -> None:  # after the first pile, one running a pile dies
            if killed:
                return
            busy = {w for w, tasks in client.processing().items() if tasks}
            nanny = next((n for n in cluster.workers.values() if n.worker_address in busy),
                         next(iter(cluster.workers.values())))  # fmt: skip
            killed.append(nanny.worker_address in busy)
            os.kill(nanny.process.process.pid, signal.SIGKILL)

        address = cluster.scheduler_address
        result = api.benchmark(3, seed=0, blocks=(8, 12), analyzers="qs,lp", out_dir=tmp_path,
                               cluster=address, on_pile=kill_a_worker)  # fmt: skip
    assert killed == [True] and len(result.piles) == 3  # it died with a pile in hand
    assert (tmp_path / "summary.json").read_bytes() == (whole / "summary.json").read_bytes()


def test_resume_refuses_a_pile_of_another_seed_mixed_into_the_stream(whole, tmp_path):
    shutil.copytree(whole, tmp_path, dirs_exist_ok=True)
    lines = (tmp_path / STREAM_FILE).read_text().splitlines(keepends=True)
    pile = json.loads(lines[2])
    pile["name"] = "s1_001"  # a line of seed 1's benchmark pasted in
    lines[2] = json.dumps(pile) + "\n"
    (tmp_path / STREAM_FILE).write_text("".join(lines))
    before = (tmp_path / STREAM_FILE).read_bytes()
    code, err = bench(tmp_path, "--resume")
    assert code == 2
    assert err == (f"{tmp_path / STREAM_FILE}: --resume: s1_001 is not a pile of seed 0; this "
                   "stream was edited or mixed with another benchmark's: run without --resume to "
                   "start over\n")  # fmt: skip
    assert (tmp_path / STREAM_FILE).read_bytes() == before


@pytest.mark.slow
def test_a_benchmark_of_walls_in_depth_judges_every_pull_against_mujoco(tmp_path):
    """`benchmark --style wall3d` (make benchmark-3d, smaller): lp reads the walls in depth,
    qs-front reads their front view, and every trial is a simulated pull."""
    args = ["benchmark", "--style", "wall3d", "--piles", "2", "--seed", "0", "--blocks", "6..12",
            "--analyzer", "lp,qs-front", "--workers", "1", "--out", str(tmp_path)]  # fmt: skip
    result = runner.invoke(app, args)
    assert result.exit_code == 0, result.stderr
    piles = list(read_stream(tmp_path / STREAM_FILE).piles.values())
    trials = [t for p in piles for t in p.trials]
    assert len(trials) == sum(len(p.scene_yaml.split("- {name:")) - 1 for p in piles)
    assert all(t.error is None for t in trials)
    for t in trials:  # lp is never dangerous here: what it calls safe moved nothing
        assert t.predicted_by["lp"] or not t.observed, t
    summary = json.loads((tmp_path / "summary.json").read_text())
    assert list(summary["analyzers"]) == ["lp", "qs-front"]
    assert summary["analyzers"]["lp"]["dangerous"] == 0
