"""Hostile scene files (issue 12): each gives one clear line and exit 2, never a traceback."""
# ruff: noqa: E501 - the table of cases reads best one case a line

from __future__ import annotations

import json
from pathlib import Path

import pytest
from typer.testing import CliRunner

from disasm.cli import app
from disasm.model.scene import MAX_FILE_BYTES
from disasm.model.scene_file import parse_scene

from ..conftest import mounted_tmpfs, run_measured

runner = CliRunner()
GOOD = "{name: b1, x: 0, z: 0, w: 0.2, h: 0.2, mass: 1}"


def plan(tmp_path, text: str):
    path = tmp_path / "hostile.yaml"
    path.write_text(text)
    return runner.invoke(app, ["plan", str(path)]), path


def one_block(**fields: str) -> str:
    row = {"name": "b1", "x": "0", "z": "0", "w": "0.2", "h": "0.2", "mass": "1", **fields}
    return "name: t\nblocks:\n  - {" + ", ".join(f"{k}: {v}" for k, v in row.items()) + "}\n"


@pytest.mark.parametrize(
    ("text", "message"),
    [
        (one_block(x="!!float abc"), "blocks[0].x: expected a number from -1000 to 1000 (m), got 'abc'"),
        (one_block(mass="!foo 0"), "blocks[0].mass: expected a number from 0.001 to 10000 (kg), got '0' tagged !foo"),
        (one_block(mass="!!timestamp 2001-99-99"), "blocks[0].mass: expected a number from 0.001 to 10000 (kg), got '2001-99-99'"),
        (one_block(w="1" + "0" * 309), "blocks[0].w: expected a number from 0.001 to 100 (m), got 1000000000000000000000000000000000000000… (310 characters)"),
        (one_block(mass="1.0e-300"), "blocks[0].mass: expected a number from 0.001 to 10000 (kg), got 1.0e-300"),
        (one_block(mass="1.0e308"), "blocks[0].mass: expected a number from 0.001 to 10000 (kg), got 1.0e308"),
        (one_block(mass=".nan"), "blocks[0].mass: expected a number from 0.001 to 10000 (kg), got .nan"),
        (one_block(name='"ground\\n"'), "blocks[0].name: expected a block name"),
        (one_block(name="b" * 65), "blocks[0].name: expected a block name"),
        ("name: t\nfriction: 1.0e300\nblocks:\n  - " + GOOD + "\n", "friction: expected a number from 0 to 10 (Coulomb coefficient), got 1.0e300"),
        ("name: t\ntolerance_px: 100000\nblocks:\n  - " + GOOD + "\n", "tolerance_px: expected a whole number from 2 to 1000"),
        ("name: t\nblocks:\n  - " + GOOD + "\n  - {<<: {a: 1}, name: b2}\n", "blocks[1]: keys must be names, got '<<'"),
        ("name: t\n!!python/name:os.system : 1\nblocks:\n  - " + GOOD + "\n", "keys must be names"),
    ],
)  # fmt: skip
def test_a_hostile_value_is_one_line_and_exit_2(tmp_path, text, message):
    result, path = plan(tmp_path, text)
    assert result.exit_code == 2, result.output
    assert isinstance(result.exception, SystemExit)  # a clean exit, no other exception
    (line,) = [ln for ln in result.stderr.splitlines() if message in ln]
    assert line.startswith(f"{path}:")


def test_yaml_1_1_exponents_without_a_dot_are_numbers():
    scene = parse_scene(one_block(mass="1e-3", w="2e-1"), "x.yaml")
    assert scene.blocks[0].mass == 0.001 and scene.blocks[0].w == 0.2


def test_a_scene_file_beyond_the_size_cap_is_refused_before_it_is_read(tmp_path):
    result, path = plan(tmp_path, "# " + "x" * MAX_FILE_BYTES + "\n")
    assert result.exit_code == 2
    assert result.stderr == (
        f"{path}: the file has more than {MAX_FILE_BYTES:,} bytes; a scene file may have "
        f"{MAX_FILE_BYTES:,}\n"
    )


