"""Fuzzing the front door (issue 12): random hostile scene files and options through the real
entry point. Whatever comes in, the exit code is one of the documented ones, there is no
traceback, stderr stays short and nothing is written. Derandomized, so CI sees the same 500
examples every run (a new finding is a new test, not a flaky build)."""

from __future__ import annotations

import json
import os
import tempfile
from pathlib import Path

from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from ..conftest import examples, run_entry

HOSTILE = [
    "!!float abc", "!foo 0", "!!timestamp 2001-99-99", "!!python/name:os.system", "*undefined",
    "1" + "0" * 310, "1e-300", "1e308", "-1e308", ".nan", ".inf", "-.inf", "1e-3", "0", "-0",
    "~", "[]", "{}", "[1, 2]", "{a: 1}", "yes", "'ground'", '"ground\\n"', '"b\\u0000"',
    "&a 1", "0x1F", "0o17", "1_000", "'#ff0000'", "#c8a064", '"' + "x" * 300 + '"',
]  # fmt: skip

scalars = st.one_of(
    st.sampled_from(HOSTILE),
    st.floats(allow_nan=True, allow_infinity=True).map(repr),
    st.integers(-(10**12), 10**12).map(str),
    st.text(max_size=12).map(json.dumps),
)
block_keys = st.sampled_from(["name", "x", "z", "w", "h", "mass", "color", "colour", "<<"])
top_keys = st.sampled_from(["name", "description", "depth", "px_per_m", "tolerance_px",
                            "friction", "blocks", "dpth"])  # fmt: skip
GOOD = {"x": "0", "z": "0", "w": "0.2", "h": "0.2", "mass": "1"}


@st.composite
def scene_texts(draw) -> str:
    lines = [f"name: {draw(st.sampled_from(['t', 'c2', 'x' * 70, '', '!!int 3']))}"]
    for key in draw(st.lists(top_keys, max_size=3)):
        if key != "blocks":
            lines.append(f"{key}: {draw(scalars)}")
    lines.append("blocks:")
    for i in range(draw(st.integers(0, 4))):
        fields = {"name": f"b{i}", **GOOD}
        for key in draw(st.lists(block_keys, max_size=3)):
            fields[key] = draw(scalars)
        if draw(st.booleans()):
            fields["z"] = str(draw(st.sampled_from([0, 0.2, 0.4, 5])))
        lines.append("  - {" + ", ".join(f"{k}: {v}" for k, v in fields.items()) + "}")
    return "\n".join(lines) + "\n"


options = st.lists(
    st.sampled_from(
        [
            ["--json"],
            ["--target", "b0"],
            ["--target", "b9"],
            ["--target", ""],
            ["--analyzer", "qs"],
            ["--analyzer", "lp"],
            ["--analyzer", "qz"],
            ["--planner", "optimal"],
            ["--planner", "xx"],
            ["--max-calls", "0"],
            ["--max-calls", "5"],
            ["--max-seconds", "nan"],
            ["--max-seconds", "-1"],
            ["--all-solutions"],
            ["--explain"],
            ["--bogus"],
            ["--resolution", "10x10"],
        ]
    ),
    max_size=3,
).map(lambda groups: [a for g in groups for a in g])


@settings(max_examples=examples(500), deadline=None, derandomize=True,
          suppress_health_check=[HealthCheck.too_slow])  # fmt: skip
@given(text=scene_texts(), args=options)
def test_hostile_scenes_and_options_never_break_the_front_door(text, args):
    with tempfile.TemporaryDirectory() as folder:
        here = os.getcwd()
        os.chdir(folder)
        try:
            Path("scene.yaml").write_text(text, encoding="utf-8")
            code, err = run_entry(["plan", "scene.yaml", *args])
            written = sorted(p.name for p in Path(folder).iterdir())
        finally:
            os.chdir(here)
    assert code in (0, 1, 2, 3), (code, err)
    assert "Traceback" not in err, err
    assert len(err.splitlines()) <= 25 or "--explain" in args, err
    assert written == ["scene.yaml"], written
