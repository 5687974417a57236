"""The newer commands tried as a careless or hostile user would (issue 23): perceive IMAGE,
unload, benchmark --resume, log, and every --out. Each case is one command: a clear line and a
documented exit code, never a traceback, and nothing of the user's is destroyed."""

from __future__ import annotations

import json
import os
import signal
import struct
import subprocess
import sys
import time
import zlib
from pathlib import Path

import numpy as np
import pytest
from typer.testing import CliRunner

from disasm.cli import app

from ..conftest import mounted_tmpfs, run_entry

runner = CliRunner()
ROOT = Path(__file__).resolve().parents[2]


def run(*args: str):
    result = runner.invoke(app, [str(a) for a in args])
    assert "Traceback" not in result.output, result.output
    assert not isinstance(result.exception, Exception) or isinstance(result.exception, SystemExit)
    return result


def entry(*args: str) -> tuple[int, str]:
    code, err = run_entry(list(args))
    assert "Traceback" not in err, err
    return code, err


def snapshot(folder: Path) -> dict[str, bytes | str]:
    """Every file and folder under `folder`: its bytes, or what kind of thing it is."""
    out: dict[str, bytes | str] = {}
    for p in sorted(folder.rglob("*")):
        rel = str(p.relative_to(folder))
        out[rel] = p.read_bytes() if p.is_file() and not p.is_symlink() else "folder/other"
    return out


def png_header(width: int, height: int) -> bytes:
    """A PNG that declares a size in its header (with a few real bytes of image data after)."""

    def chunk(kind: bytes, data: bytes) -> bytes:
        return (
            struct.pack(">I", len(data)) + kind + data + struct.pack(">I", zlib.crc32(kind + data))
        )

    ihdr = struct.pack(">IIBBBBB", width, height, 8, 2, 0, 0, 0)
    return (b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", ihdr)
            + chunk(b"IDAT", zlib.compress(b"\0" * 64)) + chunk(b"IEND", b""))  # fmt: skip


def picture(path: Path, img: np.ndarray) -> Path:
    import cv2

    cv2.imwrite(str(path), img)
    return path


def boxes(width: int = 400, height: int = 300) -> np.ndarray:
    """Two cartons on a black background, one standing on the other, clear of the edges."""
    img = np.zeros((height, width, 3), np.uint8)
    img[200:300, 50:150] = (100, 160, 200)
    img[140:199, 60:140] = (60, 200, 60)
    return img


# ---- destroying files -----------------------------------------------------------------------


@pytest.mark.render
def test_perceive_never_writes_over_its_own_picture(tmp_path):
    pic = picture(tmp_path / "pile.png", boxes())
    before = pic.read_bytes()
    result = run("perceive", pic, "--px-per-m", "1000", "--out", pic)
    assert result.exit_code == 2
    assert result.stderr == f"--out: {pic}: it is this command's input; choose another output\n"
    assert pic.read_bytes() == before


@pytest.mark.render
def test_perceive_replaces_no_device_pipe_or_folder(tmp_path):
    pic = picture(tmp_path / "pile.png", boxes())
    os.mkfifo(tmp_path / "pipe")
    targets = [(tmp_path / "pipe", "it is a named pipe, not a regular file"),
               (Path("/dev/null"), "it is a device, not a regular file"),
               (tmp_path, "is a folder or empty"), (Path("."), "is a folder or empty")]  # fmt: skip
    for target, why in targets:
        result = run("perceive", pic, "--px-per-m", "1000", "--out", target)
        assert result.exit_code == 2 and why in result.stderr, result.stderr
        assert len(result.stderr.splitlines()) == 1
    assert (tmp_path / "pipe").is_fifo() and Path("/dev/null").is_char_device()


@pytest.fixture
def read_only(tmp_path):
    """A read-only file system (needs root, as here and in CI)."""
    yield from mounted_tmpfs(tmp_path / "ro", "ro,size=64k")


@pytest.mark.render
def test_a_read_only_file_system_is_one_line(tmp_path, read_only):
    pic = picture(tmp_path / "pile.png", boxes())
    result = run("perceive", pic, "--px-per-m", "1000", "--out", read_only / "pile.yaml")
    assert result.exit_code == 3
    assert result.stderr.splitlines() == [f"{read_only / 'pile.yaml'}: cannot write it: Read-only "
                                          "file system; nothing was left there"]  # fmt: skip


