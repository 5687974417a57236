"""The scripts in examples/ use only the public API and print what the paper and MuJoCo say."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"


def run_example(name: str, cwd: Path) -> list[str]:
    env = {**os.environ, "MUJOCO_GL": os.environ.get("MUJOCO_GL", "egl")}
    out = subprocess.run([sys.executable, str(EXAMPLES / name)], cwd=cwd, env=env,
                         capture_output=True, text=True, check=True)  # fmt: skip
    assert out.stderr == ""
    return out.stdout.splitlines()


def test_examples_import_nothing_but_the_public_api():
    for script in EXAMPLES.glob("*.py"):
        imports = [line for line in script.read_text().splitlines()
                   if line.startswith(("import ", "from "))]  # fmt: skip
        assert imports == ["import disasm"], script.name


def test_plan_example_prints_the_papers_sequence_for_c2_b2(tmp_path):
    assert run_example("plan_c2_b2.py", tmp_path) == [
        "pulled now, b2 would drop b5, b6, b7",  # the paper's fall(b2) \ {b2}
        "take off in order: b6 -> b7 -> b5 -> b2",  # and its PD sequence
        "QS calls: 13",  # Table 1: 13 calls of QS
    ]


@pytest.mark.sim
def test_pull_example_shows_the_papers_c2_b10_mistake_in_memory(tmp_path):
    lines = run_example("pull_c2_b10.py", tmp_path)
    assert lines[0] == "QS predicts: nothing falls"
    assert lines[1] == "in simulation: b6, b7 moved"  # the paper: b6 and b7 fall in fact
    assert [line.split(":")[0].strip() for line in lines[2:]] == ["b6", "b7"]
    assert list(tmp_path.iterdir()) == []  # in memory: not a file written
