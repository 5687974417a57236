"""`qs+`: QS plus rules P1-P4, each on the case that motivates it (reasoning/qs_plus.py)."""

from __future__ import annotations

from hypothesis import given, settings

from disasm.model.relations import Pile, relations_of
from disasm.planning import pile_dec
from disasm.reasoning import ANALYZERS
from disasm.reasoning.qs_plus import exclusive_load, stands

from ..conftest import BRIDGE, COUNTERWEIGHT, dropped_piles, pile_of, scene_of

QS, QS_PLUS = ANALYZERS["qs"], ANALYZERS["qs+"]


def test_p1_p3_c2_b10_takes_the_counterweight_off_b6(bundled):
    # b10 weighs on b7's right end, which holds the cantilever b6 down on b2 two levels below.
    # QS never looks at b6; qs+ examines it (P1) and b7 alone cannot hold it (P3): at most
    # 1.5 kg * (0.525 - 0.30) / (0.55 - 0.30) = 1.35 kg at 0.55, a moment of 0.23 about b2's
    # edge 0.72, against b6's own 4.5 kg * 0.08 = 0.36.
    pile = pile_of(bundled["c2"])
    assert QS.falls(pile, "b10") == set()
    assert QS_PLUS.falls(pile, "b10") == {"b6"}
    # while b10 is there, b7 (5.5 kg with it, centre 0.674) holds b6 easily: pulling b13 from
    # above makes qs+ examine b6 and find it standing
    assert not QS.falls(pile, "b13") and not QS_PLUS.falls(pile, "b13")


def test_p2_c3_b14_leaves_b13_overhanging_with_b15_on_its_end(bundled):
    # CHECK(b13) on b11 [0.40, 0.75]: b13's own centre 0.725 is inside, so QS lets it stand;
    # with b15 (its exclusive load) the pair's centre is (5 * 0.725 + 3 * 0.85) / 8 = 0.772.
    pile = pile_of(bundled["c3"])
    assert QS.falls(pile, "b14") == set()
    assert exclusive_load(pile.relations, "b13", pile.present - {"b14"}) == {"b15"}
    assert QS_PLUS.falls(pile, "b14") == {"b13", "b15"}


def test_p4_c3_b6_the_stair_over_b4_is_not_rigid(bundled):
    # QS: A_b6 as a whole has its centre between b4 and b9, so it stands. qs+: b10, with the
    # stair b12, b14, b11, b13, b15 resting on it alone, overhangs the post b4 far to the right.
    pile = pile_of(bundled["c3"])
    assert QS.falls(pile, "b6") == set()
    assert QS_PLUS.falls(pile, "b6") >= {"b10", "b11", "b12", "b13", "b14", "b15"}


def test_p3_counts_what_rests_on_the_whole_group(bundled):
    # C3/b3: the plank b5 with b6, b8 and b9 on it overhangs b2, but b10 (on b6 and the post
    # b4) presses b6 down: the paper's balanced sub-pile, and nothing falls in simulation
    pile = pile_of(bundled["c3"])
    assert QS_PLUS.falls(pile, "b3") == set()
    assert stands("b5", pile.without(["b3"]))


def test_exclusive_loads_of_hand_worked_piles():
    cw = pile_of(COUNTERWEIGHT)
    assert exclusive_load(cw.relations, "c", cw.present) == {"w", "x"}
    assert exclusive_load(cw.relations, "a", cw.present) == {"c", "w", "x"}
    bridge = pile_of(BRIDGE)
    assert exclusive_load(bridge.relations, "l", bridge.present) == set()  # p also rests on r


@settings(max_examples=40, deadline=None)
@given(dropped_piles(max_blocks=7))
def test_qs_plus_only_adds_to_qs(scene):
    pile = Pile.of(relations_of(scene))
    for b in scene.names:
        assert QS_PLUS.falls(pile, b) >= QS.falls(pile, b)


def test_pd_with_qs_plus_finds_the_papers_c2_b2_sequence(bundled):
    plan = pile_dec("b2", pile_of(bundled["c2"]), QS_PLUS)
    assert plan.sequence == ("b6", "b7", "b5", "b2")


def test_p5_a_side_neighbour_braces_an_overhanging_brick():
    # m rests on a and p; with p gone its centre 0.45 is beyond a's edge 0.4. Its neighbour n
    # touches its right face and keeps it from tipping; without n it tips.
    rows = [
        ("a", 0.0, 0.0, 0.4, 0.1, 2), ("p", 0.4, 0.0, 0.2, 0.1, 2), ("c", 0.6, 0.0, 0.4, 0.1, 2),
        ("m", 0.3, 0.1, 0.3, 0.1, 1), ("n", 0.6, 0.1, 0.4, 0.1, 1),
    ]  # fmt: skip
    braced = pile_of(scene_of(rows))
    assert stands("m", braced.without(["p"]))
    alone = pile_of(scene_of(rows[:4]))
    assert not stands("m", alone.without(["p"]))
