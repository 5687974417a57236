"""`disasm simulate`, `disasm log`, `disasm view`: outputs, the MCAP log, every bad input."""

from __future__ import annotations

import base64
import json
import os
import re
import signal
import subprocess
import sys

import cv2
import mujoco
import numpy as np
import pytest
import scipy
from mcap.reader import make_reader
from typer.testing import CliRunner

from disasm.cli import app
from disasm.sim.log import TOPICS

runner = CliRunner()


def simulate(*args: str):
    return runner.invoke(app, ["simulate", *args])


def test_vanish_json_shape(tmp_path):
    result = simulate("c2", "--block", "b10", "--mode", "vanish", "--out", str(tmp_path), "--json")
    assert result.exit_code == 1  # something moved
    doc = json.loads(result.stdout)
    assert doc["schema_version"] == 1 and doc["scene"] == "c2" and doc["mode"] == "vanish"
    (step,) = doc["steps"]
    assert step["block"] == "b10" and step["moved"] == ["b6", "b7"]
    assert set(step["displacement"]) == {f"b{i}" for i in range(1, 16)} - {"b10"}
    assert step["displacement"]["b7"] > 0.01 and step["displacement"]["b15"] < 0.01
    assert doc["moved"] == ["b6", "b7"] and doc["collapsed"] is True
    assert doc["completed"] is True and doc["error"] is None
    assert doc["thresholds"] == {"moved_m": 0.01, "moved_deg": 5.0}
    assert doc["mcap"] == "run.mcap"  # relative to the run folder
    assert doc["sim_seconds"] > 2 and doc["wall_seconds"] > 0
    for name in ("scene.xml", "manifest.json", "run.mcap", "outcome.json"):
        assert (tmp_path / name).is_file()
    assert json.loads((tmp_path / "outcome.json").read_text())["moved"] == ["b6", "b7"]
    manifest = json.loads((tmp_path / "manifest.json").read_text())
    assert manifest["schema_version"] == 1
    # the versions the run really used
    assert (manifest["versions"]["mujoco"], manifest["versions"]["numpy"]) == (
        mujoco.__version__, np.__version__,
    )  # fmt: skip
    assert manifest["versions"]["opencv"].startswith(cv2.__version__)
    assert manifest["versions"]["scipy"] == scipy.__version__


def test_version_names_disasm_and_its_libraries():
    from importlib.metadata import version

    highspy_version = version("highspy")
    result = runner.invoke(app, ["--version"])
    assert result.exit_code == 0
    assert re.fullmatch(
        rf"disasm 0\.1\.0 \(Python [\d.]+, MuJoCo {re.escape(mujoco.__version__)}, NumPy "
        rf"{re.escape(np.__version__)}, OpenCV [\d.]+, SciPy [\d.]+, highspy "
        rf"{re.escape(highspy_version)}, mcap [\d.]+; \S+\)\n",
        result.stdout,
    )


def test_the_mcap_log_reads_back_with_the_foxglove_schemas(tmp_path):
    simulate("c2", "-b", "b6", "--mode", "vanish", "--out", str(tmp_path), "--seed", "7")
    with open(tmp_path / "run.mcap", "rb") as f:
        reader = make_reader(f)
        summary = reader.get_summary()
        schemas = {summary.schemas[c.schema_id].name for c in summary.channels.values()}
        assert schemas == set(TOPICS.values())
        assert {c.message_encoding for c in summary.channels.values()} == {"json"}
        manifest = next(r for r in reader.iter_metadata() if r.name == "manifest").metadata
        assert json.loads(manifest["seed"]) == 7 and json.loads(manifest["mode"]) == "vanish"
        by_topic: dict[str, list] = {}
        for _, channel, message in reader.iter_messages():
            by_topic.setdefault(channel.topic, []).append(
                (message.log_time, json.loads(message.data))
            )
    frames = by_topic["/camera/front"]
    duration = (frames[-1][0] - frames[0][0]) / 1e9
    assert len(frames) >= 5 * duration  # at least 5 frames per simulated second
    jpeg = base64.b64decode(frames[0][1]["data"])
    img = cv2.imdecode(np.frombuffer(jpeg, np.uint8), cv2.IMREAD_COLOR)
    assert img.shape == (480, 640, 3) and frames[0][1]["format"] == "jpeg"
    scene = by_topic["/scene"][0][1]
    cubes = {e["id"]: e["cubes"][0]["size"] for e in scene["entities"] if e["cubes"]}
    assert cubes["block/b4"] == pytest.approx({"x": 0.54, "y": 0.3, "z": 0.4})  # full edge lengths
    deletions = [d["id"] for _, m in by_topic["/scene"][1:] for d in m["deletions"]]
    assert deletions == ["block/b6"]
    tf = by_topic["/tf"][0][1]["transforms"]
    assert {t["child_frame_id"] for t in tf} >= {f"block/b{i}" for i in range(1, 16)}
    events = [m["message"] for _, m in by_topic["/events"]]
    assert events[0] == "pile at rest" and events[-1] == "after b6: moved nothing"
    (outcome,) = [m for _, m in by_topic["/disasm/outcome"]]
    assert outcome["collapsed"] is False and outcome["steps"][0]["block"] == "b6"