USER_FILES = {
    "piles/my_scene.yaml": b"name: mine\n",
    "matrix_x.png": b"my picture",
    "summary.json": b'{"mine": true}\n',
    "trials/notes.txt": b"my notes",
    "episodes/e.json": b"{}",
    "index.json": b"{}",
    "s0_000.yaml": b"name: mine\n",
}


def users_folder(folder: Path) -> Path:
    for rel, data in USER_FILES.items():
        (folder / rel).parent.mkdir(parents=True, exist_ok=True)
        (folder / rel).write_bytes(data)
    return folder


OUT_COMMANDS = [
    ["simulate", "c2", "-b", "b6", "--mode", "vanish"],
    ["evaluate", "c2", "--mode", "vanish", "--geometry"],
    ["benchmark", "--piles", "1", "--blocks", "8..9", "--analyzer", "qs"],
    ["benchmark", "--piles", "1", "--blocks", "8..9", "--analyzer", "qs", "--resume"],
    ["generate", "--n", "1", "--blocks", "8..9"],
    ["unload", "c2", "--target", "b6", "--no-log"],
    ["unload", "c1", "c2", "--analyzer", "qs"],
    ["perceive", "c2"],
    ["perceive", "c2", "--sweep"],
]


@pytest.mark.sim
@pytest.mark.parametrize("args", OUT_COMMANDS, ids=lambda a: " ".join(a[:2]))
def test_a_folder_of_the_user_s_files_is_refused_and_kept_whole(tmp_path, args):
    folder = users_folder(tmp_path / "mine")
    before = snapshot(folder)
    result = run(*args, "--out", folder)
    assert result.exit_code == 2, result.output
    assert len(result.stderr.splitlines()) == 1, result.stderr
    assert snapshot(folder) == before  # nothing removed, nothing written


@pytest.mark.sim
@pytest.mark.parametrize("args", OUT_COMMANDS[:7], ids=lambda a: " ".join(a[:2]))
def test_an_empty_out_is_refused_before_anything_runs(tmp_path, monkeypatch, args):
    monkeypatch.chdir(users_folder(tmp_path))
    before = snapshot(tmp_path)
    code, err = entry(*args, "--out", "")
    why = "is empty (an unset variable?); name where to write"
    assert code == 2
    assert (
        err == f"disasm {args[0]}: Invalid value for '--out': {why} (see disasm {args[0]} --help)\n"
    )
    assert snapshot(tmp_path) == before


@pytest.mark.sim
@pytest.mark.parametrize(
    ("args", "theirs"),
    [
        (["evaluate", "c2", "--mode", "vanish", "--geometry"], "matrix_x.png"),
        (["benchmark", "--piles", "1", "--blocks", "8..9", "--analyzer", "qs"],
         "piles/my_scene.yaml"),
        (["generate", "--n", "1", "--blocks", "8..9"], "my_scene.yaml"),
        (["unload", "c1", "c2", "--analyzer", "qs"], "episodes/c1/mine.json"),
    ],
    ids=lambda v: v if isinstance(v, str) else v[0],
)  # fmt: skip
def test_a_file_of_theirs_put_into_disasm_s_folder_stops_the_next_run(tmp_path, args, theirs):
    out = tmp_path / "out"
    assert run(*args, "--out", out).exit_code in (0, 1)
    (out / theirs).parent.mkdir(parents=True, exist_ok=True)
    (out / theirs).write_text("theirs")
    (out / "notes.txt").write_text("beside: no name disasm writes")
    before = snapshot(out)
    result = run(*args, "--out", out)
    assert result.exit_code == 2
    assert f"{theirs} was not written by disasm" in result.stderr
    assert "nothing was removed" in result.stderr
    assert snapshot(out) == before


def disasm(*args: str, **kw) -> subprocess.Popen:
    env = {**os.environ, "MUJOCO_GL": "egl"}
    return subprocess.Popen([sys.executable, "-m", "disasm", *args], stderr=subprocess.PIPE,
                            stdout=subprocess.PIPE, text=True, env=env, **kw)  # fmt: skip


