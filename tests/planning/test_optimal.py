"""The `optimal` planner: the same answers as PD, from a search over sets of removed blocks."""

from __future__ import annotations

from hypothesis import HealthCheck, given, settings

from disasm.planning import pile_dec
from disasm.planning.optimal import optimal
from disasm.reasoning import ANALYZERS

from ..conftest import dropped_piles, pile_of

QS, LP = ANALYZERS["qs"], ANALYZERS["lp"]


def safe_step_by_step(pile, sequence, analyzer) -> bool:
    return all(
        not analyzer.falls(pile.without(sequence[:k]), block) for k, block in enumerate(sequence)
    )


def test_the_papers_cases_come_out_as_pd_gives_them(bundled):
    c2, c3 = pile_of(bundled["c2"]), pile_of(bundled["c3"])
    assert optimal("b2", c2, QS).sequence == ("b6", "b7", "b5", "b2")
    # both C3/b11 orders, as the paper lists them, and PD's first one first
    plan = optimal("b11", c3, QS, all_solutions=True)
    assert plan.sequence == ("b14", "b15", "b13", "b11")
    assert set(plan.solutions) == {("b14", "b15", "b13", "b11"), ("b15", "b14", "b13", "b11")}


def test_every_bundled_target_matches_pd_sequence_and_solutions(bundled):
    for name, scene in bundled.items():
        pile = pile_of(scene)
        for analyzer in (QS, LP) if name == "c2" else (QS,):
            for b in scene.names:
                pd = pile_dec(b, pile, analyzer, all_solutions=True)
                opt = optimal(b, pile, analyzer, all_solutions=True)
                assert (opt.falls, opt.sequence) == (pd.falls, pd.sequence), (name, b)
                assert set(opt.solutions) == set(pd.solutions), (name, b)


def test_memoised_sets_need_fewer_calls_than_permutations(bundled):
    # C3/b5: |fall| = 10; PD tries orderings, optimal each set once
    pile = pile_of(bundled["c3"])
    pd, opt = pile_dec("b5", pile, QS), optimal("b5", pile, QS)
    assert opt.sequence == pd.sequence
    assert opt.analyzer_calls < pd.analyzer_calls


def test_a_budget_stops_the_search_and_says_which():
    from ..conftest import TOWER

    plan = optimal("b1", pile_of(TOWER), QS, max_calls=2)
    assert plan.exhausted and plan.sequence is None and plan.analyzer_calls == 2
    assert plan.note == "budget: 2 analyzer calls"
    timed = optimal("b1", pile_of(TOWER), QS, max_seconds=0.0)
    assert timed.exhausted and timed.note == "budget: the time budget"


@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(dropped_piles(max_blocks=7))
def test_optimal_and_pd_agree_on_random_piles(scene):
    pile = pile_of(scene)
    for analyzer in (QS, ANALYZERS["qs+"]):
        for b in scene.names:
            pd, opt = pile_dec(b, pile, analyzer), optimal(b, pile, analyzer)
            assert (pd.sequence is None) == (opt.sequence is None), b
            assert opt.analyzer_calls <= pd.analyzer_calls
            if opt.sequence is not None:
                assert opt.sequence == pd.sequence  # the same length, and PD's own order
                assert safe_step_by_step(pile, opt.sequence, analyzer)


def test_evaluate_plans_with_either_planner_alike(bundled):
    from disasm.experiment import predict
    from disasm.model.relations import relations_of

    for scene in bundled.values():
        rel = relations_of(scene)
        pd, opt = predict(scene, QS, rel), predict(scene, QS, rel, planner="optimal")
        assert {b: p.sequence for b, p in pd.items()} == {b: p.sequence for b, p in opt.items()}
        # the paper's PD cases keep every shortest solution, for both orders of C3/b11
        assert {b: set(p.solutions) for b, p in pd.items()} == {
            b: set(p.solutions) for b, p in opt.items()
        }