def test_log_command_summarises_a_run(tmp_path):
    simulate("c2", "-b", "b10", "--mode", "vanish", "--out", str(tmp_path))
    out = runner.invoke(app, ["log", str(tmp_path / "run.mcap")]).stdout
    assert "/camera/front    foxglove.CompressedImage" in out
    assert out.splitlines()[-1] == "outcome: collapsed; moved: b6, b7"


def test_log_of_a_broken_file_is_a_clear_error(tmp_path):
    bad = tmp_path / "bad.mcap"
    bad.write_bytes(b"not an mcap file")
    result = runner.invoke(app, ["log", str(bad)])
    assert result.exit_code == 2 and result.stderr.startswith(f"{bad}: cannot read this MCAP file")


def test_same_seed_same_result(tmp_path):
    docs = []
    for run in ("a", "b"):
        result = simulate(
            "c3",
            "-b",
            "b14",
            "--mode",
            "vanish",
            "--out",
            str(tmp_path / run),
            "--json",
            "--no-log",
        )
        doc = json.loads(result.stdout)
        docs.append({k: v for k, v in doc.items() if k not in ("wall_seconds", "mcap")})
    assert docs[0] == docs[1]


def test_thresholds_are_configurable(tmp_path):
    result = simulate("c2", "-b", "b10", "--mode", "vanish", "--out", str(tmp_path), "--json",
                      "--no-log", "--moved-cm", "50", "--moved-deg", "120")  # fmt: skip
    doc = json.loads(result.stdout)
    assert doc["thresholds"] == {"moved_m": 0.5, "moved_deg": 120.0}
    assert doc["moved"] == []  # b6 and b7 fall, but less than half a metre and 120 degrees


def test_unknown_block_lists_the_valid_ones():
    result = simulate("c2", "--block", "b16")
    assert result.exit_code == 2
    assert result.stderr.startswith("--block: unknown block 'b16' (did you mean ")
    assert result.stderr.endswith(
        "blocks of c2 are " + ", ".join(f"b{i}" for i in range(1, 16)) + "\n"
    )


def test_block_and_sequence_are_exclusive_and_sequences_have_no_repeats():
    assert simulate("c2").stderr.startswith("--block/--sequence: give exactly one")
    assert simulate("c2", "--sequence", "b6,b7,b6").stderr == (
        "--sequence: b6 appears twice; a block can be taken off once\n"
    )


def test_unwritable_output_folder(tmp_path):
    blocker = tmp_path / "file"
    blocker.write_text("")
    result = simulate("c2", "-b", "b6", "--mode", "vanish", "--out", str(blocker / "run"))
    assert result.exit_code == 2
    assert result.stderr.startswith(f"--out: cannot write to '{blocker / 'run'}'")
    assert result.stderr.count("\n") == 1


def test_pile_not_at_rest_is_a_clear_error(tmp_path):
    scene = tmp_path / "tip.yaml"
    scene.write_text(
        "name: tip\nblocks:\n  - {name: post, x: 0, z: 0, w: 0.1, h: 0.4, mass: 2}\n"
        "  - {name: beam, x: 0, z: 0.4, w: 0.8, h: 0.1, mass: 3}\n"
    )
    result = simulate(str(scene), "-b", "beam", "--mode", "vanish", "--out", str(tmp_path / "o"))
    assert result.exit_code == 2
    assert result.stderr.startswith("scene tip is not stable at rest: beam moved ")
    assert result.stderr.count("\n") == 1
    outcome = json.loads((tmp_path / "o" / "outcome.json").read_text())
    assert outcome["completed"] is False and outcome["error"].startswith("scene tip is not stable")


def test_a_block_the_arm_cannot_reach_is_named(tmp_path):
    scene = tmp_path / "tower.yaml"
    rows = "".join(
        f"  - {{name: t{i}, x: 0, z: {0.5 * i}, w: 0.4, h: 0.5, mass: 2}}\n" for i in range(6)
    )
    scene.write_text("name: tower\nblocks:\n" + rows)
    result = simulate(str(scene), "-b", "t5", "--out", str(tmp_path / "o"), "--no-images")
    assert result.exit_code == 1  # a pull not made, reported (2 is for bad input; issue 34)
    assert f"  t5: NOT PULLED: {scene}:8 block 't5' cannot be reached: no platform position" in (
        result.stdout)  # fmt: skip
    assert "pulled 0 of 1: 0 dropped, 1 not pulled, 0 others moved" in result.stdout
    assert "Traceback" not in result.output