def wait_for(path: Path, text: str, timeout: float = 120.0) -> None:
    end = time.monotonic() + timeout
    while time.monotonic() < end:
        if path.exists() and text in path.read_text(errors="replace"):
            return
        time.sleep(0.05)
    raise AssertionError(f"{text!r} never appeared in {path}")


@pytest.mark.sim
def test_two_benchmarks_into_one_folder_at_once_the_second_is_refused_naming_the_first(
    tmp_path,
):
    out = tmp_path / "bench"
    first = disasm("benchmark", "--piles", "3", "--blocks", "8..9", "--analyzer", "qs",
                   "--seed", "0", "--out", str(out))  # fmt: skip
    try:
        wait_for(out / ".disasm", '"holder"')
        result = run("benchmark", "--piles", "3", "--seed", "1", "--out", out)
        assert result.exit_code == 2
        (line,) = result.stderr.splitlines()
        assert f"is in use by disasm benchmark --piles 3 --blocks 8..9 --analyzer qs --seed 0 " \
               f"--out {out} (pid {first.pid}, since " in line  # fmt: skip
        assert first.wait(timeout=300) == 0
    finally:
        first.kill()
    summary = json.loads((out / "summary.json").read_text())
    assert summary["suite"] == "benchmark: 3 piles of seed 0"


# ---- faults -----------------------------------------------------------------------------------


@pytest.mark.sim
@pytest.mark.slow
def test_unload_on_sigterm_closes_its_log_whole_and_log_tells_a_log_being_written(tmp_path):
    out = tmp_path / "episode"
    err = tmp_path / "stderr.txt"
    with open(err, "w") as sink:
        proc = subprocess.Popen([sys.executable, "-m", "disasm", "unload", "c2", "--out", str(out)],
                                stderr=sink, stdout=subprocess.DEVNULL,
                                env={**os.environ, "MUJOCO_GL": "egl"})  # fmt: skip
        try:
            wait_for(err, "[2] pulling")
            reading = run("log", out / "episode.mcap")
            assert reading.exit_code == 2
            assert "it is still being written by disasm unload c2 --out" in reading.stderr
            assert f"(pid {proc.pid}, since " in reading.stderr
            proc.send_signal(signal.SIGTERM)
            assert proc.wait(timeout=60) == 130
        finally:
            proc.kill()
    assert "interrupted" in err.read_text()
    read = run("log", out / "episode.mcap", "--json")
    assert read.exit_code == 0, read.stderr
    assert json.loads(read.stdout)["outcome"]["stop"] == "interrupted"
    assert not (out / "episode.json").exists()  # nothing passes for a finished episode


@pytest.mark.sim
@pytest.mark.parametrize(
    ("content", "why"),
    [
        (b"\x89\xff\x00binary", "not a benchmark stream: byte 0 is not UTF-8 text"),
        (None, "not a file"),
        (b"", "it is empty: no header line"),
        (b'{"not": "a header"}\n', "the first line is not a benchmark header"),
    ],
    ids=["binary", "folder", "empty", "no header"],
)
def test_resume_of_a_stream_that_is_none_is_one_line(tmp_path, content, why):
    out = tmp_path / "bench"
    out.mkdir()
    if content is None:
        (out / "piles.jsonl").mkdir()
    else:
        (out / "piles.jsonl").write_bytes(content)
    before = snapshot(out)
    result = run("benchmark", "--piles", "2", "--out", out, "--resume")
    assert result.exit_code == 2 and result.stderr.splitlines() == [
        f"{out / 'piles.jsonl'}{':1' if content is not None and why[:2] in 'itth' else ''}: {why}"
    ], result.stderr
    assert snapshot(out) == before


@pytest.mark.sim
def test_resume_into_a_folder_with_no_benchmark_starts_none(tmp_path):
    for folder in (tmp_path / "new", tmp_path):
        result = run("benchmark", "--piles", "2", "--out", folder, "--resume")
        assert result.exit_code == 2
        assert f"'{folder}' holds no benchmark to resume" in result.stderr
    assert not (tmp_path / "new").exists() and list(tmp_path.iterdir()) == []


