"""One test per fact of the paper (../shared/paper/FACTS.md) that the rebuilt C1-C3 meet.

The fact ids (C2-1, ...) are those of docs/paper-facts.md, which also lists the facts that are
not met and why. Facts about what collapses in simulation are checked in the simulation tests.
"""

from __future__ import annotations

import itertools

import pytest

from disasm.model.relations import Pile, above_star, mass_centre, on, pivots, relations_of, under
from disasm.planning import pile_dec
from disasm.reasoning import QS
from disasm.reasoning.qs import qual_stab

QS_PAPER = QS()


@pytest.fixture(scope="module")
def piles(bundled):
    return {name: Pile.of(relations_of(scene)) for name, scene in bundled.items()}


def safe_blocks(pile):
    return {b for b in pile.present if not QS_PAPER.falls(pile, b)}


def names(*numbers):
    return {f"b{n}" for n in numbers}


# ----------------------------------------------------------------------------- C2, running example


def test_c2_1_a_b6(piles):
    pile = piles["c2"]
    assert above_star(pile.relations, "b6", pile.present) == names(7, 8, 10, 11, 13, 14, 15)


def test_c2_2_u_b6(piles):
    pile = piles["c2"]
    a_b6 = above_star(pile.relations, "b6", pile.present)
    u_b6 = {u for a in a_b6 for u in under(pile.relations, a, pile.present)} - a_b6 - {"b6"}
    assert u_b6 == names(3, 5, 9, 12)


def test_c2_3_mass_centre_of_a_b6_between_its_pivots(piles):
    rel = piles["c2"].relations
    a_b6 = above_star(rel, "b6", piles["c2"].present)
    left, right = pivots(rel, a_b6, names(3, 5, 9, 12))
    assert left < mass_centre(rel, a_b6) < right


def test_c2_4_blocks_lying_on_b6(piles):
    pile = piles["c2"]
    assert set(on(pile.relations, "b6", pile.present)) == names(7, 8)


def test_c2_5_lo_lu_after_b6_is_pulled(piles):
    rel, alive = piles["c2"].relations, piles["c2"].present - {"b6"}
    assert on(rel, "b7", alive) == ["b10"] and under(rel, "b7", alive) == ["b5"]
    assert set(on(rel, "b8", alive)) == names(10, 11) and under(rel, "b8", alive) == ["b3"]


def test_c2_6_exactly_one_block_under_b6(piles):
    assert under(piles["c2"].relations, "b6", piles["c2"].present) == ["b2"]


def test_c2_7_qs_safe_blocks(piles):
    assert safe_blocks(piles["c2"]) >= names(1, 3, 5, 6, 8, 12, 13, 14, 15)


def test_c2_8_qs_calls_b10_safe(piles):
    # The paper's QS mistake: b10 looks safe (QS checks b7 and stops; b6 is never looked at).
    assert QS_PAPER.falls(piles["c2"], "b10") == frozenset()


def test_c2_9_qs_unsafe_blocks_are_the_rest(piles):
    assert safe_blocks(piles["c2"]) == names(1, 3, 5, 6, 8, 10, 12, 13, 14, 15)


@pytest.mark.parametrize("block", ["b4", "b9"])
def test_c2_10_qs_drops_the_whole_group_above_b4_and_b9(piles, block):
    trace: list[str] = []
    fall = qual_stab(block, piles["c2"], trace=trace)
    assert trace[2].startswith("  10,15:")  # A_b's mass centre outside its pivots: all of A_b falls
    a_b = above_star(piles["c2"].relations, block, piles["c2"].present)
    assert set(fall) == a_b | {block}


def test_c2_11_pd_for_b2(piles):
    plan = pile_dec("b2", piles["c2"], QS_PAPER)
    assert plan.sequence == ("b6", "b7", "b5", "b2")
    assert set(plan.falls) == names(5, 6, 7)


PAPER_FAILED_C2 = {
    ("b7",),
    ("b5", "b6"),
    ("b5", "b7"),
    ("b6", "b5"),
    ("b7", "b5"),
    ("b7", "b6"),
} | {s for s in itertools.permutations(["b5", "b6", "b7"]) if s != ("b6", "b7", "b5")}


def test_c2_12_pd_failed_list_for_b2(piles):
    # Table 1 lists every failed sequence of length <= 3; PD stops at the answer, so the paper's
    # list is what PD finds once the last length is finished (all_solutions).
    plan = pile_dec("b2", piles["c2"], QS_PAPER, all_solutions=True)
    assert set(plan.failed) == PAPER_FAILED_C2
    assert plan.solutions == (("b6", "b7", "b5", "b2"),)


def test_c2_12b_pd_failed_list_in_enumeration_order(piles):
    # Stopping at the answer, PD has failed exactly the paper's sequences met before it.
    plan = pile_dec("b2", piles["c2"], QS_PAPER)
    assert set(plan.failed) <= PAPER_FAILED_C2
    assert plan.failed[-1] == ("b6", "b5", "b7")