@pytest.mark.parametrize("device", ["/dev/zero", "/dev/urandom"])
def test_a_device_as_scene_or_camera_is_read_with_a_bound(device, tmp_path):
    """Issue 33: `perceive PICTURE --camera /dev/zero` read until memory ran out (the size
    check used stat, which says 0 for a device; e0f61da)."""
    code, err, kib, seconds = run_measured(["plan", device])
    assert code == 2 and kib < 500_000 and seconds < 20
    assert err == (f"{device}: the file has more than {MAX_FILE_BYTES:,} bytes; a scene file may "
                   f"have {MAX_FILE_BYTES:,}\n")  # fmt: skip
    from disasm.errors import SceneError
    from disasm.perception.camera import MAX_FILE_BYTES as CAMERA_BYTES
    from disasm.perception.camera import load_camera

    with pytest.raises(SceneError, match=f"more than {CAMERA_BYTES:,} bytes"):
        load_camera(Path(device))


def run_main(monkeypatch, capsys, *args: str) -> tuple[int, str]:
    """The console entry point itself (usage errors are formatted there, not by typer)."""
    from disasm.cli import main

    monkeypatch.setattr("sys.argv", ["disasm", *args])
    with pytest.raises(SystemExit) as exit_info:
        main()
    return exit_info.value.code, capsys.readouterr().err


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (("simulate", "c2", "-b", "b10", "--pull-friction", "nan"), "disasm simulate: Invalid value for '--pull-friction': nan is not a number from 0 to 10 (Coulomb coefficient) (see disasm simulate --help)"),
        (("simulate", "c2", "-b", "b10", "--pull-friction", "-1"), "disasm simulate: Invalid value for '--pull-friction': -1 is not a number from 0 to 10 (Coulomb coefficient)"),
        (("simulate", "c2", "-b", "b10", "--moved-cm", "nan", "--moved-deg", "nan"), "disasm simulate: Invalid value for '--moved-cm': nan is not a number from 0.01 to 100 (cm)"),
        (("simulate", "c2", "-b", "b10", "--moved-cm", "-1"), "disasm simulate: Invalid value for '--moved-cm': -1 is not a number from 0.01 to 100 (cm)"),
        (("evaluate", "c2", "--moved-deg", "inf"), "disasm evaluate: Invalid value for '--moved-deg': inf is not a number from 0.01 to 180 (degrees)"),
        (("perceive", "c2", "--noise", "-1"), "disasm perceive: Invalid value for '--noise': -1 is not a number from 0 to 255 (grey levels)"),
        (("perceive", "c2", "--noise", "nan"), "disasm perceive: Invalid value for '--noise': nan is not a number from 0 to 255 (grey levels)"),
        (("perceive", "c2", "--blur", "-3"), "disasm perceive: Invalid value for '--blur': -3 is not a number from 0 to 99 (pixels)"),
        (("perceive", "c2", "--blur", "100001"), "disasm perceive: Invalid value for '--blur': 100001 is not a number from 0 to 99 (pixels)"),
        # click's wording differs between versions ("No such option: --bogus" / "… '--bogus'.")
        (("plan", "c2", "--bogus"), "disasm plan: No such option"),
    ],
)  # fmt: skip
def test_a_bad_option_is_one_line_and_exit_2(monkeypatch, capsys, tmp_path, args, message):
    monkeypatch.chdir(tmp_path)
    code, err = run_main(monkeypatch, capsys, *args)
    assert code == 2
    assert err.count("\n") == 1 and err.startswith(message), err
    assert list(tmp_path.iterdir()) == []  # nothing written