@pytest.mark.render
@pytest.mark.parametrize(
    ("width", "height"), [(20_000, 20_000), (100_000, 100_000)], ids=["20000^2", "100000^2"]
)
def test_a_huge_picture_is_refused_from_its_header_quoting_the_limit(tmp_path, width, height):
    pic = tmp_path / "huge.png"
    pic.write_bytes(png_header(width, height))
    start = time.perf_counter()
    result = run("perceive", pic, "--px-per-m", "1000")
    assert time.perf_counter() - start < 5
    assert result.exit_code == 2
    assert result.stderr == (f"{pic}: the picture is {width:,} x {height:,} px "
                             f"({width * height / 1e6:.0f} MP); disasm reads pictures of up to "
                             "25 MP: scale it down (and --px-per-m with it)\n")  # fmt: skip


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (["benchmark", "--piles", "1000000000"], "1000000000 is not a whole number from 1 to "
         "100,000 (piles)"),
        (["generate", "--out", "x", "--n", "1000000000"], "1000000000 is not a whole number from "
         "1 to 100,000 (piles)"),
    ],
    ids=["benchmark", "generate"],
)  # fmt: skip
def test_counts_have_limits_quoted_at_once(tmp_path, monkeypatch, args, message):
    monkeypatch.chdir(tmp_path)
    code, err = entry(*args)
    assert code == 2 and message in err and len(err.splitlines()) == 1
    assert list(tmp_path.iterdir()) == []


SEED_COMMANDS = [
    ["perceive", "c2", "--noise", "3"],
    ["generate", "--out", "x"],
    ["benchmark"],
    ["simulate", "c2", "-b", "b6"],
    ["evaluate", "c2"],
]


@pytest.mark.parametrize("args", SEED_COMMANDS, ids=lambda a: a[0])
@pytest.mark.parametrize("seed", ["-1", "4294967296"])
def test_one_rule_for_seeds_everywhere(tmp_path, monkeypatch, args, seed):
    monkeypatch.chdir(tmp_path)
    code, err = entry(*args, "--seed", seed)
    assert code == 2
    assert f"{seed} is not a whole number from 0 to 4,294,967,295 (a seed)" in err
    assert len(err.splitlines()) == 1 and list(tmp_path.iterdir()) == []


# ---- wrong or misleading answers --------------------------------------------------------------


