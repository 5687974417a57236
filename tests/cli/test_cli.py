"""`disasm plan` through typer's runner: exit codes, --json shapes, the table, the picture."""

from __future__ import annotations

import json
import subprocess
import sys
import zipfile
from pathlib import Path

import cv2
import numpy as np
import pytest
from typer.testing import CliRunner

from disasm.cli import app

runner = CliRunner()
ROOT = Path(__file__).resolve().parents[2]


def run(*args: str):
    return runner.invoke(app, ["plan", *args])


def test_plan_c2_b2_json_is_the_papers_answer():
    result = run("scenes/c2.yaml", "--target", "b2", "--json")
    assert result.exit_code == 0, result.output
    doc = json.loads(result.stdout)
    assert doc["schema_version"] == 1 and doc["scene"] == "c2"
    assert doc["analyzer"] == "qs" and doc["planner"] == "pd" and doc["target"] == "b2"
    assert doc["safe"] is False
    assert doc["falls"] == ["b5", "b6", "b7"]
    assert doc["sequence"] == ["b6", "b7", "b5", "b2"]
    assert doc["failed"][0] == ["b7"]
    assert doc["analyzer_calls"] == 13
    assert set(doc) == {
        "schema_version", "scene", "analyzer", "planner", "target", "safe", "falls",
        "sequence", "failed", "analyzer_calls", "exhausted",
    }  # fmt: skip


def test_plan_without_target_json_has_every_block():
    doc = json.loads(run("c2", "--json").stdout)
    assert list(doc["blocks"]) == [f"b{i}" for i in range(1, 16)]
    assert doc["blocks"]["b6"] == {"safe": True, "falls": []}
    assert doc["blocks"]["b2"] == {"safe": False, "falls": ["b5", "b6", "b7"]}
    assert all(b not in v["falls"] for b, v in doc["blocks"].items())  # never the pulled block


def test_plan_table_is_readable():
    out = run("c2").stdout.splitlines()
    assert out[0] == "c2: what falls if a block is pulled out now (qs)"
    assert out[1].split() == ["block", "safe", "falls"]
    assert out[3].split() == ["b2", "no", "b5,", "b6,", "b7"]
    assert out[-1] == "10 of 15 blocks can be pulled out at once."


def test_plan_with_target_text():
    out = run("c2", "-t", "b2").stdout
    assert "pulled now, it would drop: b5, b6, b7" in out
    assert "sequence: b6 -> b7 -> b5 -> b2" in out


def test_all_solutions_lists_both_c3_answers():
    doc = json.loads(run("c3", "-t", "b11", "--json", "--all-solutions").stdout)
    assert doc["solutions"] == [["b14", "b15", "b13", "b11"], ["b15", "b14", "b13", "b11"]]


def test_no_safe_sequence_exits_1(tmp_path):
    scene = tmp_path / "beam.yaml"
    scene.write_text(
        "name: beam\nblocks:\n"
        "  - {name: a, x: 0.45, z: 0, w: 0.1, h: 0.2, mass: 2}\n"
        "  - {name: p, x: 0.15, z: 0.2, w: 0.9, h: 0.1, mass: 1}\n"
        "  - {name: l, x: 0.15, z: 0.3, w: 0.2, h: 0.2, mass: 2}\n"
        "  - {name: r, x: 0.85, z: 0.3, w: 0.2, h: 0.2, mass: 1}\n"
    )
    result = run(str(scene), "-t", "a", "--json")
    assert result.exit_code == 1
    assert json.loads(result.stdout)["sequence"] is None


def test_explain_prints_the_trace_on_stderr():
    result = run("c2", "-t", "b10", "--explain")
    assert result.exit_code == 0
    assert "QS for b10 (paper line numbers):" in result.stderr
    assert "FALL(b10)" in result.stderr
    assert "FALL(b10)" not in result.stdout


