"""QS (Alg. 1-3) on piles small enough to work by hand; each answer is derived in the comment."""

from __future__ import annotations

from hypothesis import given, settings

from disasm.model.relations import Pile, relations_of
from disasm.reasoning.qs import LITERAL, PAPER, qual_stab

from ..conftest import BRIDGE, COUNTERWEIGHT, TOWER, dropped_piles, examples, pile_of, scene_of


def test_tower_pull_bottom_everything_falls():
    # FALL(b1): line 2 A = {b2, b3}; line 5 U = {} (b2 rests on b1 only, b3 on b2 in A);
    # line 6-7: U empty, all of A falls -> (b1, b2, b3).
    assert qual_stab("b1", pile_of(TOWER)) == ("b1", "b2", "b3")


def test_tower_pull_top_nothing_falls():
    # FALL(b3): A = {}, U = {}; line 18: U+ = {b2}; C_b2 = {b1}, x(b2) = 0.2 in (0, 0.4).
    assert qual_stab("b3", pile_of(TOWER)) == ("b3",)


def test_bridge_pulling_a_post_drops_plank_and_box():
    # FALL(l): A = {p, t}, U = {r}; pivots of A on r = [0.8, 1.0]; x(A) = 0.5 is not between
    # (line 10), so line 15 drops all of A. Line 18: r on the ground, x(r) = 0.9 in [0.8, 1.0].
    assert qual_stab("l", pile_of(BRIDGE)) == ("l", "p", "t")


def test_bridge_pulling_the_box_is_safe():
    # FALL(t): A = {}; U+ = {p}; C_p = {l, r}, pivots [0, 1.0], x(p) = 0.5 between.
    assert qual_stab("t", pile_of(BRIDGE)) == ("t",)


def test_bridge_pulling_the_plank_drops_the_box():
    # FALL(p): A = {t}, U = {} (t rests on p only): line 7 drops t.
    assert qual_stab("p", pile_of(BRIDGE)) == ("p", "t")


def test_counterweight_pulling_it_drops_the_beam_and_its_load():
    # FALL(w): A = {}; line 18: U+ = {c}; c's pivots on a = [0.2, 0.4], x(c) = 0.6 outside, and
    # what still lies on c (x, at [0.8, 1.0]) lies entirely beyond 0.4: no counterbalance ->
    # FALL(c): A_c = {x}, U_c = {} -> x falls. Same under both readings of line 22.
    for reading in (PAPER, LITERAL):
        assert qual_stab("w", pile_of(COUNTERWEIGHT), reading) == ("w", "c", "x")


def test_counterweight_pulling_the_far_box_depends_on_the_reading_of_line_22():
    # FALL(x): line 18: U+ = {c}, x(c) = 0.6 outside its pivots [0.2, 0.4].
    # PAPER ("counterbalance"): w still lies on c at [0.2, 0.4], not beyond 0.4 -> c stands.
    # LITERAL ("own"): c's own centre decides -> FALL(c) -> A_c = {w}, U_c = {} -> w falls.
    pile = pile_of(COUNTERWEIGHT)
    assert qual_stab("x", pile, PAPER) == ("x",)
    assert qual_stab("x", pile, LITERAL) == ("x", "c", "w")


def _check_scene(load):
    # s, p, q on the ground; y on s and p with its centre (0.35) beyond s's right edge (0.3);
    # v on p and q, centred over q; `load` (if any) on y.
    rows = [
        ("s", 0.0, 0.0, 0.3, 0.2, 3),
        ("p", 0.3, 0.0, 0.3, 0.2, 3),
        ("q", 0.6, 0.0, 0.3, 0.2, 3),
        ("y", 0.15, 0.2, 0.4, 0.1, 2),
        ("v", 0.55, 0.2, 0.35, 0.1, 2),
    ]
    if load is not None:
        rows.append(("z", load[0], 0.3, load[1] - load[0], 0.1, 1))
    return pile_of(scene_of(rows))


def test_check_drops_a_block_whose_centre_and_load_protrude_the_same_way():
    # FALL(p): A = {y, v, z}, U = {s, q}: pivots [0.15, 0.9] hold x(A) -> CHECK(y): LU = {s} with
    # projection [0, 0.3]; x(y) = 0.35 >= 0.3 and LO = {z} at [0.35, 0.5] lies entirely right
    # of 0.3 -> FALL(y): A_y = {z}, U_y = {} -> z falls. CHECK(v): centred over q -> stands.
    assert qual_stab("p", _check_scene((0.35, 0.5))) == ("p", "y", "z")


def test_check_keeps_a_block_whose_load_counterbalances():
    # As above, but z at [0.2, 0.5] reaches back over s: LO does not entirely protrude -> stands.
    assert qual_stab("p", _check_scene((0.2, 0.5))) == ("p",)


def test_check_with_nothing_on_top_uses_the_centre_alone():
    # LO empty protrudes vacuously (R5): y's centre 0.35 beyond s -> y falls.
    assert qual_stab("p", _check_scene(None)) == ("p", "y")


def test_a_centre_exactly_over_the_pivot_counts_as_not_between():
    # a and c on the ground; b on both, centred exactly over a's right edge (0.4). Pull c:
    # CHECK(b): LU = {a}, x(b) = 0.4 is not strictly inside (0, 0.4), LO empty -> b falls (R3, R5).
    pile = pile_of(
        scene_of(
            [("a", 0, 0, 0.4, 0.2, 2), ("c", 0.4, 0, 0.4, 0.2, 2), ("b", 0.2, 0.2, 0.4, 0.2, 2)]
        )
    )
    assert qual_stab("c", pile) == ("c", "b")


def test_a_block_not_in_the_pile_is_an_error():
    pile = pile_of(TOWER).without(["b2"])
    try:
        qual_stab("b2", pile)
    except ValueError as exc:
        assert "b2" in str(exc)
    else:
        raise AssertionError("expected a ValueError")


def test_trace_names_the_lines_that_decided(bundled):
    trace: list[str] = []
    qual_stab("b6", Pile.of(relations_of(bundled["c2"])), trace=trace)
    assert trace[0] == "FALL(b6)"
    assert trace[1] == "  2,5: A_b6 = {b7, b8, b10, b11, b13, b14, b15}, U_b6 = {b3, b5, b9, b12}"
    assert trace[2].startswith("  10: pl ") and trace[2].endswith(": A_b6 stands")


@settings(max_examples=examples(80), deadline=None)
@given(dropped_piles(2, 7))
def test_fall_lists_start_with_the_pulled_block_and_never_repeat(scene):
    pile = pile_of(scene)
    for b in scene.names:
        for reading in (PAPER, LITERAL):
            fall = qual_stab(b, pile, reading)
            assert fall[0] == b and len(set(fall)) == len(fall)  # FALL at most once per block
            assert set(fall) <= pile.present
