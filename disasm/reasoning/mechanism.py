"""The collapse mechanism: which blocks fall, from the kinematic side of the statics `lp` solves.

Limit analysis (Livesley 1978; the "upper bound" of Blum, Griffith & Neumann's rigid-block
statics): a pile collapses if and only if some small motion of its blocks that no contact
forbids lowers its mass centre, and the blocks that move in that motion are the ones that fall.

- Unknowns: per block a velocity (vx, vz) of its mass centre and a spin w about it (scaled by the
  pile's size L, so all three are velocities), each in [-1, 1]. The ground is fixed.
- At both ends p of every contact segment (the interfaces `lp` builds: lies_on borders with the
  scene's friction mu, frictionless side contacts), the velocity of the upper block relative to
  the lower one, dv = v_b(p) - v_a(p) with v_i(p) = (vx_i - w_i (pz - cz_i),
  vz_i + w_i (px - cx_i)), must not close the contact: n.dv >= mu |t.dv| (associative Coulomb
  friction: sliding only with separation; in 2D that is two linear rows).
- Objective: minimise the rate of change of potential energy, sum_i m_i vz_i (over the pile's
  mass). 0 means the pile stands; a negative optimum is a collapse.

This LP is the dual of the equilibrium LP (`statics.max_stable_falls`' "can everything stay?"):
the equilibrium is feasible exactly when this optimum is 0 (Farkas; checked on random piles by
the tests). Where the optimum is negative, a second LP keeps that rate and asks for the least
motion (sum of |components|), so that a block whose motion changes nothing (a degenerate vertex)
does not count as falling. The fall set is every block that still moves.
"""

from __future__ import annotations

from collections import OrderedDict
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from ..relations import Relations
from ..scene import GROUND
from .statics import Interface, _resized, _scale, interfaces, memoised, pixels_m

MOVES_TOL = 1e-6  # a velocity component larger than this (bound 1) is a motion
DROP_TOL = 1e-9  # an energy rate below -DROP_TOL (of the pile's weight x unit speed) is a collapse
KEEP_RATE = 1 - 1e-7  # the second LP keeps this share of the optimal rate


@dataclass(frozen=True)
class Mechanism:
    """A collapse mechanism: who moves, how, and how fast the mass centre drops."""

    falls: frozenset[str]
    rate: float  # d(height of the mass centre)/dt per unit speed; 0: the pile stands
    velocity: dict[str, tuple[float, float, float]]  # block -> (vx, vz, w L) of its mass centre
    pivots: dict[str, tuple[float, float] | None]  # block -> the point it turns about; None: slides


def _rows(rel: Relations, blocks: tuple[str, ...], faces: list[Interface], scale: float
          ) -> tuple[np.ndarray, int]:  # fmt: skip
    """A_ub of the admissibility rows (A x <= 0), x = (vx, vz, wL) per block: per segment end,
    -n.dv + mu t.dv <= 0 and, with friction, -n.dv - mu t.dv <= 0."""
    index = {b: i for i, b in enumerate(blocks)}
    n = 3 * len(blocks)
    ends = [(f, p) for f in faces for p in f.ends]
    if not ends:
        return np.zeros((0, n)), n
    normal = np.zeros((len(ends), n))
    tangent = np.zeros((len(ends), n))
    for r, (f, (px, pz)) in enumerate(ends):
        (nx, nz), (tx, tz) = f.normal, (-f.normal[1], f.normal[0])
        for body, sign in ((f.b, 1.0), (f.a, -1.0)):  # dv = v_b(p) - v_a(p)
            if body == GROUND:
                continue
            k = 3 * index[body]
            dx = (px - rel.centre[body]) / scale
            dz = (pz - rel.centre_z[body]) / scale
            # v(p) = (vx - w dz, vz + w dx), w in units of 1/scale
            normal[r, k : k + 3] += sign * np.array((nx, nz, nx * -dz + nz * dx))
            tangent[r, k : k + 3] += sign * np.array((tx, tz, tx * -dz + tz * dx))
    mu = np.array([f.mu for f, _ in ends])[:, None]
    rubbing = mu[:, 0] > 0
    rows = np.vstack([-normal + mu * tangent, (-normal - mu * tangent)[rubbing]])
    return rows, n


def collapse(
    rel: Relations, alive: frozenset[str], mu: float, side_mu: float = 0.0, delta: float = 0.0,
) -> Mechanism:  # fmt: skip
    """The collapse mechanism of the blocks `alive` (a pile with some blocks pulled), or the
    empty one when they stand. mu, side_mu and delta as for `statics.max_stable_falls`."""
    from scipy.optimize import linprog

    blocks = tuple(b for b in rel.names if b in alive)
    if not blocks:
        return Mechanism(frozenset(), 0.0, {}, {})
    faces = [_resized(f, delta) for f in interfaces(rel, alive, mu, side_mu)]
    scale = _scale(rel, blocks, faces)
    a_ub, n = _rows(rel, blocks, faces, scale)
    total = sum(rel.mass[b] for b in blocks)
    c = np.zeros(n)
    c[1::3] = [rel.mass[b] / total for b in blocks]
    first = _linprog(linprog, c, a_ub, np.zeros(len(a_ub)), [(-1.0, 1.0)] * n)
    if first.fun >= -DROP_TOL:
        return Mechanism(frozenset(), 0.0, {}, {})
    x = _least_motion(linprog, c, a_ub, first.fun, n)
    velocity = {b: (float(x[3 * i]), float(x[3 * i + 1]), float(x[3 * i + 2]))
                for i, b in enumerate(blocks)}  # fmt: skip
    moving = {b: v for b, v in velocity.items() if max(map(abs, v)) > MOVES_TOL}
    pivots = {b: _pivot(rel, b, v, scale) for b, v in moving.items()}
    return Mechanism(frozenset(moving), float(first.fun), moving, pivots)


