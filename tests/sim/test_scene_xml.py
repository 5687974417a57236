"""The scene.xml a run writes opens at rest in plain MuJoCo, in a fresh process: from its start
keyframe (the run's own start state) and from the model's default state alike."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest
from typer.testing import CliRunner

from disasm.cli import app

# Loads scene.xml with MuJoCo alone, steps 2 s, prints how far each body went (metres).
PROBE = """
import json, sys
import mujoco, numpy as np
m = mujoco.MjModel.from_xml_path(sys.argv[1])
d = mujoco.MjData(m)
if sys.argv[2] == "key":
    mujoco.mj_resetDataKeyframe(m, d, 0)
mujoco.mj_forward(m, d)
start = d.xpos.copy()
for _ in range(round(2.0 / m.opt.timestep)):
    mujoco.mj_step(m, d)
moved = np.linalg.norm(d.xpos - start, axis=1)
print(json.dumps({"nkey": int(m.nkey), "key": m.key(0).name if m.nkey else None,
                  "moved": {m.body(b).name: float(moved[b]) for b in range(1, m.nbody)}}))
"""


def probe(xml: Path, start: str) -> dict:
    out = subprocess.run([sys.executable, "-c", PROBE, str(xml), start], capture_output=True,
                         text=True, check=True)  # fmt: skip
    return json.loads(out.stdout)


@pytest.fixture(scope="module")
def arm_scene_xml(tmp_path_factory) -> Path:
    folder = tmp_path_factory.mktemp("view")
    no_display = {"PATH": "", "MUJOCO_GL": "egl"}
    result = subprocess.run([sys.executable, "-m", "disasm", "view", "c2"], cwd=folder,
                            capture_output=True, text=True, env=no_display)  # fmt: skip
    assert result.returncode == 3, result.stderr  # no display: it says where scene.xml is
    return folder / result.stderr.split("The scene is in ")[1].split(":")[0]


@pytest.mark.parametrize("start", ["key", "default"])
def test_the_arm_scene_opens_at_rest(arm_scene_xml, start):
    doc = probe(arm_scene_xml, start)
    assert doc["nkey"] == 1 and doc["key"] == "start"
    blocks = {n: v for n, v in doc["moved"].items() if n.startswith("block/")}
    arm = {n: v for n, v in doc["moved"].items() if n.startswith("arm/")}
    # the platform, the base, 7 links, the cup and the conveyor nose (parked below the floor)
    assert len(blocks) == 15 and len(arm) == 11
    worst = max(doc["moved"], key=doc["moved"].get)
    assert doc["moved"][worst] < 1e-3, f"{worst} moved {doc['moved'][worst] * 1000:.1f} mm"


def test_a_vanish_run_s_scene_xml_opens_at_rest(tmp_path):
    result = CliRunner().invoke(app, ["simulate", "c3", "-b", "b15", "--mode", "vanish",
                                      "--no-log", "--out", str(tmp_path)])  # fmt: skip
    assert result.exit_code == 0, result.output
    doc = probe(tmp_path / "scene.xml", "key")
    assert len(doc["moved"]) == 15 and max(doc["moved"].values()) < 1e-3


@pytest.mark.parametrize("look", ["default", "cardboard"])
@pytest.mark.parametrize(("w", "h", "d"), [(0.004, 0.004, 0.3), (0.003, 0.003, 0.003),
                                           (0.4, 0.3, 0.003)])  # fmt: skip
def test_the_smallest_cartons_a_scene_allows_compile_in_every_look(look, w, h, d):
    """Issue 33: a 4 mm carton's face was inset by 2 mm to size 0, and every command that
    builds MuJoCo ended in MuJoCo's ValueError (a traceback; e0f61da). The scene's own limits
    (3 px of 1000 px/m) compile in both looks, and every face stays inside its block's front."""
    from dataclasses import replace

    import mujoco
    import numpy as np

    from disasm.model.scene_file import parse_scene
    from disasm.sim.mjcf import block_body, build_tree, to_xml
    from disasm.sim.params import DEFAULT

    scene = parse_scene(
        "name: tiny\ndepth: 0.3\nblocks:\n"
        "  - {name: b1, x: 0.0, z: 0.0, w: 0.4, h: 0.3, mass: 4}\n"
        f"  - {{name: b2, x: 0.1, y: 0.0, z: 0.3, w: {w}, h: {h}, d: {d}, mass: 0.01}}\n",
        "tiny.yaml",
    )
    model = mujoco.MjModel.from_xml_string(to_xml(build_tree(scene, replace(DEFAULT, look=look),
                                                             arm=False)))  # fmt: skip
    body = model.body(block_body("b2")).id
    faces = [model.geom(i) for i in range(model.ngeom) if model.geom(i).bodyid[0] == body]
    assert len(faces) >= 2
    for g in faces:
        assert (g.size > 0).all(), g.name
        reach = np.abs(g.pos[[0, 2]]) + g.size[[0, 2]]
        assert (reach <= np.array([w, h]) / 2 + 1e-9).all(), (g.name, reach)
