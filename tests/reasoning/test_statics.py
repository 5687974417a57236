"""The `lp` analyzer: rigid-block statics, the maximal stable subset, margins and their cases."""

from __future__ import annotations

import itertools
from dataclasses import replace

import pytest
from hypothesis import given, settings

from disasm.model.relations import Pile, relations_of
from disasm.model.scene import Block, Scene
from disasm.planning import pile_dec
from disasm.reasoning import ANALYZERS
from disasm.reasoning.statics import MaxSetLP, interfaces, max_stable_falls

from ..conftest import BRIDGE, COUNTERWEIGHT, TOWER, dropped_piles, examples, pile_of, scene_of

LP_ROBUST, LP_NOMINAL = ANALYZERS["lp-maxset"], ANALYZERS["lp-maxset-nominal"]


def unchecked(rows, px_per_m=1000.0) -> Scene:
    """A scene built without validation, for piles the file format rightly refuses."""
    blocks = tuple(Block(n, x, z, w, h, m, "#c8a064") for n, x, z, w, h, m in rows)
    return Scene(name="t", blocks=blocks, px_per_m=px_per_m)


@pytest.mark.parametrize("lp", [LP_ROBUST, LP_NOMINAL], ids=["lp-maxset", "lp-maxset-nominal"])
@pytest.mark.parametrize(
    ("scene", "block", "falls"),
    [
        (TOWER, "b1", {"b2", "b3"}),  # nothing else holds them up
        (TOWER, "b3", set()),
        (BRIDGE, "l", {"p", "t"}),  # the plank's centre 0.5 is far outside r = [0.8, 1.0]
        (BRIDGE, "t", set()),
        (BRIDGE, "p", {"t"}),
        (COUNTERWEIGHT, "w", {"c", "x"}),  # beam centre 0.6 beyond a's edge 0.4, x with it
        # beam and w together: (1 * 0.6 + 8 * 0.3) / 9 = 0.33, inside [0.2, 0.4]
        (COUNTERWEIGHT, "x", set()),
    ],
)
def test_hand_worked_piles(lp, scene, block, falls):
    assert lp.falls(pile_of(scene), block) == falls


def test_an_overhang_with_nothing_to_hold_it_falls_by_itself():
    # b's centre 0.45 lies beyond its only support's edge 0.4; the far block d is unrelated
    scene = unchecked(
        [("a", 0, 0, 0.4, 0.2, 2), ("b", 0.25, 0.2, 0.4, 0.1, 1), ("d", 2, 0, 0.2, 0.2, 1)]
    )
    rel = relations_of(scene)
    assert max_stable_falls(rel, frozenset(rel.names), mu=0.5)[0] == {"b"}


def test_a_knife_edge_stands_exactly_but_not_with_a_margin():
    # b's centre 0.4 is exactly over a's right edge: balanced on paper only
    scene = scene_of(
        [("a", 0, 0, 0.4, 0.2, 2), ("b", 0.2, 0.2, 0.4, 0.1, 1), ("d", 1.0, 0, 0.2, 0.2, 1)]
    )
    pile = pile_of(scene)
    assert LP_NOMINAL.falls(pile, "d") == set()
    assert LP_ROBUST.falls(pile, "d") == {"b"}
    assert LP_ROBUST.analyze(pile, "d").marginal
    assert not LP_ROBUST.analyze(pile, "a").marginal  # b falls under every reading


def test_friction_frame_holds_c2_b6_only_on_paper(bundled):
    # Pull b10 off C2: b6 overhangs b2 and b7 no longer weighs enough on its inner end. With the
    # scene's mu = 0.5, friction through b7 (which bridges b5 and b6) can still hold b6; without
    # friction, or relying on half of it, b6 falls, as it does in the simulation and the paper.
    rel = relations_of(bundled["c2"])
    pile = Pile.of(rel)
    assert LP_NOMINAL.falls(pile, "b10") == set()
    assert LP_NOMINAL.falls(Pile.of(replace(rel, friction=0.0)), "b10") == {"b6"}
    result = LP_ROBUST.analyze(pile, "b10")
    assert result.falls == {"b6"} and result.marginal


