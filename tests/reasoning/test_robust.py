"""lp-robust: the pile stands for every mass in the ranges, checked against every corner."""

from __future__ import annotations

import itertools
from dataclasses import replace

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from disasm.experiment.generate import Draw, draw_scene
from disasm.model.geometry import geometric_relations
from disasm.model.masses import parse_masses, told
from disasm.model.relations import Pile
from disasm.reasoning.mechanism import LP, collapse, kinematics
from disasm.reasoning.robust import CornerMILP, RobustLP, nominal
from disasm.reasoning.sampled import SampledLP
from disasm.reasoning.statics import reading

from ..conftest import CANTILEVER, dropped_piles, examples, pile_of


def corners_fall(rel, alive, friction_factor=1.0, delta_m=0.0):
    """Whether lp, built afresh, calls the pile collapsing at any corner of the ranges, in
    the exact reading by default (lp-robust-nominal's; lp-robust's: 0.6 and 1 mm)."""
    mu, delta = reading(rel, "robust", friction_factor, delta_m)
    names = sorted(rel.mass_range)
    for pick in itertools.product((0, 1), repeat=len(names)):
        mass = {**rel.mass, **{n: rel.mass_range[n][k] for n, k in zip(names, pick, strict=True)}}
        if collapse(replace(rel, mass=mass), alive, mu, 0.0, delta).falls:
            return True
    return False


@settings(max_examples=examples(40), deadline=None)
@given(dropped_piles(min_blocks=2, max_blocks=7), st.data())
def test_lp_robust_says_safe_exactly_when_no_corner_of_the_ranges_collapses(scene, data):
    rel = pile_of(scene).relations
    factors = data.draw(st.lists(st.tuples(st.sampled_from([0.3, 0.5, 1.0]),
                                           st.sampled_from([1.0, 2.0, 3.0])),
                                 min_size=len(scene.names), max_size=len(scene.names)))  # fmt: skip
    ranges = {b: (rel.mass[b] * lo, rel.mass[b] * hi)
              for b, (lo, hi) in zip(scene.names, factors, strict=True) if hi > lo}  # fmt: skip
    rel = replace(rel, mass_range=ranges)
    pulled = data.draw(st.sampled_from(scene.names))
    alive = frozenset(scene.names) - {pulled}
    robust = nominal().worst(Pile.of(rel), pulled)
    assert bool(robust.mechanism.falls) == corners_fall(rel, alive), (pulled, ranges)
    margin = RobustLP().worst(Pile.of(rel), pulled)
    assert bool(margin.mechanism.falls) == corners_fall(rel, alive, 0.6, 1e-3), (pulled, ranges)
    if robust.mechanism.falls:  # the witness is in the box, and lp drops the same with it
        for b, kg in robust.witness.items():
            lo, hi = ranges.get(b, (rel.mass[b], rel.mass[b]))
            assert lo <= kg <= hi
        heavier = Pile.of(replace(rel, mass={**rel.mass, **robust.witness}))
        assert LP(robust=False).falls(heavier, pulled) == robust.mechanism.falls


@pytest.mark.slow
def test_on_generated_piles_of_up_to_10_blocks_every_verdict_is_the_corners():
    """Density masses and ranges [0.5, 2], as `make benchmark-masses` tells them: every pull of
    12 generated piles of 8-10 blocks against lp at every corner (up to 1 024 per pull), and
    the mixed-integer program (its other exact answer) beside them."""
    knowledge = parse_masses("density:110", "0.5,2")
    checked = 0
    for index in range(12):
        scene = draw_scene(5, index, Draw((8, 10)))
        rel = told(geometric_relations(scene), scene, knowledge)
        pile, robust = Pile.of(rel), nominal()
        mu, delta = reading(rel, "exact", 1.0, 0.0)  # lp-robust-nominal's reading
        corners = kinematics(rel, mu, 0.0, delta)
        milp = CornerMILP(rel, mu, 0.0, delta)
        names = list(rel.names)
        grid = np.array(list(itertools.product((0, 1), repeat=len(names))), dtype=bool)
        for pulled in names:
            alive = frozenset(names) - {pulled}
            any_falls = False
            for pick in grid:
                corner = zip(names, pick, strict=True)
                corners.reweigh({n: rel.mass_range[n][int(k)] for n, k in corner})
                if corners.collapse(alive).falls:
                    any_falls = True
                    break
            assert bool(robust.falls(pile, pulled)) == any_falls, (scene.name, pulled)
            assert (milp.worst(alive)[0] < -1e-9) == any_falls, (scene.name, pulled)
            checked += 1
    assert checked >= 100


