"""QS on a pile in depth (issue 25): the paper's rules with the interval tests read on the ground
plane (model/support.py): pivots are the hull of the contact patches, "between" strictly inside
it, "beyond one side" beyond one of its edges."""

from __future__ import annotations

import pytest

from disasm.api import pile_of, survey
from disasm.model.contacts import contacts_of
from disasm.model.scene_file import parse_scene
from disasm.model.support import EVERYWHERE, between, hull, pivots, protrudes
from disasm.reasoning import QS

from ..conftest import ACROSS, BACK_ROW, DEPTH_PULLS, OUT_FRONT, SEESAW_Y, TRUCK_ROW


@pytest.mark.parametrize(
    ("text", "pulled", "falls"),
    [
        (TRUCK_ROW, "b1", set()),  # b3 rests on b2 alone
        (TRUCK_ROW, "b2", {"b3"}),
        (OUT_FRONT, "cw", {"top"}),  # its centre is 5 cm in front of its patch on low
        (BACK_ROW, "f", set()),
        (BACK_ROW, "k", {"t"}),
        (ACROSS, "k", set()),  # its centre stays inside its patch on f
        (ACROSS, "f", {"t"}),
        # as in 2D, QS's FALL does not ask whether a block under the pulled one tips with what
        # is left on it: MuJoCo drops the plank either way (tests/sim/test_depth.py)
        (SEESAW_Y, "bw", set()),
        (SEESAW_Y, "fw", set()),
    ],
)
def test_qs_in_depth_on_the_hand_made_piles(text, pulled, falls):
    pile = pile_of(parse_scene(text, "pile.yaml"))
    assert QS().falls(pile, pulled) == falls


def test_the_front_view_cannot_tell_what_qs_in_depth_sees():
    # the same carton, seen only from the front, sits squarely on its support
    deep = contacts_of(parse_scene(OUT_FRONT, "front.yaml"))
    patch = pivots(deep, ["top"], ["low"])
    centre = deep.centre["top"][:2]
    assert not between(patch, centre)  # 5 cm out over the air in front
    assert protrudes(patch, centre, None) == "the edge (0.000, 0.200)-(0.400, 0.200)"  # the front


def test_between_is_strict_and_beyond_is_closed_on_the_plane():
    square = hull([(0.0, 0.0), (1.0, 0.0), (1.0, 1.0), (0.0, 1.0), (0.5, 0.5)])
    assert square.vertices == ((0.0, 0.0), (1.0, 0.0), (1.0, 1.0), (0.0, 1.0))
    assert between(square, (0.5, 0.5)) and not between(square, (1.0, 0.5))  # R3: an edge falls
    assert protrudes(square, (1.0, 0.5), None) is not None  # R5: on the edge is beyond it
    load = hull([(1.0, 0.2), (1.5, 0.2), (1.5, 0.8)])
    assert protrudes(square, (1.2, 0.5), load) == "the edge (1.000, 0.000)-(1.000, 1.000)"
    assert protrudes(square, (1.2, 0.5), hull([(0.2, 0.2), (0.4, 0.2), (0.3, 0.4)])) is None
    assert protrudes(EVERYWHERE, (5.0, 5.0), None) is None  # nothing is beyond the ground


def test_the_maximal_stable_subset_still_reasons_on_2d_piles_only_and_says_so():
    from disasm.errors import InputError

    pile = pile_of(parse_scene(TRUCK_ROW, "row.yaml"))
    for name in ("qs", "qs+", "lp", "lp-nominal"):
        assert survey(pile, name)["b2"] == ("b3",), name
    for name in ("lp-maxset", "lp-maxset-nominal"):
        with pytest.raises(InputError, match="reasons on 2D piles only"):
            survey(pile, name)


@pytest.mark.parametrize(("text", "pulled", "moved"), DEPTH_PULLS)
def test_qs_plus_in_depth_on_the_hand_made_piles(text, pulled, moved):
    from disasm.reasoning import QSPlus

    pile = pile_of(parse_scene(text, "pile.yaml"))
    falls = QSPlus().falls(pile, pulled)
    if (text, pulled) == (SEESAW_Y, "fw"):
        # P1 examines the base; P2 tips it with its exclusive load (the plank and bw), whose
        # centre is 1 cm behind its back edge; in MuJoCo the plank tips off the heavy base
        assert falls == {*moved, "base"}
    else:
        assert falls == set(moved)  # P1 and P2 catch the seesaw along y that QS misses


