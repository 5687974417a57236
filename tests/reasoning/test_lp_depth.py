"""lp on a pile in depth (issue 25): six velocity components per block, the corners of every
contact patch, an 8-facet friction pyramid (reasoning/admissible.py)."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from disasm.experiment.generate import WALL_STYLE, Draw, draw_scene
from disasm.model.contacts import Contacts, contacts_of
from disasm.model.relations import Pile
from disasm.model.scene import GROUND
from disasm.model.scene_file import parse_scene
from disasm.reasoning.admissible import FACETS, patches
from disasm.reasoning.mechanism import LP, collapse

from ..conftest import DEPTH_PULLS, dropped_piles, examples, pile_of


@pytest.mark.parametrize(("text", "pulled", "moved"), DEPTH_PULLS)
@pytest.mark.parametrize("lp", [LP(), LP(name="lp-nominal", robust=False)], ids=lambda a: a.name)
def test_lp_in_depth_drops_what_mujoco_drops_on_the_hand_made_piles(lp, text, pulled, moved):
    # the same table tests/sim/test_depth.py checks against MuJoCo
    pile = Pile.of(contacts_of(parse_scene(text, "pile.yaml")))
    assert lp.falls(pile, pulled) == set(moved)


def test_the_seesaw_along_y_tips_about_the_x_axis():
    pile = Pile.of(contacts_of(parse_scene(DEPTH_PULLS[-2][0], "seesaw.yaml")))
    m = LP().mechanism(pile, "bw")
    assert m.falls == {"plank", "fw"}
    for b in m.falls:  # a turn about x, nothing about y or z, no motion along x
        vx, _, _, wx, wy, wz = m.velocity[b]
        assert abs(wx) > 0.1 and max(abs(vx), abs(wy), abs(wz)) < 1e-6, (b, m.velocity[b])
    assert LP().explain(pile, "bw")[1].startswith("  plank: moves (")


@settings(max_examples=examples(40), deadline=None)
@given(dropped_piles(min_blocks=2, max_blocks=8), st.data())
def test_a_2d_pile_read_in_depth_gives_the_planes_verdict_and_fall_set(scene, data):
    """Every block spans the depth, so no motion out of the plane lowers anything the plane's
    motions cannot, and a planar motion meets the plane's own rows (the pyramid has both axes)."""
    pulled = data.draw(st.sampled_from(scene.names))
    flat, deep = pile_of(scene), Pile.of(contacts_of(scene))
    for lp in (LP(), LP(robust=False)):
        assert lp.falls(deep, pulled) == lp.falls(flat, pulled), (lp.robust, pulled)


def _stands(con: Contacts, alive: frozenset[str], mu: float) -> bool:
    """Equilibrium by forces (scipy's linprog, not the mechanism LP): at every patch corner a
    force in the friction pyramid (nonnegative weights on its FACETS edges n + mu t_k), every
    alive block balanced in force and moment about its centre. Frictionless sides push only."""
    from scipy.optimize import linprog

    blocks = [b for b in con.names if b in alive]
    index = {b: i for i, b in enumerate(blocks)}
    columns = []
    for f in patches(con, alive, mu, 0.0, 0.0):
        n = np.array(f.normal)
        t1, t2 = np.roll(n, 1), np.roll(n, 2)  # on the ground plane: x, then y
        angles = 2 * np.pi * np.arange(FACETS) / FACETS
        edges = [n + f.mu * (np.cos(a) * t1 + np.sin(a) * t2) for a in angles] if f.mu else [n]
        for p in f.corners:
            for e in edges:
                col = np.zeros(6 * len(blocks))
                for body, sign in ((f.b, 1.0), (f.a, -1.0)):  # on b, and its reaction on a
                    if body != GROUND:
                        k = 6 * index[body]
                        col[k : k + 3] += sign * e
                        col[k + 3 : k + 6] += sign * np.cross(p - np.array(con.centre[body]), e)
                columns.append(col)
    weight = np.zeros(6 * len(blocks))
    weight[2::6] = [con.mass[b] for b in blocks]  # the supports carry it: F_z = m (g = 1)
    if not columns:
        return False
    a = np.array(columns).T
    res = linprog(np.zeros(a.shape[1]), A_eq=a, b_eq=weight, bounds=(0, None), method="highs")
    return res.status == 0


@pytest.mark.parametrize("index", range(12))
def test_in_depth_the_mechanism_lp_is_the_dual_of_the_equilibrium_of_forces(index):
    """Farkas in 3D, on generated walls: no admissible motion lowers the blocks exactly when
    forces in the pyramid hold them all (the same patches, no margin)."""
    wall = draw_scene(7, index, Draw((4, 16), WALL_STYLE))
    con = contacts_of(wall)
    rng = np.random.default_rng(index)
    for pulled in rng.choice(wall.names, size=min(4, len(wall.names)), replace=False):
        alive = frozenset(wall.names) - {str(pulled)}
        for mu in (0.0, 0.5):
            stands = not collapse(con, alive, mu).falls
            assert stands == _stands(con, alive, mu), (wall.name, pulled, mu)


@pytest.mark.parametrize("index", range(10))
def test_the_force_form_answers_as_the_velocity_lp(index):
    """lp in depth solves the duals (reasoning/forces.py) for speed: the same rate and fall set
    as the velocity LP (`Kinematics`) for every pull of generated walls, in both readings."""
    from disasm.reasoning.forces import ForceKinematics
    from disasm.reasoning.mechanism import Kinematics
    from disasm.reasoning.statics import reading

    con = contacts_of(draw_scene(9, index, Draw((4, 24), WALL_STYLE)))
    for kind in ("robust", "exact"):
        mu, delta = reading(con, kind, 0.6, 1e-3)
        velocity, force = Kinematics(con, mu, 0.0, delta), ForceKinematics(con, mu, 0.0, delta)
        for pulled in con.names:
            alive = frozenset(con.names) - {pulled}
            v, f = velocity.collapse(alive), force.collapse(alive)
            assert f.falls == v.falls and f.rate == pytest.approx(v.rate, abs=1e-8), pulled
            # the motion read off the duals is the mechanism itself: it drops the pile at the
            # rate (a sign slip would raise it)
            weight = sum(con.mass[b] for b in alive)
            drop = sum(con.mass[b] * vel[2] for b, vel in f.velocity.items()) / weight
            assert drop == pytest.approx(f.rate, abs=1e-6), pulled