def test_no_working_gl_backend_is_a_clear_error(tmp_path):
    env = {**os.environ, "MUJOCO_GL": "osmesa"}  # not installed here, like on many servers
    cmd = [
        sys.executable,
        "-m",
        "disasm",
        "simulate",
        "-b",
        "b6",
        "--mode",
        "vanish",
        "--out",
        str(tmp_path),
    ]
    proc = subprocess.run(cmd, env=env, capture_output=True, text=True)
    assert proc.returncode == 3
    # MuJoCo fails either at import or when the renderer starts, depending on the entry point
    assert re.match(r"cannot (load MuJoCo|render offscreen) with MUJOCO_GL=osmesa: ", proc.stderr)
    assert "MUJOCO_GL=egl" in proc.stderr
    assert "Traceback" not in proc.stderr


def test_view_without_a_display_says_what_to_open(tmp_path, monkeypatch):
    monkeypatch.delenv("DISPLAY", raising=False)
    monkeypatch.delenv("WAYLAND_DISPLAY", raising=False)
    monkeypatch.chdir(tmp_path)
    result = runner.invoke(app, ["view", "c2"])
    assert result.exit_code == 3
    assert result.stderr.startswith("no display here, so no viewer. The scene is in runs/")
    xml = result.stderr.split("The scene is in ")[1].split(":")[0]
    assert (tmp_path / xml).is_file()


@pytest.mark.slow
def test_interrupt_closes_the_log_and_exits_130(tmp_path):
    cmd = [sys.executable, "-m", "disasm", "simulate", "c2", "--sequence", "b13,b14,b15,b12",
           "--out", str(tmp_path)]  # fmt: skip

    # a shell's background job (`make test &`) ignores SIGINT, and so would the child: Python
    # turns SIGINT into KeyboardInterrupt only where it was not ignored at startup
    def default_sigint() -> None:
        signal.signal(signal.SIGINT, signal.SIG_DFL)

    proc = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                            preexec_fn=default_sigint)  # fmt: skip
    # the process says when the first pull starts (the log is open by then); a pull takes
    # seconds, so the signal lands inside it however loaded the machine is
    seen = []
    while not seen or seen[-1] != "[1/4] b13: pulling\n":
        line = proc.stderr.readline()
        assert line, f"the run ended before its first pull: {''.join(seen)}"
        seen.append(line)
    proc.send_signal(signal.SIGINT)
    _, err = proc.communicate(timeout=60)
    assert proc.returncode == 130, err
    assert "interrupted; the log was closed" in err
    with open(tmp_path / "run.mcap", "rb") as f:
        reader = make_reader(f)
        assert reader.get_summary() is not None  # finished: the summary section is written
        outcome = [
            json.loads(m.data) for _, _, m in reader.iter_messages(topics=["/disasm/outcome"])
        ]
    assert outcome[0]["interrupted"] is True


@pytest.mark.slow
def test_the_pd_sequence_of_c2_b2_executes_all_four_pulls(tmp_path):
    result = simulate(
        "c2", "--sequence", "b6,b7,b5,b2", "--out", str(tmp_path), "--json", "--no-images"
    )
    assert result.exit_code == 0, result.output
    doc = json.loads(result.stdout)
    assert [s["block"] for s in doc["steps"]] == ["b6", "b7", "b5", "b2"]
    assert all(s["moved"] == [] and s["arm_contacts"] == [] for s in doc["steps"])
    assert doc["collapsed"] is False


@pytest.mark.slow
def test_arm_mode_a_paper_unsafe_block_makes_others_move(tmp_path):
    result = simulate("c2", "-b", "b10", "--out", str(tmp_path), "--json", "--no-images")
    assert result.exit_code == 1
    assert json.loads(result.stdout)["moved"] == ["b6", "b7"]


def test_log_lists_a_protobuf_mcap_and_says_what_it_cannot_decode(tmp_path):
    from mcap.writer import Writer

    path = tmp_path / "other.mcap"
    with open(path, "wb") as f:
        writer = Writer(f)
        writer.start(profile="", library="a protobuf writer")
        # foxglove.Log as protobuf: level = INFO (field 2, varint), message = "hi" (field 3)
        schema = writer.register_schema("foxglove.Log", "protobuf", b"\x0a\x00")
        channel = writer.register_channel("/events", "protobuf", schema)
        writer.add_message(channel, log_time=1, publish_time=1, data=b"\x10\x02\x1a\x02hi")
        writer.finish()
    result = runner.invoke(app, ["log", str(path)])
    assert result.exit_code == 0, result.output
    assert result.stderr == (
        f"{path}: cannot decode /events: protobuf-encoded messages (disasm log reads JSON)\n"
    )
    assert re.search(r"/events\s+foxglove.Log\s+1 messages", result.stdout)