@pytest.mark.sim
def test_a_run_that_goes_unstable_stops_with_an_error_instead_of_hanging(tmp_path, monkeypatch):
    """`--pull-friction nan` used to loop for ever: MuJoCo resets data.time on NaN."""
    from disasm.errors import SimulationError
    from disasm.model.scene_file import load_scene
    from disasm.sim.runner import simulate

    monkeypatch.chdir(tmp_path)  # MuJoCo would write MUJOCO_LOG.TXT here
    with pytest.raises(SimulationError, match="became unstable"):
        simulate(load_scene("c2"), ["b13"], mode="arm", out_dir=tmp_path / "run",
                 pull_friction=float("nan"), images=False)  # fmt: skip
    outcome = json.loads((tmp_path / "run" / "outcome.json").read_text())
    assert outcome["completed"] is False and "became unstable" in outcome["error"]
    assert not (tmp_path / "MUJOCO_LOG.TXT").exists()


@pytest.mark.slow  # a million sequences, by design
def test_pd_on_a_tall_tower_stops_at_its_default_budget_and_says_so(tmp_path):
    """A 20-block tower grew PD's failed list to 24 GB; now a million sequences bound it."""
    rows = [f"  - {{name: b{i + 1}, x: 0, z: {i / 10:.1f}, w: 0.3, h: 0.1, mass: 1}}"
            for i in range(20)]  # fmt: skip
    result, _ = plan(tmp_path, "name: tower\nblocks:\n" + "\n".join(rows) + "\n")
    assert result.exit_code == 0  # the survey: only b20 comes off at once
    path = tmp_path / "hostile.yaml"
    result = runner.invoke(app, ["plan", str(path), "--target", "b1"])
    assert result.exit_code == 1
    assert result.stderr == (
        "pd gave up: 1000000 sequences used, no answer (PD keeps every failed sequence in "
        "memory, so it stops at a million; --planner optimal gives the same answer with far "
        "fewer)\n"
    )
    result = runner.invoke(app, ["plan", str(path), "--target", "b1", "--planner", "optimal"])
    assert result.exit_code == 0 and "sequence: b20 -> b19 ->" in result.stdout


def test_a_file_with_many_mistakes_prints_twenty_and_the_count(tmp_path):
    rows = [f"  - {{name: b{i}, x: {i}, z: 5, w: 0.1, h: 0.1, mass: 1}}" for i in range(50)]
    result, _ = plan(tmp_path, "name: f\nblocks:\n" + "\n".join(rows) + "\n")
    lines = result.stderr.splitlines()
    assert result.exit_code == 2 and len(lines) == 21
    assert lines[-1] == "… and 31 more problems"  # 50 blocks in the air, a bitmap too large


def _start(args: list[str], until: str):
    """Start `python -m disasm ARGS` and return it once a stderr line starts with `until`."""
    import subprocess
    import sys

    proc = subprocess.Popen([sys.executable, "-m", "disasm", *args], stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True)  # fmt: skip
    seen = []
    while not seen or not seen[-1].startswith(until):
        line = proc.stderr.readline()
        assert line, f"ended before '{until}': {''.join(seen)}"
        seen.append(line)
    return proc


@pytest.mark.slow
def test_sigterm_closes_the_log_like_ctrl_c(tmp_path):
    import signal

    from mcap.reader import make_reader

    proc = _start(["simulate", "c2", "--sequence", "b13,b14", "--out", str(tmp_path)],
                  "[1/2] b13: pulling")  # fmt: skip
    proc.send_signal(signal.SIGTERM)
    _, err = proc.communicate(timeout=60)
    assert proc.returncode == 130, err
    with open(tmp_path / "run.mcap", "rb") as f:
        assert make_reader(f).get_summary() is not None  # finished and readable
    assert json.loads((tmp_path / "outcome.json").read_text())["interrupted"] is True
    shown = runner.invoke(app, ["log", str(tmp_path / "run.mcap")]).stdout
    assert shown.splitlines()[-1] == "outcome: interrupted before its end; moved: none"


