"""Contacts in depth (issue 25): the paper's relations carried into y, from the boxes."""

from __future__ import annotations

import pytest

from disasm.experiment.generate import Draw, draw_scene
from disasm.model.contacts import contacts_of
from disasm.model.relations import relations_of
from disasm.model.scene import GROUND
from disasm.model.scene_file import load_scene, parse_scene

from ..conftest import TRUCK_ROW, examples

ROW = TRUCK_ROW + "  - {name: b4, x: 0.4, y: 0.0, z: 0.0, w: 0.3, d: 0.7, h: 0.2, mass: 2}\n"
# a carton over the front edge of the one it rests on: the front view shows it squarely on top
OUT_FRONT = """\
name: out_front
depth: 0.3
blocks:
  - {name: low, x: 0.0, y: 0.2, z: 0.0, w: 0.4, d: 0.3, h: 0.3, mass: 5}
  - {name: top, x: 0.0, y: 0.0, z: 0.3, w: 0.4, d: 0.3, h: 0.2, mass: 2}
"""


def test_a_box_on_the_back_row_lies_on_that_row_alone_over_the_area_they_share():
    k = contacts_of(parse_scene(ROW, "row.yaml"))
    assert k.lies_on == {"b1": (GROUND,), "b2": (GROUND,), "b3": ("b2",), "b4": (GROUND,)}
    assert k.patch[("b3", "b2")] == pytest.approx((0.0, 0.4, 0.3, 0.7))
    assert k.side_y == {("b1", "b2"): pytest.approx((0.0, 0.4, 0.0, 0.3))}  # b2 behind b1
    # b4 stands right of b1 and of b2, each over the depth and height they share
    assert k.side_x[("b1", "b4")] == pytest.approx((0.0, 0.3, 0.0, 0.2))
    assert k.side_x[("b2", "b4")] == pytest.approx((0.3, 0.7, 0.0, 0.2))
    assert k.centre["b3"] == pytest.approx((0.2, 0.4, 0.65))


def test_a_box_sticking_out_towards_the_camera_has_its_centre_off_its_patch():
    k = contacts_of(parse_scene(OUT_FRONT, "front.yaml"))
    _, _, y0, y1 = k.patch[("top", "low")]
    assert (y0, y1) == pytest.approx((0.2, 0.3))  # 10 cm of its 30 cm depth
    assert not y0 < k.centre["top"][1] < y1  # its centre is over the air in front


@pytest.mark.parametrize("name", ["c1", "c2", "c3"])
def test_on_a_2d_pile_the_contacts_are_the_relations_over_the_whole_depth(name):
    _same_as_relations(load_scene(name))


def test_on_generated_2d_piles_the_contacts_are_the_relations():
    for k in range(examples(100)):
        _same_as_relations(draw_scene(9, k, Draw((3, 20))))


def _same_as_relations(scene):
    rel, k = relations_of(scene), contacts_of(scene)
    assert dict(k.lies_on) == dict(rel.lies_on)
    assert {p: r[:2] for p, r in k.patch.items()} == dict(rel.border)
    assert {p: r[2:] for p, r in k.side_x.items()} == dict(rel.beside)
    assert k.side_y == {}  # one row: nothing stands behind anything
    front, back = {r[2:] for r in k.patch.values()}.pop()
    assert back - front == pytest.approx(scene.depth)
