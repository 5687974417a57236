"""lp on a big pile in depth asks its LPs near the pull (reasoning/local.py): the answers are
the whole pile's LPs' (`Kinematics`), proved from two bounds on a neighbourhood."""

from __future__ import annotations

import numpy as np
import pytest

from disasm.experiment.generate import WALL_STYLE, Draw, draw_scene
from disasm.experiment.walls import bonded_wall, straight_wall
from disasm.model.contacts import contacts_of
from disasm.reasoning.local import LocalKinematics
from disasm.reasoning.mechanism import FORCE_FORM_MAX_BLOCKS, LP, Kinematics, kinematics
from disasm.reasoning.statics import reading

from ..conftest import examples


def _same(local, whole, alive: frozenset[str], what: str) -> None:
    a, b = local.collapse(alive), whole.collapse(alive)
    assert a.falls == b.falls and a.rate == pytest.approx(b.rate, abs=1e-8), what


@pytest.mark.parametrize("index", range(examples(8)))
def test_every_pull_of_a_generated_wall_gets_the_whole_piles_answer(index):
    con = contacts_of(draw_scene(11, index, Draw((12, 40), WALL_STYLE)))
    rng = np.random.default_rng(index)
    for kind in ("robust", "exact"):
        mu, delta = reading(con, kind, 0.6, 1e-3)
        local, whole = LocalKinematics(con, mu, 0.0, delta), Kinematics(con, mu, 0.0, delta)
        every = frozenset(con.names)
        for pulled in con.names:
            _same(local, whole, every - {pulled}, f"{kind} {pulled}")
        for pair in rng.choice(con.names, size=(4, 2), replace=False):  # PD's later questions
            _same(local, whole, every - set(pair), f"{kind} {pair}")


def test_on_a_bonded_wall_every_pull_is_answered_near_it():
    """A 6 x 4 x 2 running bond (the benchmark's wall, smaller): every pull gets the whole
    pile's answer without the whole pile's LPs being built, and some of them drop a carton (the
    half carton at an end of an odd course, on the one pulled from under it)."""
    con = contacts_of(bonded_wall(columns=6, layers=4, rows=2))
    mu, delta = reading(con, "robust", 0.6, 1e-3)
    local, whole = LocalKinematics(con, mu, 0.0, delta), Kinematics(con, mu, 0.0, delta)
    dropped = set()
    for pulled in con.names:
        alive = frozenset(con.names) - {pulled}
        _same(local, whole, alive, pulled)
        dropped |= local.collapse(alive).falls
    assert not local.collapse(frozenset(con.names)).falls  # the intact wall: lam0 holds it
    assert local._full is None  # every answer was proved near the pull
    assert {"b13", "b19"} <= dropped  # the half cartons of the second course's front row


def test_on_a_straight_wall_a_pull_drops_its_column_proved_near_it():
    """Issue 33: on a wall stacked straight every pull drops the column above it, and the
    near-the-pull LPs rarely closed (7 s a pull on 240 cartons, handed back to the whole pile;
    e0f61da). W now starts with what rests on the pulled carton: every pull of a 6 x 2 x 5
    straight wall is the whole pile's answer, proved near it."""
    con = contacts_of(straight_wall(columns=6, layers=5, rows=2))
    mu, delta = reading(con, "robust", 0.6, 1e-3)
    local, whole = LocalKinematics(con, mu, 0.0, delta), Kinematics(con, mu, 0.0, delta)
    for pulled in con.names:
        alive = frozenset(con.names) - {pulled}
        _same(local, whole, alive, pulled)
    assert local.collapse(frozenset(con.names) - {"b1"}).falls == {"b13", "b25", "b37", "b49"}
    assert local._full is None


def test_a_pile_that_does_not_stand_intact_asks_the_whole_pile():
    """No equilibrium of the intact pile, no lower bound: the whole pile's LPs answer."""
    text = """name: leaning
depth: 0.4
blocks:
  - {name: base, x: 0.0, y: 0.0, z: 0.0, w: 0.4, d: 0.4, h: 0.3, mass: 5}
  - {name: over, x: 0.3, y: 0.0, z: 0.3, w: 0.4, d: 0.4, h: 0.3, mass: 5}
  - {name: side, x: 0.5, y: 0.0, z: 0.0, w: 0.2, d: 0.4, h: 0.1, mass: 1}
"""
    from disasm.model.scene_file import parse_scene

    con = contacts_of(parse_scene(text, "leaning.yaml"))
    local = LocalKinematics(con, 0.6, 0.0, 0.0)
    whole = Kinematics(con, 0.6, 0.0, 0.0)
    _same(local, whole, frozenset({"base", "over"}), "side")
    assert local._forces is None  # solved for the first query: none
    assert local._full is not None


def test_lp_asks_near_the_pull_beyond_the_force_forms_size():
    con = contacts_of(bonded_wall(columns=6, layers=6, rows=2))
    assert len(con.names) > FORCE_FORM_MAX_BLOCKS
    assert isinstance(kinematics(con, 0.36, 0.0, -1e-3), LocalKinematics)
    from disasm.model.relations import Pile

    assert LP().falls(Pile.of(con), "b1") == {"b13"}