def test_reweighed_lp_answers_as_lp_built_for_those_masses():
    """`Kinematics.reweigh` (what lp-robust's fall set uses) against lp built afresh."""
    scene = draw_scene(5, 3, Draw((8, 10)))
    rel = geometric_relations(scene)
    mu, delta = reading(rel, "robust", 0.6, 1e-3)
    shared = kinematics(rel, mu, 0.0, delta)
    rng = np.random.default_rng(0)
    for pulled in rel.names:
        mass = {b: float(rel.mass[b] * rng.choice([0.5, 2.0])) for b in rel.names}
        shared.reweigh(mass)
        alive = frozenset(rel.names) - {pulled}
        fresh = kinematics(replace(rel, mass=mass), mu, 0.0, delta).collapse(alive)
        assert shared.collapse(alive).falls == fresh.falls, pulled


def test_a_light_counterweight_lets_the_cantilever_fall_and_the_witness_says_so():
    """Told its 10 kg weight, the cantilever stands without its load; if the weight may be as
    light as 0.1 kg, pulling the load is no longer safe, and the witness is the light weight."""
    rel = pile_of(CANTILEVER).relations
    assert not LP().falls(Pile.of(rel), "load")
    ranged = replace(rel, mass_range={"weight": (0.1, 10.0), "beam": (2.0, 2.0)})
    worst = RobustLP().worst(Pile.of(ranged), "load")
    assert worst.mechanism.falls == {"beam", "weight"}
    assert worst.witness["weight"] == 0.1
    # told exactly, it is lp
    assert RobustLP().falls(Pile.of(rel), "load") == LP().falls(Pile.of(rel), "load")


def test_explain_names_the_witness():
    rel = replace(pile_of(CANTILEVER).relations, mass_range={"weight": (0.1, 10.0)})
    lines = RobustLP().explain(Pile.of(rel), "load")
    assert lines[0].startswith("lp-robust: without load the pile collapses for masses in the "
                               "ranges; the worst found weighs ")  # fmt: skip
    assert "weight 0.1 kg (told 10)" in lines[0]
    assert any(line.startswith("  beam: turns about") for line in lines[1:])


@pytest.mark.slow
def test_in_depth_every_verdict_is_the_corners_too():
    """Walls several rows deep (issue 25's generator, 6-8 cartons, not simulated: statics
    needs no rest), their masses told with the range 0.5-2: every pull against lp at every
    corner, in depth's own LPs (the force form, re-weighed). On walls this small the range
    changes no verdict (flat cartons hold no counterweights); the cantilever below is one it
    changes."""
    from disasm.experiment.generate import WALL_STYLE

    knowledge = parse_masses("scene", "0.5,2")
    checked = 0
    for index in range(4):
        scene = draw_scene(7, index, Draw((6, 8), WALL_STYLE))
        rel = told(geometric_relations(scene), scene, knowledge)
        pile, robust = Pile.of(rel), nominal()
        mu, delta = reading(rel, "exact", 1.0, 0.0)
        corners = kinematics(rel, mu, 0.0, delta)
        names = list(rel.names)
        for pulled in names:
            alive = frozenset(names) - {pulled}
            any_falls = False
            for pick in itertools.product((0, 1), repeat=len(names)):
                corners.reweigh({n: rel.mass_range[n][k] for n, k in zip(names, pick, strict=True)})
                if corners.collapse(alive).falls:
                    any_falls = True
                    break
            assert bool(robust.falls(pile, pulled)) == any_falls, (scene.name, pulled)
            checked += 1
    assert checked >= 24


