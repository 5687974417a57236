"""The docs show what the code does: their examples are run and compared."""

from __future__ import annotations

import re
from pathlib import Path

import pytest
from typer.testing import CliRunner

from disasm.cli import app
from disasm.model.scene_file import parse_scene

ROOT = Path(__file__).resolve().parent.parent


def fenced(path: Path, lang: str) -> list[str]:
    return re.findall(rf"```{lang}\n(.*?)```", path.read_text(), flags=re.S)


def test_readme_opens_with_the_two_commands():
    first = fenced(ROOT / "README.md", "sh")[0].splitlines()
    assert [line.split("#")[0].strip() for line in first] == ["make demo", "make test"]


@pytest.mark.sim
@pytest.mark.locked
def test_readme_console_transcripts_are_real_output(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)  # `disasm simulate` writes its run folder here
    for block in fenced(ROOT / "README.md", "console"):
        command, *shown = block.rstrip("\n").splitlines()
        args = command.removeprefix("$ disasm ").split()
        result = CliRunner().invoke(app, args)
        expected = [line for line in shown if line != "..."]
        # data goes to stdout; --explain writes its trace to stderr, before the plan
        streams = (result.stdout.splitlines(), (result.stderr + result.stdout).splitlines())
        assert any(lines[: len(expected)] == expected for lines in streams), command


def test_scene_format_examples_load():
    flat, deep, parcels = fenced(ROOT / "docs" / "scene-format.md", "yaml")
    scene = parse_scene(flat, "scene-format.md")
    assert scene.names == ("l", "r", "p", "t") and scene.block("t").color == "#c8a064"
    assert not scene.in_depth
    row = parse_scene(deep, "scene-format.md")
    assert row.in_depth and row.block("b3").y == 0.1
    (page,) = fenced(ROOT / "docs" / "depth.md", "yaml")
    assert parse_scene(page, "depth.md") == row
    known = parse_scene(parcels, "scene-format.md")  # issue 26's ranges
    assert known.mass_ranges() == {"b1": (2.0, 8.0), "b2": (1.5, 2.5)}


def test_readme_python_examples_print_what_their_comments_say():
    import ast

    (block,) = fenced(ROOT / "README.md", "python")
    scope: dict = {}
    checked = 0
    for line in block.splitlines():
        code, _, comment = line.partition("#")
        if not code.strip():
            continue
        if comment.strip().startswith("("):  # `expr  # (value)...`: the value it shows
            shown = comment.strip().split(")")[0] + ")"
            assert eval(code, scope) == ast.literal_eval(shown), line
            checked += 1
        else:
            exec(code, scope)
    assert checked == 2