def test_explain_names_the_rule_or_the_statics_that_decided():
    result = run("c2", "-t", "b10", "--analyzer", "qs+", "--explain")
    assert "qs+ P2-P5: b6 (with no load) tips" in result.stderr
    assert "pulled now, it would drop: b6" in result.stdout
    result = run("c2", "-t", "b10", "--analyzer", "lp", "--explain")
    assert "lp: without b10 the pile collapses (interfaces 1 mm shorter" in result.stderr
    # the two blocks MuJoCo drops, each with the point it turns about
    assert "    b6: turns about (" in result.stderr and "    b7: turns about (" in result.stderr
    result = run("c2", "-t", "b10", "--analyzer", "lp-maxset", "--explain")
    assert "falls: b6; marginal" in result.stderr


def test_png_draws_target_and_fall_set(tmp_path):
    out = tmp_path / "c2.png"
    result = run("c2", "-t", "b2", "--png", str(out))
    assert result.exit_code == 0, result.output
    img = cv2.imread(str(out))
    assert img is not None and img.shape[1] > 1000
    red = np.all(img == (30, 30, 220), axis=2).sum()  # the target's outline
    orange = np.all(img == (0, 140, 255), axis=2).sum()  # the hatching of the fall set
    assert red > 500 and orange > 5000


def test_png_into_a_missing_folder_is_a_clear_error(tmp_path):
    result = run("c2", "--png", str(tmp_path / "nope" / "x.png"))
    assert result.exit_code == 2
    assert result.stderr.startswith("--png: folder ")
    assert result.stderr.count("\n") == 1


@pytest.mark.sim
@pytest.mark.parametrize(
    ("args", "message"),
    [
        (
            ["--from-render", "--resolution", "12x"],
            "expected WIDTHxHEIGHT such as 1280x960, got '12x'",
        ),
        (
            ["--from-render", "--resolution", "5000x100"],
            "5000x100 is outside 64-4096 pixels per side",
        ),
        (["--resolution", "640x480"], "only with --from-render"),
    ],
)
def test_a_bad_resolution_is_one_clear_line(args, message):
    result = run("c1", *args)
    assert result.exit_code == 2
    assert result.stderr == f"--resolution: {message}\n"


