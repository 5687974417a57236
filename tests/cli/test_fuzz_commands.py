"""Fuzzing the newer commands (issue 23) as `tests/model/test_fuzz.py` fuzzes scene files: random
pictures for `perceive`, random options for `unload`, random stream files for `benchmark
--resume`, through the real entry point. The rules are the same: the exit code is a documented
one, there is no traceback, stderr stays short, a refusal writes nothing, and no file of the
user's is removed or changed (but the one named as the output). Derandomized: CI sees the same
examples every run."""

from __future__ import annotations

import contextlib
import os
import tempfile
from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, example, given, settings
from hypothesis import strategies as st

from ..conftest import examples, run_entry
from .test_careless_user import png_header, snapshot

CODES = (0, 1, 2, 3, 4)


def fuzz(n: int) -> settings:
    return settings(max_examples=examples(n), deadline=None, derandomize=True,
                    suppress_health_check=list(HealthCheck))  # fmt: skip


@contextlib.contextmanager
def folder_with_user_files():
    """A temporary working folder holding a user's files, entered."""
    with tempfile.TemporaryDirectory() as name:
        here = os.getcwd()
        os.chdir(name)
        try:
            Path("mine.txt").write_text("the user's")
            Path("mine").mkdir()
            Path("mine/notes.txt").write_text("the user's")
            os.mkfifo("pipe")
            yield Path(name)
        finally:
            os.chdir(here)


def check(code: int, err: str, before: dict, after: dict, output: str | None) -> None:
    assert code in CODES, (code, err)
    assert "Traceback" not in err, err
    assert len(err.splitlines()) <= 25, err
    if code in (2, 3):  # refused: nothing written, nothing removed
        assert after == before, sorted(set(after) ^ set(before))
    for name, data in before.items():  # the user's files are all still there, unchanged
        if name != output:
            assert after.get(name) == data, name