def test_a_cantilever_along_y_needs_its_counterweight_in_depth_too():
    """The cantilever turned to stick out away from the camera: told its weight may be as light
    as 0.1 kg, pulling the load is unsafe, as every corner says."""
    from disasm.model.scene_file import parse_scene

    text = """name: deep_cantilever
depth: 1.2
blocks:
  - {name: base, x: 0.0, y: 0.0, z: 0.0, w: 0.3, d: 0.4, h: 0.3, mass: 5}
  - {name: beam, x: 0.0, y: 0.1, z: 0.3, w: 0.3, d: 1.0, h: 0.05, mass: 2}
  - {name: weight, x: 0.0, y: 0.1, z: 0.35, w: 0.3, d: 0.2, h: 0.2, mass: 10, mass_range: [0.1, 10]}
  - {name: load, x: 0.0, y: 0.85, z: 0.35, w: 0.3, d: 0.2, h: 0.2, mass: 1}
"""
    scene = parse_scene(text, "deep.yaml")
    rel = geometric_relations(scene)
    assert scene.in_depth and rel.mass_range == {"weight": (0.1, 10.0)}
    assert not LP().falls(Pile.of(rel), "load")
    worst = RobustLP().worst(Pile.of(rel), "load")
    assert worst.mechanism.falls == {"beam", "weight"} and worst.witness["weight"] == 0.1
    assert corners_fall(rel, frozenset(scene.names) - {"load"})


# Issue 33: a range never makes a verdict less safe than lp's with the same told masses.
FACTORS = st.sampled_from([0.0, 0.5, 0.9, 1.0, 1.1, 2.0])


@st.composite
def told_ranges(draw, rel):
    """Ranges around (or beside) the told masses: zero width, narrow, wide, not holding it."""
    out = {}
    for b in rel.names:
        if draw(st.booleans()):
            lo, hi = sorted((draw(FACTORS), draw(FACTORS)))
            out[b] = (rel.mass[b] * max(lo, 1e-3), rel.mass[b] * max(hi, 1e-3))
    return out


@settings(max_examples=examples(60), deadline=None)
@given(dropped_piles(min_blocks=2, max_blocks=7), st.data())
def test_a_range_of_any_width_never_calls_safe_what_lp_drops(scene, data):
    rel = pile_of(scene).relations
    rel = replace(rel, mass_range=data.draw(told_ranges(rel)))
    pulled = data.draw(st.sampled_from(scene.names))
    pile = Pile.of(rel)
    if LP().falls(pile, pulled):
        for analyzer in (RobustLP(), SampledLP()):
            assert analyzer.falls(pile, pulled), (analyzer.name, pulled, rel.mass_range)
    if LP(robust=False).falls(pile, pulled):
        assert nominal().falls(pile, pulled), (pulled, rel.mass_range)


def test_a_zero_width_range_answers_exactly_as_lp_does():
    """Issue 33's first example: told C2's masses as the range 1-1 (or 0.9-1.1, which holds
    them), lp-robust called b10 safe, where lp (and MuJoCo: b6 and b7) drop blocks."""
    from disasm.model.geometry import geometric_relations
    from disasm.model.scene_file import load_scene

    scene = load_scene("c2")
    rel = geometric_relations(scene)
    lp = LP().falls(Pile.of(rel), "b10")
    assert {"b6", "b7"} <= lp
    for factors in ("1,1", "0.9,1.1"):
        ranged = told(rel, scene, parse_masses("scene", factors))
        assert RobustLP().falls(Pile.of(ranged), "b10"), factors
    exact = told(rel, scene, parse_masses("scene", "1,1"))
    for b in rel.names:
        assert RobustLP().falls(Pile.of(exact), b) == LP().falls(Pile.of(rel), b), b
        assert nominal().falls(Pile.of(exact), b) == LP(robust=False).falls(Pile.of(rel), b), b


def test_the_old_name_lp_robust_margin_is_lp_robust_with_a_warning():
    from disasm.errors import Deprecated
    from disasm.reasoning import get_analyzer, get_analyzers

    with pytest.warns(Deprecated, match="use lp-robust"):
        assert get_analyzer("lp-robust-margin").name == "lp-robust"
    with pytest.warns(Deprecated):
        assert [a.name for a in get_analyzers("lp,lp-robust-margin")] == ["lp", "lp-robust"]
