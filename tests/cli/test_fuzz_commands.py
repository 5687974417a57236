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
from hypothesis import HealthCheck, given, settings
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
