"""`sim`, the physics-lookahead analyzer (issue 26): the pile as told, simulated."""

from __future__ import annotations

from dataclasses import replace

import pytest

from disasm import api
from disasm.model.masses import parse_masses
from disasm.model.relations import Pile
from disasm.reasoning import ANALYZERS
from disasm.sim.lookahead import Lookahead

from ..conftest import CANTILEVER, pile_of

pytestmark = pytest.mark.sim


def test_told_the_scene_it_is_the_simulation_itself(bundled):
    """Every pull of C1 (vanish): sim's fall set is what simulating the pull moves."""
    scene = bundled["c1"]
    pile = api.pile_of(scene)
    sim = ANALYZERS["sim"]  # through the registry, loaded on first use
    for block in scene.names:
        moved = api.simulate(scene, block, "vanish").moved
        assert sim.falls(pile, block) == frozenset(moved) - {block}, block


def test_told_a_light_counterweight_it_simulates_another_pile():
    """The cantilever stands without its load; told its weight is 0.1 kg, sim drops the beam
    and the weight, as MuJoCo does with those masses."""
    pile = pile_of(CANTILEVER)
    assert Lookahead().falls(pile, "load") == frozenset()
    light = replace(pile.relations, mass={**pile.relations.mass, "weight": 0.1})
    assert Lookahead().falls(Pile.of(light), "load") == {"beam", "weight"}


def test_a_pile_with_blocks_pulled_before_is_asked_without_them():
    pile = pile_of(CANTILEVER).without(["load"])
    assert Lookahead().falls(pile, "weight") == {"beam"}


def test_explain_says_what_it_simulated(bundled):
    pile = api.pile_of(bundled["c2"], masses=parse_masses("density"))
    (line,) = ANALYZERS["sim"].explain(pile, "b14")
    assert line.startswith("sim: the pile as known (its geometry, the masses told, friction "
                           "0.5) simulated without b14: ")  # fmt: skip


def test_micrograms_told_are_simulated_as_the_same_pile_scaled(bundled):
    """Issue 33: density:0.01 tells C2's blocks micrograms; a common factor changes no motion
    under gravity, so sim scales them into MuJoCo's range and drops what density:1 drops."""
    from disasm.sim.lookahead import mujoco_scale

    assert mujoco_scale([2.0, 40.0]) == 1.0
    assert mujoco_scale([1e-5, 3e-5]) == pytest.approx(1e5)
    assert mujoco_scale([3e6]) == pytest.approx(1e-6)
    sim = ANALYZERS["sim"]
    drops = [sim.falls(api.pile_of(bundled["c2"], masses=parse_masses(f"density:{d}")), "b4")
             for d in ("0.01", "1")]  # fmt: skip
    assert drops[0] == drops[1] and {"b9", "b12"} <= drops[0]
