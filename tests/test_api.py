"""The public API (`import disasm`): what it exports, that it stays light, that it answers."""

from __future__ import annotations

import doctest
import subprocess
import sys

import pytest

import disasm


def test_the_module_docstring_example_runs():
    result = doctest.testmod(disasm, verbose=False)
    assert result.attempted == 4 and result.failed == 0


@pytest.mark.sim
def test_every_exported_name_resolves_and_is_documented():
    for name in disasm.__all__:
        value = getattr(disasm, name)
        assert value is not None, name
    for name in ("load_scene", "relations_of", "plan", "survey", "get_analyzer", "versions",
                 "pile_of", "simulate", "evaluate"):  # fmt: skip
        assert getattr(disasm, name).__doc__, name
    import pydoc

    page = pydoc.render_doc(disasm, renderer=pydoc.plaintext)  # what help(disasm) shows
    for name in ("plan", "survey", "simulate", "evaluate", "pile_of"):
        assert f"    {name}(" in page, name
    assert "Returns:" in page and "Raises:" in page
    with pytest.raises(AttributeError, match="no attribute 'nothing'"):
        disasm.nothing  # noqa: B018


def test_importing_disasm_and_planning_load_no_mujoco_opencv_or_scipy():
    probe = (
        "import sys, disasm\n"
        "heavy = ('mujoco', 'cv2', 'scipy')\n"
        "assert not [m for m in (*heavy, 'numpy') if m in sys.modules], 'at import'\n"
        "pile = disasm.Pile.of(disasm.relations_of(disasm.load_scene('c3')))\n"
        "assert disasm.plan(pile, 'b11', planner='optimal').sequence\n"
        "print([m for m in heavy if m in sys.modules])\n"
    )
    out = subprocess.run([sys.executable, "-c", probe], capture_output=True, text=True, check=True)
    assert out.stdout == "[]\n"


@pytest.fixture(scope="module")
def c2():
    return disasm.Pile.of(disasm.relations_of(disasm.load_scene("c2")))


def test_plan_is_pd_and_takes_analyzers_by_name_or_object(c2):
    by_name = disasm.plan(c2, "b2", "qs", "pd")
    by_object = disasm.plan(c2, "b2", disasm.get_analyzer("qs"), "optimal")
    assert by_name.sequence == by_object.sequence == ("b6", "b7", "b5", "b2")
    assert by_name.analyzer_calls == 13 and len(by_name.failed) == 9  # the paper's Table 1
    assert disasm.plan(c2, "b2", all_solutions=True).solutions[0] == by_name.sequence


def test_survey_says_what_falls_for_every_block(c2):
    table = disasm.survey(c2)
    assert table["b2"] == ("b5", "b6", "b7") and table["b10"] == ()
    assert set(disasm.survey(c2, "qs+")["b10"]) >= {"b6"}  # qs+ catches the paper's mistake


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        ({"target": "b99"}, "target: unknown block 'b99'"),
        ({"target": "b2", "analyzer": "qz"}, "analyzer: unknown analyzer 'qz'"),
        ({"target": "b2", "planner": "a*"}, "planner: unknown planner 'a*'"),
    ],
)
def test_errors_name_the_parameter_not_a_cli_option(c2, kwargs, message):
    with pytest.raises(disasm.DisasmError) as info:
        disasm.plan(c2, **kwargs)
    assert str(info.value).startswith(message)