@pytest.mark.slow
def test_sigkill_of_evaluate_leaves_no_worker_running(tmp_path):
    import signal
    import time

    import psutil

    proc = _start(["evaluate", "c2", "--mode", "vanish", "--workers", "2", "--out",
                   str(tmp_path / "ev")], "simulating")  # fmt: skip
    time.sleep(1.0)  # let the pool start its workers
    workers = psutil.Process(proc.pid).children(recursive=True)
    assert workers, "no worker processes to watch"
    proc.send_signal(signal.SIGKILL)
    proc.wait(timeout=10)
    _, alive = psutil.wait_procs(workers, timeout=5)
    assert not alive, f"{len(alive)} workers outlived their parent by 5 s"
    # a rerun into the same folder gives a clean run's summary (nothing stale survives)
    args = ["evaluate", "c2", "--mode", "vanish", "--workers", "2", "--json"]
    again = runner.invoke(app, [*args, "--out", str(tmp_path / "ev")])
    clean = runner.invoke(app, [*args, "--out", str(tmp_path / "clean")])
    assert again.exit_code == clean.exit_code == 0

    def without_times(text: str) -> dict:
        summary = json.loads(text)
        for stats in summary["analyzers"].values():
            stats.pop("us_per_call")
        return summary

    assert without_times(again.stdout) == without_times(clean.stdout)
    assert (
        json.loads((tmp_path / "ev" / "summary.json").read_text())["configs"]
        == json.loads(clean.stdout)["configs"]
    )


@pytest.mark.slow
def test_sigterm_of_evaluate_leaves_no_summary_that_looks_finished(tmp_path):
    import signal

    out = tmp_path / "ev"
    proc = _start(["evaluate", "c2", "--mode", "vanish", "--out", str(out)], "simulating")
    proc.send_signal(signal.SIGTERM)
    _, err = proc.communicate(timeout=60)
    assert proc.returncode == 130, err
    assert "interrupted: no report written" in err
    assert not (out / "summary.json").exists() and not (out / "report.md").exists()


@pytest.mark.sim
def test_a_rerun_into_the_same_folder_leaves_nothing_of_the_earlier_run(tmp_path):
    out = tmp_path / "run"
    args = ["simulate", "c2", "-b", "b6", "--mode", "vanish", "--out", str(out)]
    assert runner.invoke(app, args).exit_code == 0
    (out / "notes.txt").write_text("mine")  # not ours: it stays
    result = runner.invoke(app, [*args, "--no-log"])
    assert result.exit_code == 0, result.output
    assert (f"removed what an earlier run left in {out}: outcome.json, manifest.json, run.mcap, "
            "scene.xml") in result.stderr  # fmt: skip
    assert sorted(p.name for p in out.iterdir()) == [
        ".disasm", "manifest.json", "notes.txt", "outcome.json", "scene.xml",
    ]  # fmt: skip
    assert json.loads((out / "outcome.json").read_text())["mcap"] is None


@pytest.mark.sim
def test_every_bad_file_of_an_evaluation_is_reported_at_once(tmp_path):
    (tmp_path / "a.yaml").write_text("name: a\nblocks: 3\n")
    (tmp_path / "b.yaml").write_text(one_block(mass="heavy"))
    result = runner.invoke(app, ["evaluate", str(tmp_path / "a.yaml"), str(tmp_path / "b.yaml")])
    assert result.exit_code == 2
    assert [line.split(" ")[0] for line in result.stderr.splitlines()] == [
        f"{tmp_path / 'a.yaml'}:2", f"{tmp_path / 'b.yaml'}:3",
    ]  # fmt: skip