def test_plan_does_not_import_mujoco_or_opencv():
    """The reasoning core and `disasm plan` (with QS) stay free of MuJoCo, OpenCV, the renderer
    and scipy (which only the statics analyzer loads)."""
    code = (
        "import sys\n"
        "from disasm.cli import app\n"
        "try:\n    app(['plan', 'c2', '-t', 'b2', '--json'])\nexcept SystemExit:\n    pass\n"
        "heavy = sorted(m for m in ('mujoco', 'cv2', 'OpenGL', 'scipy', 'highspy')\n"
        "               if m in sys.modules)\n"
        "print('HEAVY', heavy)\n"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert "HEAVY []" in out.stdout


def test_no_cli_module_loads_anything_heavy_at_import():
    """cli/ parses, calls the library and prints: importing every one of its modules loads
    neither MuJoCo, OpenCV, scipy nor even NumPy."""
    code = (
        "import importlib, pkgutil, sys\n"
        "import disasm.cli\n"
        "for m in pkgutil.iter_modules(disasm.cli.__path__):\n"
        "    importlib.import_module('disasm.cli.' + m.name)\n"
        "print(sorted(m for m in ('mujoco', 'cv2', 'scipy', 'numpy') if m in sys.modules))\n"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout == "[]\n"


def test_completions_offer_exactly_what_the_library_knows():
    from disasm.cli import options
    from disasm.experiment.generate import STYLES, WALL_STYLE
    from disasm.model.scene import MAX_SEED
    from disasm.model.scene_file import bundled_scene_names
    from disasm.planning import PLANNERS
    from disasm.reasoning import ANALYZERS

    assert tuple(ANALYZERS) == options.ANALYZERS and tuple(PLANNERS) == options.PLANNERS
    assert options.MAX_SEED == MAX_SEED
    assert (*STYLES, "mixed", WALL_STYLE) == options.STYLES
    assert options._completing(*options.ANALYZERS)("qs") == ["qs", "qs-literal", "qs-front", "qs+"]
    assert options._scene_names("c") == list(bundled_scene_names())
    help_text = runner.invoke(app, ["plan", "--help"], terminal_width=200).stdout
    assert all(name in help_text for name in (*ANALYZERS, *PLANNERS))


def test_every_package_is_in_the_wheel_list():
    """pyproject names the packages a wheel ships; a folder left out would be missing from
    `pip install disasm` but not from this checkout."""
    import tomllib

    listed = set(tomllib.loads((ROOT / "pyproject.toml").read_text())["tool"]["setuptools"]
                 ["packages"])  # fmt: skip
    folders = {".".join(p.parent.relative_to(ROOT).parts)
               for p in (ROOT / "disasm").rglob("__init__.py")}  # fmt: skip
    assert folders <= listed


@pytest.mark.slow
def test_bundled_scenes_ship_inside_the_wheel(tmp_path):
    subprocess.run(
        [sys.executable, "-m", "pip", "wheel", "--no-deps", "-q", "-w", str(tmp_path), str(ROOT)],
        check=True,
    )
    wheel = next(tmp_path.glob("disasm-*.whl"))
    contents = set(zipfile.ZipFile(wheel).namelist())
    assert {"disasm/scenes/c1.yaml", "disasm/scenes/c2.yaml", "disasm/scenes/c3.yaml"} <= contents
    packages = {str(p.relative_to(ROOT)) for p in (ROOT / "disasm").rglob("__init__.py")}
    assert packages <= contents  # every folder of the package
    assert {"disasm/py.typed", "disasm/assets/iiwa14.xml"} <= contents


def test_the_optimal_planner_answers_with_pds_json_shape_and_sequence(bundled):
    # the CLI's side of it; planning/test_optimal.py compares every bundled target
    for name, b in (("c1", "b5"), ("c2", "b2"), ("c2", "b10"), ("c3", "b11")):
        pd = json.loads(run(name, "-t", b, "--json").stdout)
        opt = json.loads(run(name, "-t", b, "--json", "--planner", "optimal").stdout)
        assert set(opt) == set(pd) and opt["planner"] == "optimal"
        for key in ("falls", "sequence", "safe", "exhausted"):
            assert opt[key] == pd[key], (name, b, key)
        assert opt["analyzer_calls"] <= pd["analyzer_calls"]


def test_a_planning_budget_gives_up_with_one_line_and_exit_1():
    result = run("c3", "-t", "b5", "--planner", "optimal", "--max-calls", "10")
    assert result.exit_code == 1
    assert result.stderr == (
        "optimal gave up: 10 analyzer calls used, no answer (raise --max-calls or --max-seconds)\n"
    )
    assert "no answer within the budget." in result.stdout
    result = run("c3", "-t", "b5", "--planner", "bfs")
    assert result.exit_code == 2
    assert result.stderr == "--planner: unknown planner 'bfs'; known: pd, optimal\n"


def test_the_statics_table_flags_marginal_verdicts():
    doc = json.loads(run("c2", "--analyzer", "lp", "--json").stdout)
    b10 = doc["blocks"]["b10"]
    # unsafe only with the margin (lp-nominal calls it safe), and b6, b7 go as in MuJoCo
    assert b10["safe"] is False and b10["marginal"] is True and {"b6", "b7"} <= set(b10["falls"])
    assert doc["blocks"]["b11"] == {"safe": False, "falls": ["b13", "b14", "b15"]}
    row = f"b10    no    {', '.join(b10['falls'])}  (marginal)"
    assert row in run("c2", "--analyzer", "lp").stdout
    assert json.loads(run("c2", "--analyzer", "lp-nominal", "--json").stdout)["blocks"]["b10"][
        "safe"
    ]


@pytest.mark.parametrize(
    "args",
    [["plan", "c2"], ["plan", "--help"], ["plan", "c2", "--analyzer", "qq"], ["simulate", "--help"],
     ["plan", "c2", "--target", "b2", "--json"]],
)  # fmt: skip
def test_the_app_holding_one_command_answers_as_the_whole_app(args):
    """`main` runs a named command from an app that holds it alone (cold start): the same
    output, errors and exit code as the whole app."""
    from disasm.cli.app import app, app_for

    one = app_for(args)
    assert one is not app and len(one.registered_commands) == 1
    whole, alone = (CliRunner().invoke(a, args, prog_name="disasm") for a in (app, one))
    assert (alone.exit_code, alone.stdout, alone.stderr) == (
        whole.exit_code, whole.stdout, whole.stderr)  # fmt: skip
    assert app_for(["--help"]) is app and app_for(["plna"]) is app