def _least_motion(linprog: Any, c: np.ndarray, a_ub: np.ndarray, rate: float, n: int
                  ) -> np.ndarray:  # fmt: skip
    """The mechanism with the optimal rate (within KEEP_RATE) and the least total motion:
    x = (velocities, u) with u >= |velocities|, minimise sum u."""
    eye = np.eye(n)
    zeros = np.zeros((len(a_ub), n))
    a = np.vstack([
        np.hstack([a_ub, zeros]),
        np.hstack([c[None, :], np.zeros((1, n))]),  # keep the rate
        np.hstack([eye, -eye]), np.hstack([-eye, -eye]),  # |x| <= u
    ])  # fmt: skip
    b = np.concatenate([np.zeros(len(a_ub)), [rate * KEEP_RATE], np.zeros(2 * n)])
    cost = np.concatenate([np.zeros(n), np.ones(n)])
    res = _linprog(linprog, cost, a, b, [(-1.0, 1.0)] * n + [(0.0, 1.0)] * n)
    return np.asarray(res.x[:n])


def _linprog(linprog: Any, c: np.ndarray, a: np.ndarray, b: np.ndarray, bounds: list) -> Any:
    res = linprog(c, A_ub=a if len(a) else None, b_ub=b if len(a) else None, bounds=bounds,
                  method="highs")  # fmt: skip
    if res.status != 0:  # the zero motion is always admissible: this is a solver failure
        raise RuntimeError(f"mechanism LP failed: {res.message}")
    return res


def _pivot(rel: Relations, block: str, v: tuple[float, float, float], scale: float
           ) -> tuple[float, float] | None:  # fmt: skip
    """The instantaneous centre of rotation (metres), or None for a translation."""
    vx, vz, w_scaled = v
    if abs(w_scaled) < MOVES_TOL:
        return None
    w = w_scaled / scale
    # v(p) = 0 where (vx - w (pz - cz), vz + w (px - cx)) = 0
    return (rel.centre[block] - vz / w, rel.centre_z[block] + vx / w)


@dataclass
class MechanismLP:
    """An `lp` analyzer whose fall set is the collapse mechanism's movers (module docstring),
    with the same margin as `statics.LP`: interfaces `delta_px` shorter at both ends and the
    scene's friction times `friction_factor` when `robust`."""

    name: str = "lp-mech"
    robust: bool = True
    friction_factor: float = 0.5
    delta_px: float = 1.0
    side_mu: float = 0.0
    cache_size: int = 200_000
    _cache: OrderedDict = field(default_factory=OrderedDict, repr=False, compare=False)

    def mechanism(self, pile: Any, block: str, exact: bool = False, longer: bool = False
                  ) -> Mechanism:  # fmt: skip
        rel = pile.relations
        step = pixels_m(rel, self.delta_px)
        if self.robust and not exact:
            mu, delta = rel.friction * self.friction_factor, -step
        else:
            mu, delta = rel.friction, (step if longer else 0.0)
        alive = pile.present - {block}
        return memoised(self._cache, self.cache_size, rel, (alive, mu, delta),
                        lambda: collapse(rel, alive, mu, self.side_mu, delta))  # fmt: skip

    def falls(self, pile: Any, block: str) -> frozenset[str]:
        return self.mechanism(pile, block).falls

    def marginal(self, pile: Any, block: str) -> bool:
        falls = self.falls(pile, block)
        others = {self.mechanism(pile, block, exact=True).falls,
                  self.mechanism(pile, block, exact=True, longer=True).falls}  # fmt: skip
        return others != {falls}

    def explain(self, pile: Any, block: str) -> list[str]:
        m = self.mechanism(pile, block)
        if not m.falls:
            return [f"{self.name}: without {block} no motion the contacts allow lowers the pile: "
                    "it stands"]  # fmt: skip
        lines = [f"{self.name}: without {block} the pile collapses; its mass centre drops "
                 f"{-m.rate:.3g} (pile size per unit of motion)"]  # fmt: skip
        for b in pile.ordered(m.falls):
            vx, vz, _ = m.velocity[b]
            about = m.pivots[b]
            how = (f"turns about ({about[0]:.3f}, {about[1]:.3f}) m" if about is not None
                   else f"slides ({vx:+.2f}, {vz:+.2f})")  # fmt: skip
            lines.append(f"  {b}: {how}")
        return lines