def test_c2_13_sequences_that_do_not_fail(piles):
    failed = set(pile_dec("b2", piles["c2"], QS_PAPER, all_solutions=True).failed)
    assert not failed & {("b5",), ("b6",), ("b6", "b7")}


# ----------------------------------------------------------------------------- C3


def test_c3_1_qs_safe_blocks(piles):
    assert safe_blocks(piles["c3"]) >= names(1, 2, 3, 4, 7, 15)


def test_c3_2_qs_calls_b6_safe_because_the_group_is_balanced(piles):
    pile = piles["c3"]
    a_b6 = above_star(pile.relations, "b6", pile.present)
    assert names(10, 12, 14) <= a_b6
    assert QS_PAPER.falls(pile, "b6") == frozenset()


def test_c3_3_qs_calls_b14_safe_looking_only_at_b13s_own_centre(piles):
    pile = piles["c3"]
    trace: list[str] = []
    assert qual_stab("b14", pile, trace=trace) == ("b14",)
    assert any(line.strip().startswith("CHECK(b13): stands") for line in trace)
    rel, alive = pile.relations, pile.present - {"b14"}
    left, right = rel.extent[under(rel, "b13", alive)[0]]
    assert left < rel.centre["b13"] < right  # b13's own centre is over its support ...
    assert on(rel, "b13", alive) == ["b15"] and rel.extent["b15"][0] >= right  # ... b15 is not


def test_c3_4_qs_unsafe_blocks_are_the_rest(piles):
    assert safe_blocks(piles["c3"]) == names(1, 2, 3, 4, 6, 7, 14, 15)


def test_c3_5_pd_for_b11_has_two_answers_depending_on_order(piles):
    plan = pile_dec("b11", piles["c3"], QS_PAPER, all_solutions=True)
    assert set(plan.falls) == names(13, 14, 15)
    assert plan.sequence == ("b14", "b15", "b13", "b11")  # scene order meets this one first
    assert plan.solutions == (("b14", "b15", "b13", "b11"), ("b15", "b14", "b13", "b11"))


def test_c3_6_pd_failed_list_for_b11(piles):
    failed = set(pile_dec("b11", piles["c3"], QS_PAPER, all_solutions=True).failed)
    paper = {("b13",), ("b13", "b14"), ("b13", "b15"), ("b14", "b13"), ("b15", "b13")}
    paper |= {
        ("b13", "b14", "b15"),
        ("b14", "b13", "b15"),
        ("b15", "b13", "b14"),
        ("b13", "b15", "b14"),
    }
    assert failed == paper


def test_c3_7_b2_cannot_be_freed_from_the_sub_pile_b2_b5_b6_b8(piles):
    sub = Pile(piles["c3"].relations, frozenset(names(2, 5, 6, 8)))
    plan = pile_dec("b2", sub, QS_PAPER)
    assert plan.sequence is None and set(plan.falls) == names(5, 6, 8)


# ----------------------------------------------------------------------------- C1


def test_c1_1_qs_safe_blocks(piles):
    assert safe_blocks(piles["c1"]) == names(2, 3, 5, 6, 13, 15)


@pytest.mark.parametrize("block", ["b4", "b8"])
def test_c1_2_qs_drops_the_whole_group_above_b4_and_b8(piles, block):
    trace: list[str] = []
    qual_stab(block, piles["c1"], trace=trace)
    assert trace[2].startswith("  10,15:")


def test_c1_3_b11_and_b14_are_in_the_group_above_b4(piles):
    assert names(11, 14) <= QS_PAPER.falls(piles["c1"], "b4")


@pytest.mark.parametrize("block", ["b7", "b11"])
def test_c1_4_qs_predicts_some_falls_for_b7_and_b11(piles, block):
    assert QS_PAPER.falls(piles["c1"], block)


# ----------------------------------------------------------------------------- the literal reading


def test_literal_line_22_contradicts_the_c2_facts(piles):
    """Why the default reading of line 22 is not the literal one (docs/algorithms.md, R6).

    (b7) fails while (b6, b7) does not, so pulling b7 must drop b6, and only FALL line 22 can do
    that (b6 is in U_b7+): b6's mass centre lies beyond its pivot on b2. Read literally, that
    alone makes b6 fall wherever line 22 looks at it, e.g. when b5 or b8 is pulled (b6 is under
    b7 in A_b5, and directly under b8), yet the paper reports both as safe.
    """
    from disasm.reasoning import ANALYZERS

    literal, pile = ANALYZERS["qs-literal"], piles["c2"]
    assert "b6" in literal.falls(pile, "b7")
    assert "b6" in literal.falls(pile, "b5") and "b6" in literal.falls(pile, "b8")
    assert QS_PAPER.falls(pile, "b5") == QS_PAPER.falls(pile, "b8") == frozenset()