@pytest.mark.render
@pytest.mark.parametrize("kind", ["noise", "white", "checker"])
def test_a_picture_with_no_boxes_in_it_is_refused_not_written_as_one_block(tmp_path, kind):
    rng = np.random.default_rng(0)
    board = (np.indices((300, 400)).sum(0) // 20 % 2 * 255).astype(np.uint8)
    img = {"noise": rng.integers(0, 255, (300, 400, 3), dtype=np.uint8),
           "white": np.full((300, 400, 3), 255, np.uint8),
           "checker": np.dstack([board] * 3)}[kind]  # fmt: skip
    pic = picture(tmp_path / f"{kind}.png", img)
    result = run("perceive", pic, "--px-per-m", "1000", "--out", tmp_path / "pile.yaml")
    assert result.exit_code == 2
    assert (
        result.stderr == f"{pic}: no boxes found: nothing in it stands out from the colours "
        "along its border (the wall and floor around a pile, seen from the front)\n"
    )
    assert not (tmp_path / "pile.yaml").exists()


@pytest.mark.render
def test_a_block_the_frame_cuts_off_is_a_warning_naming_it(tmp_path):
    img = boxes()
    img[220:300, 330:400] = (200, 200, 60)  # runs off the right edge
    pic = picture(tmp_path / "cut.png", img)
    result = run("perceive", pic, "--px-per-m", "1000", "--json")
    assert result.exit_code == 0, result.stderr
    warnings = json.loads(result.stdout)["warnings"]
    assert warnings == ["b2 touches the picture's right edge: the frame may cut it off, and its "
                        "size is only what is visible"]  # fmt: skip
    assert f"warning: {warnings[0]}" in result.stderr


@pytest.mark.render
def test_the_scene_of_a_picture_is_at_the_picture_s_scale(tmp_path):
    from disasm.model.scene_file import load_scene

    img = np.zeros((960, 1280, 3), np.uint8)  # 12.8 m wide at 100 px/m
    img[860:960, 100:300] = (100, 160, 200)
    img[760:859, 120:280] = (60, 200, 60)
    pic = picture(tmp_path / "wide.png", img)
    result = run("perceive", pic, "--px-per-m", "100", "--out", tmp_path / "wide.yaml")
    assert result.exit_code == 0, result.stderr
    scene = load_scene(tmp_path / "wide.yaml")
    assert scene.px_per_m == 100 and len(scene.blocks) == 2
    assert run("plan", tmp_path / "wide.yaml").exit_code == 0


@pytest.mark.render
def test_segments_that_are_no_pile_are_one_line_in_the_picture_s_terms(tmp_path):
    img = boxes()
    img[60:120, 250:330] = (60, 60, 220)  # a carton in mid-air, far above the floor
    pic = picture(tmp_path / "floating.png", img)
    result = run("perceive", pic, "--px-per-m", "1000")
    assert result.exit_code == 2
    (line,) = result.stderr.splitlines()
    assert line.startswith(f"{pic}: the segments are not a pile of resting boxes: ")
    assert "blocks[" not in line and "px_per_m" not in line


@pytest.mark.render
@pytest.mark.parametrize(
    ("args", "message"),
    [
        (["--noise", "3"], "--noise: does not apply to a picture, only to a scene's render"),
        (["--blur", "3", "--resolution", "10x10"], "--blur, --resolution: do not apply to a "
         "picture, only to a scene's render"),
    ],
)  # fmt: skip
def test_options_that_do_not_apply_to_a_picture_are_refused(tmp_path, args, message):
    pic = picture(tmp_path / "pile.png", boxes())
    result = run("perceive", pic, "--px-per-m", "1000", *args)
    assert result.exit_code == 2 and result.stderr == message + "\n"


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (["--px-per-m", "100"], "--px-per-m: does not apply to a scene, only to a picture"),
        (["--origin", "0,0", "--depth", "1"], "--origin, --depth: do not apply to a scene"),
    ],
)
def test_options_that_do_not_apply_to_a_scene_are_refused(args, message):
    result = run("perceive", "c2", *args)
    assert result.exit_code == 2 and result.stderr.startswith(message)


