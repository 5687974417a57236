"""The collapse mechanism's fall sets are the ones MuJoCo shows (issue 14's three piles)."""

from __future__ import annotations

import pytest

import disasm
from disasm.reasoning.mechanism import LP

from ..conftest import BRIDGE_LOADED as BRIDGE
from ..conftest import CANTILEVER, SEESAW, pile_of


@pytest.mark.parametrize(
    ("scene", "pulled"),
    [
        (SEESAW, "left"),
        (SEESAW, "right"),
        (CANTILEVER, "weight"),
        (CANTILEVER, "load"),
        (BRIDGE, "west"),
        (BRIDGE, "east"),
    ],
)
def test_the_mechanism_predicts_what_falls_in_mujoco(scene, pulled):
    seen = disasm.simulate(scene, pulled, mode="vanish").moved
    assert LP().falls(pile_of(scene), pulled) == frozenset(seen)
    assert LP(robust=False).falls(pile_of(scene), pulled) == frozenset(seen)
