"""What the arm can reach (issue 25): nothing may stand in front of the block it pulls."""

from __future__ import annotations

import pytest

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


@pytest.mark.parametrize("planner", ["pd", "optimal"])
def test_a_target_behind_others_is_planned_with_them_out_first(planner):
    from disasm.api import pile_of, plan

    from ..conftest import TRUCK_ROW

    # b2 stands behind b1 and carries b3: the arm takes b1 out, b3 off, then b2
    found = plan(pile_of(parse_scene(TRUCK_ROW, "row.yaml")), "b2", "qs", planner)
    assert found.sequence == ("b1", "b3", "b2")
    assert found.in_front == ("b1",) and found.falls == ("b3",)
    flat = plan(pile_of(load_scene("c2")), "b2", "qs", planner)
    assert flat.sequence == ("b6", "b7", "b5", "b2") and flat.in_front == ()


@pytest.mark.parametrize("planner", ["pd", "optimal"])
def test_what_a_block_in_front_carries_comes_off_before_it(planner):
    """A bonded wall two rows deep: b7 stands behind b1, and b1 carries the half carton b13 (as
    b7 carries b19, behind b13). The arm takes b13 off, then b1, then b19, then b7; the
    planner's blocks to take off are closed under what stands in front and what a block in
    front drops (before, there was no safe sequence)."""
    from disasm.api import pile_of, plan
    from disasm.experiment.walls import bonded_wall

    found = plan(pile_of(bonded_wall(columns=6, layers=4, rows=2)), "b7", "lp", planner)
    assert found.sequence == ("b13", "b1", "b19", "b7")
    assert found.in_front == ("b1",) and found.falls == ("b19",)