def picture_bytes(kind: str, seed: int) -> bytes:
    import cv2

    rng = np.random.default_rng(seed)
    img = np.zeros((120, 160, 3), np.uint8)
    if kind == "noise":
        img = rng.integers(0, 255, img.shape, dtype=np.uint8)
    elif kind == "solid":
        img[:] = rng.integers(0, 255, 3)
    else:
        for _ in range(int(rng.integers(1, 5))):
            x, w = int(rng.integers(0, 140)), int(rng.integers(3, 60))
            y, h = int(rng.integers(0, 110)), int(rng.integers(3, 60))
            img[y : y + h, x : x + w] = rng.integers(40, 255, 3)
    ok, data = cv2.imencode(".png", img)
    assert ok
    raw = data.tobytes()
    if kind == "cut":
        return raw[: len(raw) // 2]
    if kind == "huge":
        return png_header(60_000, 60_000)
    if kind == "junk":
        return rng.integers(0, 256, 200, dtype=np.uint8).tobytes()
    return raw


PICTURE_OPTIONS = st.lists(
    st.sampled_from([
        ["--px-per-m", "1000"], ["--px-per-m", "100"], ["--px-per-m", "1e5"], ["--px-per-m", "0"],
        ["--px-per-m", "nan"], ["--px-per-m", "abc"], ["--origin", "0,0"], ["--origin", "0,-5"],
        ["--origin", "1"], ["--noise", "3"], ["--blur", "3"], ["--seed", "-1"], ["--json"],
        ["--depth", "0"], ["--density", "-1"], ["--out", "pile.yaml"], ["--out", "pic.png"],
        ["--out", ""], ["--out", "."], ["--out", "pipe"], ["--out", "mine.txt"],
        ["--out", "mine"], ["--sweep"],
    ]),
    max_size=4,
).map(lambda groups: [a for g in groups for a in g])  # fmt: skip


@pytest.mark.render
@fuzz(120)
@given(kind=st.sampled_from(["boxes", "noise", "solid", "cut", "huge", "junk"]),
       seed=st.integers(0, 1000), args=PICTURE_OPTIONS)  # fmt: skip
def test_random_pictures_and_options_never_break_perceive(kind, seed, args):
    with folder_with_user_files() as folder:
        Path("pic.png").write_bytes(picture_bytes(kind, seed))
        before = snapshot(folder)
        code, err = run_entry(["perceive", "pic.png", *args])
        after = snapshot(folder)
    outs = [args[i + 1] for i, a in enumerate(args[:-1]) if a == "--out"]
    check(code, err, before, after, outs[-1] if outs else None)
    assert after.get("pic.png") == before["pic.png"]  # the input, never written over


PILE = ("name: two\nblocks:\n  - {name: b1, x: 0, z: 0, w: 0.3, h: 0.2, mass: 2}\n"
        "  - {name: b2, x: 0, z: 0.2, w: 0.3, h: 0.2, mass: 1}\n")  # fmt: skip
UNLOAD_OPTIONS = st.lists(
    st.sampled_from([
        ["--target", "b1"], ["--target", "b2"], ["--target", "b9"], ["--target", ""],
        ["--nudge", "b2:0.01"], ["--nudge", "b2:0.01@999"], ["--nudge", "b1:x"],
        ["--nudge", "b9:0.01"], ["--nudge", "b1:5"], ["--max-pulls", "0"], ["--max-pulls", "1"],
        ["--analyzer", "qz"], ["--analyzer", "qs,lp"], ["--mode", "fly"], ["--planner", "xx"],
        ["--out", ""], ["--out", "mine"], ["--out", "mine.txt"], ["--out", "ep"], ["--json"],
        ["--accept-risk"], ["--density", "nan"], ["--max-calls", "0"], ["--workers", "0"],
    ]),
    max_size=3,
).map(lambda groups: [a for g in groups for a in g])  # fmt: skip


@pytest.mark.sim
@pytest.mark.slow
@fuzz(40)
@given(args=UNLOAD_OPTIONS)
def test_random_unload_options_never_break_unload(args):
    with folder_with_user_files() as folder:
        Path("two.yaml").write_text(PILE)
        before = snapshot(folder)
        code, err = run_entry(["unload", "two.yaml", "--no-log", "--max-pulls", "2", *args])
        after = snapshot(folder)
    check(code, err, before, after, None)


STREAM_LINES = st.sampled_from([
    '{"benchmark": {"seed": 0}}', '{"benchmark": 1}', "[]", "{}", "not json", "",
    '{"index": 0, "name": "s0_000"}', '{"benchmark": {}, "x": 1}', "\u00e9\u00e8", "{" * 50,
])  # fmt: skip


@pytest.mark.sim
@fuzz(60)
@given(lines=st.lists(STREAM_LINES, max_size=4), raw=st.binary(max_size=40),
       binary=st.booleans(), torn=st.booleans())  # fmt: skip
def test_random_streams_never_break_resume(lines, raw, binary, torn):
    with folder_with_user_files() as folder:
        Path("bench").mkdir()
        text = raw if binary else "\n".join(lines).encode() + (b"" if torn else b"\n")
        Path("bench/piles.jsonl").write_bytes(text)
        before = snapshot(folder)
        code, err = run_entry(["benchmark", "--piles", "2", "--out", "bench", "--resume"])
        after = snapshot(folder)
    assert code == 2, err  # no random stream is a benchmark to resume
    check(code, err, before, after, None)


# Issue 33: the surfaces the hostile user of issue 33 attacked, under the same rules, each run
# also held to 2 GB more address space and 120 s.
@contextlib.contextmanager
def bounded(seconds: float = 120.0, extra: int = 2 << 30):
    """The run inside may allocate at most `extra` bytes more (a MemoryError would surface as a
    traceback) and must end within `seconds`."""
    import resource
    import time

    soft, hard = resource.getrlimit(resource.RLIMIT_AS)
    pages = int(Path("/proc/self/statm").read_text().split()[0])
    limit = pages * os.sysconf("SC_PAGE_SIZE") + extra
    resource.setrlimit(resource.RLIMIT_AS, (min(limit, hard) if hard > 0 else limit, hard))
    start = time.perf_counter()
    try:
        yield
    finally:
        resource.setrlimit(resource.RLIMIT_AS, (soft, hard))
    assert time.perf_counter() - start < seconds


NUMBER_TEXTS = st.sampled_from(["1", "0.5", "2", "110", "0", "-0", "1e-300", "1e308", "nan",
                                 "inf", "²", "٣", "0x10", "1_000", "4294967295", "4294967296",
                                 "95", "96", " 3 ", ""])  # fmt: skip
MASSES = st.one_of(
    st.sampled_from(["scene", "density", "scene:1", "", "dens", "jitter"]),
    NUMBER_TEXTS.map(lambda n: f"density:{n}"),
    st.tuples(NUMBER_TEXTS, NUMBER_TEXTS).map(lambda p: f"jitter:{p[0]}:{p[1]}"),
    NUMBER_TEXTS.map(lambda n: f"jitter:{n}"),
    st.text(alphabet="0123456789.,:-+eE²٣ nanifdesyjtrsc", max_size=14),
)  # fmt: skip
RANGES = st.one_of(st.none(), st.tuples(NUMBER_TEXTS, NUMBER_TEXTS).map(",".join),
                   st.sampled_from(["1,1", "0.9,1.1", "1", ",", "0.5,2,3"]))  # fmt: skip
ANALYZERS = st.sampled_from(["qs", "qs-front", "qs+", "lp", "lp-nominal", "lp-robust",
                             "lp-robust-nominal", "lp-robust-margin", "lp-sampled", "lp-maxset",
                             "none", "qs,lp"])  # fmt: skip


@fuzz(60)
@given(masses=MASSES, mass_range=RANGES, analyzer=ANALYZERS, target=st.sampled_from([None,
       "b2", "b10"]))  # fmt: skip
@example(masses="jitter:5:²", mass_range=None, analyzer="lp", target=None)  # a traceback once
@example(masses="jitter:5:4294967296", mass_range="1,1", analyzer="lp-robust", target="b10")
def test_random_masses_and_ranges_never_break_plan(masses, mass_range, analyzer, target):
    with folder_with_user_files() as folder:
        args = ["plan", "c2", "--masses", masses, "--analyzer", analyzer]
        args += [] if mass_range is None else ["--mass-range", mass_range]
        args += [] if target is None else ["--target", target]
        before = snapshot(folder)
        with bounded():
            code, err = run_entry(args)
        after = snapshot(folder)
    check(code, err, before, after, None)


@st.composite
def walls_in_depth(draw):
    """A scene file of cartons with y and d stacked in cells, most of them a pile that can
    exist (some that cannot stand), with now and then a value no scene may have."""
    size = st.sampled_from(["0.3", "0.3", "0.3", "0.2", "0.004"])
    lines = ["name: wall", "depth: DEPTH"]
    if draw(st.integers(0, 3)) == 0:
        lines.append(f"px_per_m: {draw(st.sampled_from(['100', '1000', '4000', '1e5']))}")
    lines.append("blocks:")
    cols, rows, layers = draw(st.integers(1, 3)), draw(st.integers(1, 2)), draw(st.integers(1, 3))
    far = draw(st.sampled_from([0.0, 0.0, 0.0, 999.0]))  # the last column that far away
    back, k = 0.0, 0
    for col in range(cols):
        for row in range(rows):
            z = 0.0
            for _ in range(draw(st.integers(1 if col == row == 0 else 0, layers))):
                w, h = draw(size), draw(size)
                d = draw(st.sampled_from(["0.3", "0.3", "0.2"] + (["0.45"] if row else [])))
                y = row * 0.3 + (draw(st.sampled_from([0.0, 0.0, 0.15])) if row == 0 else 0.0)
                x = col * 0.3 + (far if col == cols - 1 and col else 0.0)
                k += 1
                extra = draw(st.sampled_from(["", "", "", ", mass_range: [1, 9]"]))
                lines.append(f"  - {{name: b{k}, x: {x:g}, y: {y:g}, z: {z:g}, w: {w}, d: {d}, "
                             f"h: {h}, mass: 5{extra}}}")  # fmt: skip
                z, back = round(z + float(h), 6), max(back, y + float(d))
    depth = draw(st.sampled_from([f"{back or 0.3:g}"] * 8 + ["0", "x", "1e9"]))
    return "\n".join(lines).replace("DEPTH", depth) + "\n"


@fuzz(60)
@given(text=walls_in_depth(), analyzer=ANALYZERS, extra=st.sampled_from([[], ["--png",
       "views.png"], ["--target", "b1"], ["--masses", "density", "--mass-range", "0.5,2"],
       ["--json"], ["--explain", "--target", "b2"]]))  # fmt: skip
def test_random_walls_in_depth_never_break_plan(text, analyzer, extra):
    with folder_with_user_files() as folder:
        Path("wall.yaml").write_text(text)
        before = snapshot(folder)
        with bounded():
            code, err = run_entry(["plan", "wall.yaml", "--analyzer", analyzer, *extra])
        after = snapshot(folder)
    check(code, err, before, after, "views.png")
    assert after["wall.yaml"] == before["wall.yaml"]


CAMERA = {"fx": "600", "fy": "600", "cx": "79.5", "cy": "59.5", "rvec": "[0, 0, 0]",
          "tvec": "[-0.133, 0.1, 1.0]", "distortion": "[0, 0, 0, 0, 0]", "size": "[160, 120]",
          "px_per_m": "600"}  # fmt: skip
HOSTILE = st.one_of(
    st.sampled_from(["0", "-1", "1e9", ".nan", ".inf", "x", "[]", "[0, 0, 0, 0]", "[160]"]),
    st.sampled_from(["4000", "2000", "0.001", "30", "1e5", "[0, 0.5, 0]", "[0.3, 0, 0]",
                     "[-0.5, 0, 0]", "[0, 0, 3]", "[-0.1, 0.1, 0.01]", "[-0.1, 0.1, 100]",
                     "[320, 240]", "[0.5, 0, 0, 0, 0]", "[-0.9, 0.5, 0, 0, 0]", "[1, 1]"]),
)  # fmt: skip


@st.composite
def camera_files(draw):
    """A camera file that fits the picture, with one to three of its fields made hostile, or
    dropped, and now and then broken YAML."""
    fields = dict(CAMERA)
    for key in draw(st.lists(st.sampled_from(sorted(CAMERA)), min_size=1, max_size=3)):
        if draw(st.integers(0, 4)) == 0:
            fields.pop(key, None)
        else:
            fields[key] = draw(HOSTILE)
    text = "".join(f"{k}: {v}\n" for k, v in fields.items())
    if draw(st.integers(0, 9)) == 0:
        text += draw(st.sampled_from(["fx: 1\n", "{\n", "extra: 1\n", "- 1\n"]))
    return text


@pytest.mark.render
@fuzz(60)
@given(text=camera_files(), device=st.sampled_from([None, None, None, "/dev/zero"]))
def test_random_camera_files_never_break_perceive(text, device):
    with folder_with_user_files() as folder:
        Path("pic.png").write_bytes(picture_bytes("boxes", 1))
        Path("camera.yaml").write_text(text)
        before = snapshot(folder)
        with bounded():
            code, err = run_entry(["perceive", "pic.png", "--camera", device or "camera.yaml",
                                   "--out", "pile.yaml"])  # fmt: skip
        after = snapshot(folder)
    check(code, err, before, after, "pile.yaml")


@pytest.fixture(scope="module")
def one_benchmark(tmp_path_factory):
    folder = tmp_path_factory.mktemp("bench")
    code, err = run_entry(["benchmark", "--piles", "2", "--seed", "0", "--blocks", "8..9",
                           "--analyzer", "qs", "--out", str(folder), "--workers", "1"])  # fmt: skip
    assert code == 0, err
    return (folder / "piles.jsonl").read_text().splitlines()


MUTATIONS = st.sampled_from(["drop-key", "retype", "duplicate", "tear", "nest", "stray", "none",
                             "swap-lines", "empty-line", "bom"])  # fmt: skip


def mutated(lines: list[str], how: str, pick: int) -> str:
    import json

    docs = [json.loads(line) for line in lines]
    target = docs[pick % len(docs)]
    body = target.get("benchmark", target)
    key = sorted(body)[pick % len(body)]
    if how == "drop-key":
        del body[key]
    elif how == "retype":
        body[key] = {"seed": "zero", "index": [1], "params": 1, "trials": "x"}.get(key)
    elif how == "duplicate":
        docs.append(docs[-1])
    elif how == "stray" and "trials" in target and target["trials"]:
        target["trials"][0]["observed"] = ["b999"]
    text = "".join(json.dumps(d) + "\n" for d in docs)
    if how == "tear":
        text = text[: len(text) - 7]
    elif how == "nest":
        text += "[" * 3000 + "]" * 3000 + "\n"
    elif how == "swap-lines":
        parts = text.splitlines(keepends=True)
        text = "".join(parts[1:] + parts[:1])
    elif how == "empty-line":
        text = text.replace("\n", "\n\n", 1)
    elif how == "bom":
        text = "\ufeff" + text
    return text


@pytest.mark.sim
@fuzz(40)
@given(how=MUTATIONS, pick=st.integers(0, 50), analyzer=ANALYZERS,
       masses=st.sampled_from(["scene", "density:110", "jitter:9:²"]))  # fmt: skip
def test_random_from_streams_never_break_rescore(one_benchmark, how, pick, analyzer, masses):
    with folder_with_user_files() as folder:
        Path("bench").mkdir()
        Path("bench/piles.jsonl").write_text(mutated(one_benchmark, how, pick))
        before = snapshot(folder)
        with bounded():
            code, err = run_entry(["benchmark", "--from", "bench", "--out", "judged",
                                   "--analyzer", analyzer.replace("qs-front", "qs"), "--masses",
                                   masses, "--workers", "1"])  # fmt: skip
        after = snapshot(folder)
    check(code, err, before, after, None)
    assert after["bench/piles.jsonl"] == before["bench/piles.jsonl"]
