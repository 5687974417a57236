"""PD (Alg. 4): hand-worked sequences, and properties checked on random piles."""

from __future__ import annotations

import itertools

from hypothesis import HealthCheck, example, given, settings

from disasm.model.scene import Block, Scene
from disasm.planning import paper_worst_case_calls, pile_dec, worst_case_calls
from disasm.reasoning import ANALYZERS, QS, Elsewhere

from ..conftest import BRIDGE, TOWER, dropped_piles, examples, pile_of, scene_of

QS_PAPER = QS()


def test_tower_pull_bottom_takes_the_tower_apart_from_the_top():
    # line 1: fall = {b2, b3}. i = 1: (b2) drops b3 -> failed; (b3) is safe but b1 still drops b2.
    # i = 2: (b2, b3) has a failed prefix; (b3, b2): b2 comes off cleanly, then b1 -> (b3, b2, b1).
    # QS calls: 1 (line 1) + 1 (b2) + 2 (b3) + 2 ((b3, b2)) = 6.
    plan = pile_dec("b1", pile_of(TOWER), QS_PAPER)
    assert plan.falls == ("b2", "b3")
    assert plan.sequence == ("b3", "b2", "b1")
    assert plan.failed == (("b2",), ("b2", "b3"))
    assert plan.analyzer_calls == 6


def test_bridge_pull_a_post_box_first_then_plank():
    # fall(l) = {p, t}. (p) drops t -> failed. (t) is safe, but then l still drops p (x(p) = 0.5
    # is not between p's pivots on r). (p, t) inherits the failed prefix; (t, p) works.
    plan = pile_dec("l", pile_of(BRIDGE), QS_PAPER)
    assert plan.sequence == ("t", "p", "l")
    assert plan.failed == (("p",), ("p", "t"))
    assert plan.analyzer_calls == 6


def test_a_safe_block_is_pulled_at_once():
    plan = pile_dec("t", pile_of(BRIDGE), QS_PAPER)
    assert plan.safe and plan.sequence == ("t",) and plan.failed == () and plan.analyzer_calls == 1


def test_no_solution_when_two_loads_balance_a_beam():
    # Post a carries plank p, whose own centre (0.6) lies beyond a's right edge (0.55); heavy l
    # on its left end holds it, r on its right end adds to the overhang. fall(a) = {p, l, r}.
    # (p) drops l, r; (l) leaves p with only r beyond the edge: p falls; (r) is safe but a still
    # drops everything. (r, l) drops p; (r, p) drops l. Every longer sequence has a failed
    # prefix, so PD returns no sequence. QS calls: 1 + 1 + 1 + 2 + 1 + 1 = 7.
    pile = pile_of(
        scene_of(
            [
                ("a", 0.45, 0.0, 0.1, 0.2, 2),
                ("p", 0.15, 0.2, 0.9, 0.1, 1),
                ("l", 0.15, 0.3, 0.2, 0.2, 6),
                ("r", 0.85, 0.3, 0.2, 0.2, 1),
            ]
        )
    )
    plan = pile_dec("a", pile, QS_PAPER)
    assert plan.sequence is None
    assert plan.falls == ("p", "l", "r")
    assert plan.failed[:5] == (("p",), ("l",), ("p", "l"), ("p", "r"), ("l", "p"))
    assert plan.analyzer_calls == 7


def test_all_solutions_lists_every_shortest_sequence():
    # Two boxes on one plank across two posts: take both boxes (either order), then the plank.
    scene = scene_of(
        [
            ("l", 0.0, 0.0, 0.2, 0.4, 3),
            ("r", 0.8, 0.0, 0.2, 0.4, 3),
            ("p", 0.0, 0.4, 1.0, 0.1, 2),
            ("t", 0.3, 0.5, 0.2, 0.2, 2),
            ("u", 0.5, 0.5, 0.2, 0.2, 2),
        ]
    )
    plan = pile_dec("l", pile_of(scene), QS_PAPER, all_solutions=True)
    assert plan.sequence == ("t", "u", "p", "l")
    assert plan.solutions == (("t", "u", "p", "l"), ("u", "t", "p", "l"))


def test_worst_case_bounds():
    # The paper: 1 + 2 sum_{i=1}^{|fall|-1} |fall|!/(|fall|-i)!; for |fall| = 3: 1 + 2 (3 + 6).
    assert paper_worst_case_calls(3) == 19
    assert worst_case_calls(3) == 19 + 2 * 6


def _safe_step_by_step(pile, sequence, analyzer) -> bool:
    return all(
        not analyzer.falls(pile.without(sequence[:i]), sequence[i]) for i in range(len(sequence))
    )


def _shortest_over_all_blocks(pile, target, analyzer):
    others = pile.ordered(pile.present - {target})
    for length in range(len(others) + 1):
        for s in itertools.permutations(others, length):
            if _safe_step_by_step(pile, (*s, target), analyzer):
                return (*s, target)
    return None


def _shortest_from(pile, target, analyzer, blocks):
    others = pile.ordered(set(blocks) - {target})
    for length in range(len(others) + 1):
        for s in itertools.permutations(others, length):
            if _safe_step_by_step(pile, (*s, target), analyzer):
                return (*s, target)
    return None