def test_plan_takes_a_pile_in_depth_and_pd_runs_on_qs_in_depth(tmp_path):
    from typer.testing import CliRunner

    from disasm.cli import app

    path = tmp_path / "truck_row.yaml"
    path.write_text(TRUCK_ROW)
    result = CliRunner().invoke(app, ["plan", str(path), "--target", "b2"])
    assert result.exit_code == 0, result.output
    assert result.stdout.splitlines()[1:4] == [
        "pulled now, it would drop: b3",
        "in front of it: b1 (the arm takes it out first)",  # b2 stands behind b1
        "sequence: b1 -> b3 -> b2",
    ]


def test_plan_png_draws_a_pile_in_depth_in_three_views(tmp_path):
    import cv2
    import numpy as np
    from typer.testing import CliRunner

    from disasm.cli import app
    from disasm.figures.pile import FALL_COLOR, TARGET_COLOR
    from disasm.figures.views import panels, three_views

    path = tmp_path / "truck_row.yaml"
    path.write_text(TRUCK_ROW)
    png = tmp_path / "p.png"
    result = CliRunner().invoke(app, ["plan", str(path), "--target", "b2", "--png", str(png)])
    assert result.exit_code == 0, result.output
    scene = parse_scene(TRUCK_ROW, str(path))
    con = contacts_of(scene)
    assert np.array_equal(cv2.imread(str(png)), three_views(scene, con, "b2", ["b3"]))
    front, side, top = panels(scene, con, "b2", ["b3"])
    red = [int(np.all(p == TARGET_COLOR, axis=2).sum()) for p in (front, side, top)]
    hatched = [int(np.all(p == FALL_COLOR, axis=2).sum()) for p in (front, side, top)]
    # b2 (the target) shows in front and side but is hidden under b3 from above; b3 falls
    assert red[0] > 500 and red[1] > 500 and red[2] == 0, red
    assert min(hatched) > 500, hatched


@pytest.mark.sim
def test_plan_render_colours_mujocos_own_render_by_the_verdict(tmp_path):
    import cv2
    from typer.testing import CliRunner

    from disasm.cli import app

    path = tmp_path / "truck_row.yaml"
    path.write_text(TRUCK_ROW)
    render = tmp_path / "r.png"
    result = CliRunner().invoke(app, ["plan", str(path), "--target", "b2", "--render",
                                      str(render)])  # fmt: skip
    assert result.exit_code == 0, result.output
    shot = cv2.imread(str(render)).astype(int)  # MuJoCo's render, lit: hues, not exact colours
    b, g, r = shot[..., 0], shot[..., 1], shot[..., 2]
    assert ((r > 80) & (g < 0.3 * r) & (b < 0.3 * r)).sum() > 2000  # the target, red
    assert ((r > 120) & (g > 0.35 * r) & (g < 0.75 * r) & (b < 0.2 * r)).sum() > 2000  # orange


@pytest.mark.parametrize(
    ("text", "pulled", "front_says", "truth"),
    [
        (TRUCK_ROW, "b1", {"b2", "b3"}, set()),  # b2's face shows above b1's, as if on it
        (OUT_FRONT, "cw", set(), {"top"}),  # squarely on its support, from the front: dangerous
        (BACK_ROW, "f", {"k", "t"}, set()),
        (ACROSS, "k", set(), set()),  # k is wholly behind f: the front view knows nothing of it
        (ACROSS, "f", {"t"}, {"t"}),
    ],
)
def test_qs_front_says_what_the_front_view_alone_concludes(text, pulled, front_says, truth):
    from disasm.reasoning import get_analyzer

    pile = pile_of(parse_scene(text, "pile.yaml"))
    assert get_analyzer("qs-front", "analyzer").falls(pile, pulled) == front_says
    assert QS().falls(pile, pulled) == truth  # in depth, QS sees what MuJoCo does here


@pytest.mark.parametrize("name", ["c1", "c2", "c3"])
def test_on_a_2d_pile_qs_front_is_qs(name):
    from disasm.model.scene_file import load_scene

    pile = pile_of(load_scene(name))
    assert survey(pile, "qs-front") == survey(pile, "qs")