@pytest.mark.render
def test_a_picture_among_scenes_and_a_cut_off_picture_are_named(tmp_path):
    pic = picture(tmp_path / "pile.png", boxes())
    mixed = run("perceive", "c2", pic)
    assert mixed.exit_code == 2
    assert mixed.stderr == "SCENE: one picture at a time, without scenes or --sweep\n"
    data = pic.read_bytes()
    (tmp_path / "cut.png").write_bytes(data[: len(data) // 2])
    cut = run("perceive", tmp_path / "cut.png", "--px-per-m", "1000")
    assert cut.exit_code == 2
    assert cut.stderr == (f"{tmp_path / 'cut.png'}: the PNG is cut off (it has no end chunk): was "
                          "it copied whole?\n")  # fmt: skip
    (tmp_path / "pile.yaml").write_bytes(data)  # a picture under a scene file's name
    named = run("plan", tmp_path / "pile.yaml")
    assert named.exit_code == 2 and "is a picture, not a scene file" in named.stderr


def test_an_empty_name_in_a_sequence_is_refused():
    result = run("simulate", "c2", "--sequence", "b6,,b7")
    assert result.exit_code == 2
    assert result.stderr == ("--sequence: an empty block name in 'b6,,b7' (two commas, or one at "
                             "an end)\n")  # fmt: skip


@pytest.mark.sim
def test_unload_tells_every_nudge_applied_or_not(tmp_path):
    result = run("unload", "c2", "--target", "b2", "--no-log", "--json", "--out", tmp_path / "e",
                 "--nudge", "b7:-0.02@1", "--nudge", "b8:0.02@1", "--nudge", "b6:0.01@2",
                 "--nudge", "b1:0.01@999")  # fmt: skip
    episode = json.loads(result.stdout)
    first, second = episode["steps"][:2]
    assert first["block"] == "b6"
    assert first["nudged"].startswith("b7 shifted -2.0 cm; b8 shifted ")  # both, not one
    assert second["nudged"] == "b6 not shifted: it is no longer in the pile"
    never = "--nudge b1:0.01@999 was never applied: the episode ended after 4 pulls"
    assert episode["unapplied_nudges"] == [never]
    assert f"note: {never}" in result.stderr


@pytest.mark.sim
def test_unload_refuses_a_pile_its_camera_cannot_resolve(tmp_path):
    wide = tmp_path / "wide.yaml"
    wide.write_text("name: wide\nblocks:\n  - {name: b1, x: 0, z: 0, w: 0.4, h: 0.3, mass: 2}\n"
                    "  - {name: b2, x: 0, z: 0.3, w: 0.4, h: 0.3, mass: 2}\n"
                    "  - {name: b3, x: 15.6, z: 0, w: 0.4, h: 0.3, mass: 2}\n")  # fmt: skip
    result = run("unload", wide, "--target", "b2", "--out", tmp_path / "e")
    assert result.exit_code == 2
    (line,) = result.stderr.splitlines()
    assert line.startswith(f"{wide}: the camera cannot tell its blocks apart (at 1280x960 ")
    assert not (tmp_path / "e").exists()


GRIPPED = "name: board\nblocks:\n  - {{name: b1, x: 0, z: 0, w: {w}, h: 0.3, mass: 1}}\n"


@pytest.mark.sim
def test_a_face_the_cup_cannot_hold_is_refused_before_the_arm_moves(tmp_path):
    board = tmp_path / "board.yaml"
    board.write_text(GRIPPED.format(w=0.085))  # wider than a cup, but not by its tolerance
    result = run("simulate", board, "-b", "b1", "--out", tmp_path / "run")
    assert result.exit_code == 1  # a pull not made (issue 34), reported with the run
    assert ("cannot be gripped: no cup of pad-3x2 (80 mm) lies wholly on its 8.5 x 30.0 cm front "
            "face wherever within 5 mm of its aim the pad lands") in result.stdout  # fmt: skip


@pytest.mark.sim
@pytest.mark.slow
def test_a_board_the_planner_accepts_the_cup_holds(tmp_path):
    board = tmp_path / "board.yaml"
    board.write_text(GRIPPED.format(w=0.09))
    result = run("simulate", board, "-b", "b1", "--out", tmp_path / "run", "--no-log")
    assert result.exit_code == 0, result.output


@pytest.mark.sim
@pytest.mark.slow
def test_failed_pulls_are_not_pulls_and_the_table_says_the_run_could_not_make_them(tmp_path):
    piles = []
    for k in (1, 2):  # one board each, too narrow for the cup
        piles.append(tmp_path / f"board{k}.yaml")
        piles[-1].write_text(GRIPPED.format(w=0.05).replace("board", f"board{k}"))
    result = run("unload", *piles, "--analyzer", "lp,none", "--mode", "arm", "--json",
                 "--out", tmp_path / "u")  # fmt: skip
    assert result.exit_code == 4, result.output
    rows = json.loads(result.stdout)["rows"]
    assert [r["pulls"] for r in rows] == [0, 0] and [len(r["failed"]) for r in rows] == [2, 2]
    assert "pull failed: lp: board1: b1: " in result.stderr
    episode = tmp_path / "e"
    one = run("unload", piles[0], "--mode", "arm", "--out", episode)
    assert one.exit_code == 1
    shown = run("log", episode / "episode.mcap")
    assert "could not pull b1: " in shown.stdout and "pulled b1" not in shown.stdout
    assert "episode: pull failed; nothing moved unexpectedly" in shown.stdout


HELP = ["plan", "simulate", "unload", "perceive", "evaluate", "benchmark", "generate", "log",
        "view"]  # fmt: skip


@pytest.mark.parametrize("command", [None, *HELP])
def test_help_names_what_each_option_wants_at_80_columns(monkeypatch, command):
    monkeypatch.setenv("COLUMNS", "80")
    result = run(*([command] if command else []), "--help")
    assert result.exit_code == 0
    lines = result.stdout.splitlines()
    assert all(len(line) <= 80 for line in lines), [ln for ln in lines if len(ln) > 80]
    for dump in ("<str>", "<bool>", "<int", "<float", "<list", "<path>", "[x>="):
        assert dump not in result.stdout, dump
    if command is None:  # the command list: one whole sentence each
        listed = lines[lines.index("Commands:") + 1 :]
        joined = " ".join(line.strip() for line in listed)
        assert joined.count(".") >= len(HELP) and "..." not in joined
    else:
        flags = [ln for ln in lines if ln.strip().startswith(("--json", "--help"))]
        assert all(ln.split()[1][0].isupper() for ln in flags)  # no metavar on a flag


@pytest.mark.render
def test_a_corrupt_picture_is_one_line_of_ours_quoting_the_decoder(tmp_path):
    import cv2

    data = bytearray(cv2.imencode(".png", boxes())[1].tobytes())
    data[len(data) // 2 : len(data) // 2 + 20] = bytes(20)  # inside the image data, IEND kept
    pic = tmp_path / "corrupt.png"
    pic.write_bytes(bytes(data))
    result = run("perceive", pic, "--px-per-m", "1000")
    assert result.exit_code == 2
    (line,) = result.stderr.splitlines()
    assert line.startswith(f"{pic}: cannot read it as an image (PNG, JPEG, ...) (libpng error: ")


@pytest.mark.parametrize(
    ("name", "why"),
    [("scene.yaml", "it is this command's input"), ("pipe.png", "a named pipe")],
)
def test_plan_draws_over_neither_its_scene_nor_a_pipe(tmp_path, name, why):
    scene = tmp_path / "scene.png"  # a scene file under a picture's name: its own --png
    scene.write_text((ROOT / "scenes" / "c2.yaml").read_text())
    os.mkfifo(tmp_path / "pipe.png")
    target = scene if name == "scene.yaml" else tmp_path / name
    result = run("plan", scene if name == "scene.yaml" else ROOT / "scenes" / "c2.yaml",
                 "--png", target)  # fmt: skip
    assert result.exit_code == 2 and why in result.stderr, result.stderr
    assert (tmp_path / "pipe.png").is_fifo() and "name: c2" in scene.read_text()


@pytest.mark.sim
@pytest.mark.slow
def test_a_huge_benchmark_stays_small_and_stops_within_seconds_of_sigterm(tmp_path):
    out = tmp_path / "bench"
    proc = disasm("benchmark", "--piles", "100000", "--out", str(out))
    try:
        wait_for(out / "piles.jsonl", '"benchmark"')
        time.sleep(2)
        rss_kb = int(Path(f"/proc/{proc.pid}/status").read_text().split("VmRSS:")[1].split()[0])
        assert rss_kb < 400_000  # the queue of 100 000 piles is not all in memory
        sent = time.monotonic()
        proc.send_signal(signal.SIGTERM)
        _, err = proc.communicate(timeout=30)
        assert time.monotonic() - sent < 5
    finally:
        proc.kill()
    assert proc.returncode == 130 and "Traceback" not in err, err
    assert "interrupted: the piles finished so far are kept" in err
    children = subprocess.run(["pgrep", "-P", str(proc.pid)], capture_output=True, text=True)
    assert children.stdout == ""


@pytest.mark.render
def test_a_scale_the_segmenter_cannot_read_at_is_one_line_not_twenty(tmp_path):
    pic = picture(tmp_path / "pile.png", boxes())
    result = run("perceive", pic, "--px-per-m", "1e5")
    assert result.exit_code == 2
    (line,) = result.stderr.splitlines()
    assert line.startswith(f"{pic}: ") and "blocks[" not in line and "tolerance_px" not in line


def test_png_and_render_into_one_file_is_refused_before_anything_is_written(tmp_path):
    # one picture would silently replace the other, and "wrote" be said twice
    from ..conftest import TRUCK_ROW

    scene = tmp_path / "row.yaml"
    scene.write_text(TRUCK_ROW)
    picture = tmp_path / "views.png"
    result = runner.invoke(app, ["plan", str(scene), "--png", str(picture), "--render",
                                 str(tmp_path / "." / "views.png")])  # fmt: skip
    assert result.exit_code == 2
    assert result.stderr.strip().splitlines()[-1] == (
        f"--render: '{tmp_path}/views.png' is --png's file too; give each picture a file of "
        "its own")  # fmt: skip
    assert not picture.exists()