# Prop. 1 is the paper's, proved for QS (both readings of line 22); the other analyzers are
# not monotonic in the same way (see the lp counterexample below)
PROP_1_HOLDS = ("qs", "qs-literal")


def _warm_start_unknown() -> Scene:
    """A pile on which lp-nominal's LP, warm from the intact basis, once ended in HiGHS's
    status "Unknown" during PD for b1 (found by this test; reasoning/highs.run now re-solves)."""
    blocks = [("b1", 0.1, 0.0, 0.45, 0.15, 1.5), ("b2", 0.0, 0.15, 0.45, 0.15, 3.5),
              ("b3", 0.45, 0.15, 0.4, 0.1, 2.0), ("b4", 0.2, 0.3, 0.2, 0.25, 2.0),
              ("b5", 0.2, 0.55, 0.3, 0.1, 2.5)]  # fmt: skip
    return Scene(name="random", blocks=tuple(Block(*b, "#c8a064") for b in blocks), depth=0.3,
                 px_per_m=1000.0, tolerance_px=3, friction=0.5)  # fmt: skip


@settings(max_examples=examples(60), deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(dropped_piles(2, 6))
@example(_warm_start_unknown())
def test_pd_sequences_are_safe_step_by_step_and_shortest(scene):
    pile = pile_of(scene)
    for name, analyzer in ANALYZERS.items():
        if isinstance(analyzer, Elsewhere):  # `sim` runs MuJoCo: tests/sim/test_lookahead.py
            continue
        for target in scene.names:
            plan = pile_dec(target, pile, analyzer)
            # PD searches fall(b, B) (Alg. 4 line 7) completely: its answer is the shortest
            # sequence drawn from there, or none when there is none
            within = _shortest_from(pile, target, analyzer, plan.falls)
            assert (plan.sequence is None) == (within is None)
            if name in PROP_1_HOLDS:  # Prop. 1: nothing outside fall(b, B) helps
                best = _shortest_over_all_blocks(pile, target, analyzer)
                assert (best is None) == (plan.sequence is None)
                assert best is None or len(best) == len(plan.sequence)
            if plan.sequence is not None:
                assert plan.sequence[-1] == target
                assert _safe_step_by_step(pile, plan.sequence, analyzer)
                assert len(plan.sequence) == len(within)
                assert set(plan.sequence[:-1]) <= set(plan.falls)
            assert plan.analyzer_calls <= worst_case_calls(len(plan.falls))


def test_prop_1_does_not_hold_for_lp():
    """Exact statics is not monotonic: a block outside fall(b, B) can be the key. Pulling b1
    drops only b4 by lp, but once b4 is gone, pulling b1 tips b3 off b2 instead; taking b3 off
    first (safe once b4 is gone) clears the way. Found by the property test above."""
    rows = [("b1", 0.0, 0.0, 0.2, 0.15, 0.5), ("b2", 0.4, 0.0, 0.15, 0.1, 0.5),
            ("b3", 0.2, 0.1, 0.4, 0.1, 0.5), ("b4", 0.55, 0.2, 0.1, 0.1, 0.5)]  # fmt: skip
    scene = scene_of(rows)
    pile, lp = pile_of(scene), ANALYZERS["lp"]
    plan = pile_dec("b1", pile, lp)
    assert plan.falls == ("b4",) and plan.sequence is None
    assert _shortest_over_all_blocks(pile, "b1", lp) == ("b4", "b3", "b1")
    assert pile_dec("b1", pile, ANALYZERS["qs"]).sequence is not None


@settings(max_examples=examples(30), deadline=None)
@given(dropped_piles(2, 6))
def test_pd_is_deterministic(scene):
    pile = pile_of(scene)
    for target in scene.names:
        assert pile_dec(target, pile, QS_PAPER) == pile_dec(target, pile, QS_PAPER)


def test_a_call_budget_stops_pd_and_says_so(bundled):
    pile = pile_of(bundled["c2"])
    full = pile_dec("b2", pile, ANALYZERS["qs"])
    assert full.analyzer_calls == 13 and not full.exhausted
    cut = pile_dec("b2", pile, ANALYZERS["qs"], max_calls=5)
    assert cut.exhausted and cut.sequence is None and cut.analyzer_calls == 5
    assert cut.failed == full.failed[: len(cut.failed)]
    assert pile_dec("b2", pile, ANALYZERS["qs"], max_calls=13) == full


def test_a_sequence_budget_bounds_the_enumeration_and_failed_lists_can_be_left_out(bundled):
    pile = pile_of(bundled["c2"])
    full = pile_dec("b2", pile, ANALYZERS["qs"])
    cut = pile_dec("b2", pile, ANALYZERS["qs"], max_sequences=3)
    assert cut.exhausted and cut.sequence is None and len(cut.failed) <= 3
    lean = pile_dec("b2", pile, ANALYZERS["qs"], keep_failed=False)
    assert lean.failed == () and lean.sequence == full.sequence
    assert lean.analyzer_calls == full.analyzer_calls
