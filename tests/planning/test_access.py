"""What the arm can reach (issue 25): nothing may stand in front of the block it pulls."""

from __future__ import annotations

from disasm.model.scene_file import load_scene, parse_scene
from disasm.planning.access import blocked_pulls, in_front_of

ROW = """\
name: row
depth: 0.5
blocks:
  - {name: f, x: 0.0, y: 0.0, z: 0.0, w: 0.4, d: 0.3, h: 0.3, mass: 4}
  - {name: b, x: 0.0, y: 0.3, z: 0.0, w: 0.4, d: 0.2, h: 0.5, mass: 6}
  - {name: s, x: 0.4, y: 0.0, z: 0.0, w: 0.3, d: 0.5, h: 0.3, mass: 2}
  - {name: t, x: 0.0, y: 0.2, z: 0.5, w: 0.4, d: 0.3, h: 0.2, mass: 1}
"""


def test_a_block_behind_another_is_blocked_until_that_one_is_out():
    scene = parse_scene(ROW, "row.yaml")
    everything = set(scene.names)
    assert in_front_of(scene, "b", everything) == ("f",)  # f covers b's lower part
    assert in_front_of(scene, "f", everything) == ()
    assert in_front_of(scene, "s", everything) == ()  # beside f, touching it: not in front
    assert in_front_of(scene, "t", everything) == ()  # above b's front part: nothing before it
    assert in_front_of(scene, "b", everything - {"f"}) == ()
    assert blocked_pulls(scene, ["b", "f"]) == [("b", ("f",))]
    assert blocked_pulls(scene, ["f", "b"]) == []


def test_in_a_2d_pile_every_block_is_accessible():
    c2 = load_scene("c2")
    assert blocked_pulls(c2, list(c2.names)) == []
