"""The collapse mechanism (lp's kinematic side): the dual of the equilibrium LP, and fall sets
that respect physics where the maximal stable subset does not."""

from __future__ import annotations

from hypothesis import given, settings
from hypothesis import strategies as st

from disasm.reasoning.mechanism import LP, Kinematics, Mechanism, collapse
from disasm.reasoning.statics import MaxSetLP, equilibrium_exists

from ..conftest import BRIDGE_LOADED as BRIDGE
from ..conftest import CANTILEVER, SEESAW, dropped_piles, examples, pile_of


@settings(max_examples=examples(60), deadline=None)
@given(dropped_piles(min_blocks=2, max_blocks=7), st.data(), st.sampled_from([0.0, 0.25, 0.5]))
def test_the_mechanism_lp_is_the_dual_of_the_equilibrium_lp(scene, data, mu):
    """Farkas: the blocks can all stay under admissible forces exactly when no admissible motion
    lowers them (same interfaces, same friction)."""
    rel = pile_of(scene).relations
    pulled = data.draw(st.sampled_from(scene.names))
    alive = frozenset(scene.names) - {pulled}
    stands = equilibrium_exists(rel, alive, mu, big_m=1000.0)
    assert stands == (not collapse(rel, alive, mu).falls), (pulled, mu)


def test_a_seesaw_drops_its_plank_with_the_other_box():
    pile = pile_of(SEESAW)
    assert LP().falls(pile, "left") == {"plank", "right"}
    assert LP(robust=False).falls(pile, "right") == {"plank", "left"}
    assert MaxSetLP().falls(pile, "left") == {"right"}  # the maximal stable subset keeps the plank


def test_a_cantilever_falls_without_its_counterweight_and_stands_without_its_load():
    pile = pile_of(CANTILEVER)
    assert LP().falls(pile, "weight") == {"beam", "load"}
    assert LP().falls(pile, "load") == frozenset()


def test_a_bridge_whose_load_sits_over_one_post_needs_only_that_post():
    pile = pile_of(BRIDGE)
    assert LP().falls(pile, "west") == frozenset()
    assert LP().falls(pile, "east") == {"deck", "load"}


def test_explain_names_who_moves_about_which_point_and_how_fast_the_pile_drops():
    lines = LP().explain(pile_of(SEESAW), "left")
    assert lines[0].startswith("lp: without left the pile collapses (interfaces 1 mm shorter, 0.6 "
                               "of the friction; ")  # fmt: skip
    assert "; its mass centre drops " in lines[0]
    # both turn about the post's right top corner, (0.1, 0.3), to a pixel
    for line, block in zip(lines[1:], ("plank", "right"), strict=True):
        x, z = (float(v) for v in line.split("(")[1].split(")")[0].split(", "))
        assert line.startswith(f"  {block}: turns about") and abs(x - 0.1) < 2e-3 and z == 0.3
    assert ": it stands (" in LP().explain(pile_of(CANTILEVER), "load")[0]


def test_plan_png_draws_the_mechanism_arrows_and_pivots(tmp_path):
    import cv2
    import numpy as np

    from disasm.figures.mechanism import VELOCITY_COLOR, draw_verdict

    pile = pile_of(SEESAW)
    for analyzer, expect_arrows in ((LP(), True), (MaxSetLP(), False)):
        path = tmp_path / f"{analyzer.name}.png"
        falls = tuple(sorted(analyzer.falls(pile, "left")))
        draw_verdict(SEESAW, pile, analyzer, path, "left", falls)
        img = cv2.imread(str(path))
        arrows = int(np.all(img == VELOCITY_COLOR, axis=2).sum())
        assert (arrows > 50) == expect_arrows, analyzer.name


@settings(max_examples=examples(30), deadline=None)
@given(dropped_piles(min_blocks=3, max_blocks=8), st.data())
def test_one_model_answers_every_remaining_set_as_a_fresh_one_in_any_order(scene, data):
    """Kinematics re-solves one HiGHS model with new bounds: the answers must not depend on the
    questions asked before (PD's order) and must equal a model built for that set alone."""
    rel = pile_of(scene).relations
    sets = data.draw(st.lists(st.sets(st.sampled_from(scene.names), max_size=3), min_size=2,
                              max_size=6))  # fmt: skip
    model = Kinematics(rel, 0.3)
    for removed in sets + sets[::-1]:
        alive = frozenset(scene.names) - removed
        assert model.collapse(alive).falls == collapse(rel, alive, 0.3).falls, removed


def test_a_block_that_barely_moves_gets_a_dot_not_an_arrow(tmp_path):
    """A mover whose velocity is too small to draw (it moves only because another does) used to
    crash cv2.arrowedLine with a head longer than the arrow."""
    import cv2

    from disasm.figures.mechanism import draw_mechanism

    slow = Mechanism(frozenset({"plank"}), -0.1, {"plank": (1e-4, 0.0, 0.0)}, {"plank": None})
    draw_mechanism(SEESAW, slow, tmp_path / "slow.png", "left")
    assert cv2.imread(str(tmp_path / "slow.png")) is not None