@pytest.mark.render
def test_trials_that_could_not_run_are_named_and_the_exit_code_is_4(tmp_path):
    """A pile that is not at rest used to give 'trials 0', nothing on stderr and exit 0."""
    path = tmp_path / "topple.yaml"
    path.write_text("name: topple\nblocks:\n  - {name: b1, x: 0, z: 0, w: 0.4, h: 0.2, mass: 2}\n"
                    "  - {name: b2, x: 0.3, z: 0.2, w: 0.4, h: 0.2, mass: 2}\n")  # fmt: skip
    out = tmp_path / "ev"
    result = runner.invoke(app, ["evaluate", str(path), "--mode", "vanish", "--out", str(out)])
    assert result.exit_code == 4, result.output
    lines = result.stderr.splitlines()
    assert "topple/b1: not run: scene topple is not stable at rest: b2 moved" in "\n".join(lines)
    assert lines[-1].startswith("3 trials could not be run")
    summary = json.loads((out / "summary.json").read_text())
    assert summary["configs"]["topple"]["counts"]["errors"] == 2
    assert "not stable at rest" in summary["configs"]["topple"]["trials"]["b2"]["error"]


@pytest.mark.sim
def test_a_cut_off_log_says_so(tmp_path):
    out = tmp_path / "run"
    runner.invoke(app, ["simulate", "c2", "-b", "b6", "--mode", "vanish", "--out", str(out)])
    whole = (out / "run.mcap").read_bytes()
    cut = tmp_path / "cut.mcap"
    cut.write_bytes(whole[: len(whole) // 2])
    result = runner.invoke(app, ["log", str(cut)])
    assert result.exit_code == 2
    assert result.stderr == (
        f"{cut}: cannot read this MCAP file: the file is cut off after {len(whole) // 2:,} bytes "
        "(no footer): its writer was killed or the disk filled up\n"
    )


@pytest.fixture
def full_disk(tmp_path):
    """A 64 kB tmpfs: a run's log fills it (needs root, as here and in CI)."""
    yield from mounted_tmpfs(tmp_path / "small", "size=64k")


@pytest.mark.sim
def test_a_full_disk_is_one_line_and_leaves_nothing_that_looks_finished(full_disk):
    from disasm.atomic import write_text
    from disasm.errors import EnvironmentProblem

    out = full_disk / "run"
    result = runner.invoke(app, ["simulate", "c2", "-b", "b6", "--mode", "vanish", "--out",
                                 str(out)])  # fmt: skip
    assert result.exit_code == 3, result.output
    assert result.stderr.splitlines()[-1] == (
        f"{out}: cannot write the run: the disk is full; its log is cut off and no outcome.json "
        "claims it finished"
    )
    assert not (out / "outcome.json").exists()
    shown = runner.invoke(app, ["log", str(out / "run.mcap")])
    assert shown.exit_code == 2 and "the file is cut off after" in shown.stderr
    # summary.json and the other records: whole or absent, never a truncated file
    with pytest.raises(EnvironmentProblem, match="the disk is full; nothing was left there"):
        write_text(full_disk / "summary.json", "x" * 200_000)
    assert sorted(p.name for p in full_disk.iterdir()) == ["run"]


@pytest.mark.sim
def test_unload_on_a_full_disk_is_one_line_and_exit_3(full_disk):
    """Issue 33 (e0f61da): mcap's finish raised, the command ended in a traceback with exit 1
    (the README gives 3 for a full disk), and a torn episode.mcap was left unsaid."""
    out = full_disk / "u"
    result = runner.invoke(app, ["unload", "c2", "--target", "b2", "--out", str(out)])
    assert result.exit_code == 3, result.output
    assert result.stderr.splitlines()[-1] == (
        f"{out / 'episode.mcap'}: cannot write the episode's log: the disk is full; it is cut "
        "off and no episode.json claims the episode finished"
    )
    assert not (out / "episode.json").exists()
    shown = runner.invoke(app, ["log", str(out / "episode.mcap")])
    assert shown.exit_code == 2 and "the file is cut off after" in shown.stderr


def test_a_long_scene_name_is_the_scene_s_fault_not_out_s(tmp_path):
    result, path = plan(tmp_path, "name: " + "s" * 300 + "\nblocks:\n  - " + GOOD + "\n")
    assert result.exit_code == 2
    assert result.stderr.startswith(f"{path}:1 name: expected a scene name")


def test_workers_are_capped_at_the_cores(tmp_path):
    import os

    from disasm.experiment.parallel import parallel_map, usable_cores

    pids = parallel_map(_pid, list(range(12)), workers=1000)
    assert 1 <= len(set(pids)) <= usable_cores() and os.getpid() not in pids


def _pid(_: int) -> int:
    import os
    import time

    time.sleep(0.2)  # long enough that every worker of the pool takes a task
    return os.getpid()


def test_a_bad_cluster_address_writes_nothing(monkeypatch, capsys, tmp_path):
    monkeypatch.chdir(tmp_path)
    code, err = run_main(monkeypatch, capsys, "evaluate", "c2", "--cluster", "bogus", "--out",
                         str(tmp_path / "ev"))  # fmt: skip
    assert code == 2 and err == (
        "disasm evaluate: Invalid value for '--cluster': 'bogus' is not a scheduler address "
        "like tcp://HOST:8786 (see disasm evaluate --help)\n"
    )
    assert list(tmp_path.iterdir()) == []


@pytest.mark.slow
def test_after_sigkill_a_rerun_of_simulate_into_the_same_folder_is_a_clean_run(tmp_path):
    import signal

    args = ["simulate", "c2", "--sequence", "b13,b14", "--json", "--no-images"]
    proc = _start([*args, "--out", str(tmp_path / "run")], "[1/2] b13: pulling")
    proc.send_signal(signal.SIGKILL)
    proc.wait(timeout=10)
    again = runner.invoke(app, [*args, "--out", str(tmp_path / "run")])
    clean = runner.invoke(app, [*args, "--out", str(tmp_path / "clean")])
    assert again.exit_code == clean.exit_code == 0

    def same(text: str) -> dict:
        doc = json.loads(text)
        doc.pop("wall_seconds")
        return doc

    assert same(again.stdout) == same(clean.stdout)


FAR = """name: far
depth: 0.4
blocks:
  - {name: b1, x: 0.0, y: 0.0, z: 0.0, w: 0.4, d: 0.4, h: 0.3, mass: 5}
  - {name: b2, x: 999.0, y: 0.0, z: 0.0, w: 0.4, d: 0.3, h: 0.3, mass: 5}
"""
FINE = """name: fine
px_per_m: 100000
depth: 0.4
blocks:
  - {name: b1, x: 0.0, y: 0.0, z: 0.0, w: 0.4, d: 0.4, h: 0.3, mass: 5}
  - {name: b2, x: 0.0, y: 0.1, z: 0.3, w: 0.4, d: 0.3, h: 0.3, mass: 5}
"""


def test_pictures_and_rasters_of_a_pile_in_depth_have_a_pixel_budget(tmp_path):
    """Issue 33 (e0f61da): `plan` of two cartons 999 m apart with --png took 52 s and 7 GB,
    then printed libpng's errors; qs-front at 100 000 px/m asked for a 12 GiB array."""
    import cv2

    far, fine = tmp_path / "far.yaml", tmp_path / "fine.yaml"
    far.write_text(FAR)
    fine.write_text(FINE)
    picture = tmp_path / "far.png"
    code, err, kib, seconds = run_measured(["plan", far, "--png", picture], timeout=60)
    assert code == 0 and kib < 500_000 and seconds < 20 and err == f"wrote {picture}\n", err
    height, width = cv2.imread(str(picture)).shape[:2]
    assert width * height < 10_000_000
    result = runner.invoke(app, ["plan", str(fine), "--analyzer", "qs-front"])
    assert result.exit_code == 2 and result.stderr == (
        f"{fine} px_per_m: its bitmap would be 40,010 × 60,010 px; lower px_per_m (at most "
        "40,000,000 pixels)\n")  # fmt: skip
