"""Unload orders: a search over what remains, not a greedy pick (issue 15)."""

from __future__ import annotations

import pytest
from hypothesis import HealthCheck, given, settings

from disasm.planning.unload import highest_first, unload_order
from disasm.reasoning import ANALYZERS

from ..conftest import SEESAW, TOWER, dropped_piles, pile_of

pytestmark = pytest.mark.core
QS, LP, LP_NOMINAL = ANALYZERS["qs"], ANALYZERS["lp"], ANALYZERS["lp-nominal"]


def each_pull_is_safe(pile, order, analyzer) -> bool:
    return all(not analyzer.falls(pile.without(order[:k]), b) for k, b in enumerate(order))


def greedy(pile, analyzer):
    """Pull the highest block called safe, until none is."""
    order = []
    while True:
        now = pile.without(order)
        safe = [b for b in highest_first(now, now.present) if not analyzer.falls(now, b)]
        if not safe:
            return order
        order.append(safe[0])


def test_a_tower_comes_down_from_the_top():
    plan = unload_order(pile_of(TOWER), LP)
    assert plan.complete and plan.order == ("b3", "b2", "b1") and plan.left == ()


@pytest.mark.parametrize("name", ["c1", "c3"])
def test_c1_and_c3_unload_cleanly(bundled, name):
    pile = pile_of(bundled[name])
    for analyzer in (QS, LP):
        plan = unload_order(pile, analyzer)
        assert plan.complete and sorted(plan.order) == sorted(pile.present)
        assert each_pull_is_safe(pile, plan.order, analyzer)


@pytest.mark.slow  # the search must exhaust every safe start: about 4600 lp calls
def test_c2_cannot_be_emptied_safely_by_lp_and_the_blocking_step_is_named(bundled):
    pile = pile_of(bundled["c2"])
    assert len(pile.present) - len(greedy(pile, LP)) == 6  # the greedy pick: 6 left
    plan = unload_order(pile, LP)
    assert not plan.complete and not plan.exhausted
    assert len(plan.order) > len(greedy(pile, LP))  # the search gets further than greed
    assert each_pull_is_safe(pile, plan.order, LP)
    rest = pile.without(plan.order)
    assert set(plan.left) == rest.present and set(plan.blocked_by) == rest.present
    for b, falls in plan.blocked_by.items():  # every block left would drop something
        assert falls and set(falls) == LP.falls(rest, b)


def test_lp_nominal_empties_c2_through_the_papers_b10_step(bundled):
    pile = pile_of(bundled["c2"])
    plan = unload_order(pile, LP_NOMINAL)
    assert plan.complete and each_pull_is_safe(pile, plan.order, LP_NOMINAL)
    at = plan.order.index("b10")  # pulled while b6 and b7 are there: in MuJoCo they fall
    assert {"b6", "b7"} <= pile.without(plan.order[:at]).present


def test_a_seesaw_holding_two_weights_has_no_safe_first_pull():
    pile = pile_of(SEESAW)
    plan = unload_order(pile, LP)
    assert plan.order == () and set(plan.left) == pile.present
    assert plan.blocked_by["left"] == ("plank", "right")


def test_a_call_budget_stops_the_search_and_says_so(bundled):
    plan = unload_order(pile_of(bundled["c2"]), LP, max_calls=50)
    assert plan.exhausted and not plan.complete and plan.analyzer_calls <= 50


@settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(dropped_piles(max_blocks=6))
def test_an_order_is_found_whenever_one_exists(scene):
    """Against brute force over every ordering: complete exactly when some order is safe."""
    from itertools import permutations

    pile = pile_of(scene)
    plan = unload_order(pile, QS)
    exists = any(each_pull_is_safe(pile, p, QS) for p in permutations(sorted(pile.present)))
    assert plan.complete == exists
    if plan.complete:
        assert each_pull_is_safe(pile, plan.order, QS)


@settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(dropped_piles(max_blocks=6))
def test_separate_piles_do_not_feel_each_others_pulls(scene):
    """What the search's split by parts relies on: once a safe pull has been made (so what
    remains stands), a verdict reads the block's own part only."""
    from disasm.planning.unload import components

    pile = pile_of(scene)
    for analyzer in (QS, LP):
        first = next((b for b in pile.ordered(pile.present) if not analyzer.falls(pile, b)), None)
        if first is None:
            continue
        state = pile.without([first])
        for part in components(pile, state.present):
            alone = pile.without(pile.present - part)
            for b in part:
                assert analyzer.falls(state, b) == analyzer.falls(alone, b), (b, part)


def test_the_blind_baseline_calls_everything_safe_and_unloads_top_down(bundled):
    from disasm.planning import pile_dec

    blind = ANALYZERS["none"]
    pile = pile_of(bundled["c2"])
    assert pile_dec("b2", pile, blind).sequence == ("b2",)
    order = unload_order(pile, blind).order
    assert order == tuple(highest_first(pile, pile.present))  # never a step back