def test_side_contacts_are_frictionless_by_default_no_squeeze():
    # w is wedged between two columns and touches nothing below: only side friction holds it
    scene = unchecked(
        [("l", 0, 0, 0.2, 0.4, 3), ("w", 0.2, 0.2, 0.1, 0.2, 1), ("r", 0.3, 0, 0.2, 0.4, 3)]
    )
    rel = relations_of(scene)
    assert {(f.a, f.b) for f in interfaces(rel, frozenset(rel.names), 0.5)} >= {
        ("l", "w"),
        ("w", "r"),
    }
    everything = frozenset(rel.names)
    assert max_stable_falls(rel, everything, mu=0.5)[0] == {"w"}
    assert max_stable_falls(rel, everything, mu=0.5, side_mu=0.5)[0] == set()


def test_verdicts_do_not_depend_on_the_force_cap(bundled):
    for scene in bundled.values():
        pile = pile_of(scene)
        capped = MaxSetLP(big_m=1000.0)
        for b in scene.names:
            assert LP_ROBUST.falls(pile, b) == capped.falls(pile, b), (scene.name, b)


def test_residuals_are_checked_and_tiny(bundled):
    pile = pile_of(bundled["c3"])
    for b in bundled["c3"].names:
        assert LP_ROBUST.analyze(pile, b).residual < 1e-9


def stable(rel, blocks: frozenset[str], mu: float) -> bool:
    return not max_stable_falls(rel, blocks, mu)[0]


@settings(max_examples=examples(25), deadline=None)
@given(dropped_piles(max_blocks=6))
def test_falls_are_exactly_the_complement_of_the_largest_stable_subset(scene):
    # brute force over every subset: the survivors stand, and no larger set that contains
    # them does (stable sets are closed under union, so "largest" is unique)
    rel = relations_of(scene)
    pile = Pile.of(rel)
    for b in scene.names:
        alive = pile.present - {b}
        falls = max_stable_falls(rel, alive, rel.friction)[0]
        survivors = alive - falls
        assert stable(rel, survivors, rel.friction)
        for k in range(1, len(falls) + 1):
            for extra in itertools.combinations(sorted(falls), k):
                assert not stable(rel, survivors | set(extra), rel.friction), (b, extra)


@settings(max_examples=examples(25), deadline=None)
@given(dropped_piles(max_blocks=7))
def test_the_margin_only_adds_falls(scene):
    pile = pile_of(scene)
    for b in scene.names:
        assert LP_ROBUST.falls(pile, b) >= LP_NOMINAL.falls(pile, b)


def test_pd_with_lp_gives_a_sequence_safe_at_every_step(bundled):
    pile = pile_of(bundled["c2"])
    plan = pile_dec("b2", pile, LP_ROBUST)
    assert plan.falls == ("b5", "b6", "b7")
    assert plan.sequence is not None and plan.sequence[-1] == "b2"
    for k, block in enumerate(plan.sequence):
        assert not LP_ROBUST.falls(pile.without(plan.sequence[:k]), block)


def test_a_pile_whose_milp_highs_presolve_calls_infeasible():
    # found by the PD property test: with presolve, HiGHS reported this MILP infeasible
    # although z = 0 always is feasible. b2 (0-0.35) rests on the narrow b1 (0-0.1) with b3,
    # b4 and b5 stacked on its right end: only b1 stands
    scene = unchecked(
        [
            ("b1", 0, 0, 0.1, 0.1, 0.5),
            ("b2", 0, 0.1, 0.35, 0.15, 0.5),
            ("b3", 0.3, 0.25, 0.15, 0.1, 0.5),
            ("b4", 0.2, 0.35, 0.5, 0.1, 0.5),
            ("b5", 0.4, 0.45, 0.1, 0.1, 0.5),
            ("b6", 0, 0.25, 0.1, 0.1, 0.5),
        ]
    )
    rel = relations_of(scene)
    falls = max_stable_falls(rel, frozenset(rel.names), rel.friction)[0]
    assert falls == {"b2", "b3", "b4", "b5", "b6"}  # b2's centre 0.175 is far beyond b1
