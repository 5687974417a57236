"""`lp`: what falls is the collapse mechanism, the kinematic side of rigid-block statics.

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

The margin (`LP.robust`, the default): every interface 1 mm shorter at both ends and 0.6 of
the scene's friction, the largest share (in steps of 0.05) that still calls the paper's C2/b10
unsafe (0.65 does not). It was checked on 100 held-out piles (`disasm generate --seed 1`), not
tuned on the benchmark's: no dangerous verdict there, over-cautious 27 times (0.5, lp-maxset's
share: 35; the full friction let 2 dangerous pulls through). `lp-nominal` reads the bitmap and
the friction exactly; docs/algorithms.md "lp".

The LPs are HiGHS models built once per pile and reading (`Kinematics`) and re-solved with new
bounds for each remaining set, from the intact pile's optimal basis. A pile in depth of up to
FORCE_FORM_MAX_BLOCKS blocks is handed to HiGHS as the LPs' duals instead (`forces.py`: the same
answers, tested, in a basis of 6 rows per block instead of 32 per contact patch); a bigger one
is asked them on a neighbourhood of the pull, with a proof that the optima are the whole
pile's (`local.py`).
"""

from __future__ import annotations

from collections import OrderedDict
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

import numpy as np

from ..model.contacts import Contacts
from ..model.relations import Relations
from .admissible import energy, rows_of
from .forces import ForceKinematics
from .highs import model, run
from .statics import MARGIN_M, memoised, reading

if TYPE_CHECKING:
    from .local import LocalKinematics

MOVES_TOL = 1e-6  # a velocity component larger than this (bound 1) is a motion
DROP_TOL = 1e-9  # an energy rate below -DROP_TOL (of the pile's weight x unit speed) is a collapse
# in depth, the force form (forces.py) answers a 30-carton wall's query 2.5x faster than the
# velocity LP, but on 240 cartons its first solve takes minutes where the velocity LP's takes 29 s
FORCE_FORM_MAX_BLOCKS = 60
KEEP_RATE = 1 - 1e-7  # the second LP keeps this share of the optimal rate
_INF = float("inf")


@dataclass(frozen=True)
class Mechanism:
    """A collapse mechanism: who moves, how, and how fast the mass centre drops."""

    falls: frozenset[str]
    rate: float  # d(height of the mass centre)/dt per unit speed; 0: the pile stands
    # block -> (vx, vz, w L) of its mass centre; in depth (vx, vy, vz, wx L, wy L, wz L)
    velocity: dict[str, tuple[float, ...]]
    # block -> the point it turns about; None: it slides (in depth: always None)
    pivots: dict[str, tuple[float, float] | None]


STANDS = Mechanism(frozenset(), 0.0, {}, {})


class Kinematics:
    """The two mechanism LPs of one pile and reading, built once as HiGHS models and asked
    about any subset of its blocks (PD asks hundreds of questions of one pile, each with a few
    blocks removed).

    A query changes bounds only: a removed block's velocities are fixed at 0, and a contact
    row that touches it is switched off. Lengths are scaled by the whole pile's size and masses
    by its whole weight (the rate is rescaled to the remaining weight afterwards). Every solve
    starts from the same basis, the intact pile's optimum, never from the previous query's, so
    that an answer does not depend on which questions came before it (tested against a model
    built for the remaining set alone). The rows are `admissible.flat_rows` for a 2D pile and
    `admissible.rows_in_depth` for a pile in depth.
    """

    def __init__(self, rel: Relations | Contacts, mu: float, side_mu: float = 0.0,
                 delta: float = 0.0, blocks: frozenset[str] | None = None):  # fmt: skip
        from scipy import sparse

        self.rel = rel
        chosen = tuple(b for b in rel.names if blocks is None or b in blocks)
        rows = rows_of(rel, chosen, mu, side_mu, delta)
        self.blocks, self.scale, self._dof, self._up = rows.blocks, rows.scale, rows.dof, rows.up
        a = sparse.csr_array(rows.a)
        m, n = a.shape
        self._m, self.mass = m, dict(rel.mass)
        self._total = sum(rel.mass[b] for b in self.blocks)
        c = energy(self.blocks, rows.dof, rows.up, rel.mass, self._total)
        self._drop = model(c, np.ones(n), a)
        least = least_rows(a, c)
        self._least = model(np.concatenate([np.zeros(n), np.ones(n)]), np.ones(2 * n), least)
        self._n = n
        self._bodies = rows.bodies()
        self.solver_seconds = 0.0  # inside HiGHS's run(), summed
        # the intact pile's optima: every query starts from these bases
        every = np.ones(n)
        self._basis = {
            id(self._drop): self._start(self._drop, -every, every, np.zeros(m)),
            id(self._least): self._start(self._least, *self._least_bounds(every),
                                         np.zeros(m + 1 + 2 * n)),
        }  # fmt: skip

    def reweigh(self, mass: dict[str, float]) -> None:
        """Ask the next questions with these masses (kg per block; `lp-robust`'s witness):
        the costs and the rate row change, the rows and the starting bases do not."""
        c = energy(self.blocks, self._dof, self._up, mass, self._total)[self._up :: self._dof]
        cols = (self._up + self._dof * np.arange(len(self.blocks))).astype(np.int32)
        self._drop.changeColsCost(len(cols), cols, c)
        for col, value in zip(cols, c, strict=True):
            self._least.changeCoeff(self._m, int(col), float(value))
        self.mass = dict(mass)

    def collapse(self, alive: frozenset[str]) -> Mechanism:
        """The collapse mechanism of the blocks `alive`, or STANDS."""
        weight = sum(self.mass[b] for b in self.blocks if b in alive)
        if not weight:
            return STANDS
        present = np.array([b in alive for b in self.blocks] + [True])  # [-1]: the ground
        on = np.repeat(present[:-1], self._dof).astype(float)
        row_upper = np.where(present[self._bodies].all(axis=1), 0.0, _INF)
        drop = self._solve(self._drop, -on, on, row_upper)  # per the whole pile's weight
        rate = drop * self._total / weight
        if rate >= -DROP_TOL:
            return STANDS
        least_upper = np.concatenate([row_upper, [drop * KEEP_RATE], np.zeros(2 * self._n)])
        x = self._solve(self._least, *self._least_bounds(on), least_upper, values=True)
        return self._mechanism(x[: self._n], rate)

    def _least_bounds(self, on: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """The second LP's column bounds: (x, u) with -on <= x <= on and 0 <= u <= on."""
        return np.concatenate([-on, np.zeros(len(on))]), np.concatenate([on, on])

    def _solve(self, h: Any, lower: np.ndarray, upper: np.ndarray, row_upper: np.ndarray,
               values: bool = False) -> Any:  # fmt: skip
        self._bound(h, lower, upper, row_upper)
        h.setBasis(self._basis[id(h)])
        return self._run(h, values)

    def _start(self, h: Any, lower: np.ndarray, upper: np.ndarray, row_upper: np.ndarray) -> Any:
        self._bound(h, lower, upper, row_upper)
        h.clearSolver()
        self._run(h, False)
        return h.getBasis()

    @staticmethod
    def _bound(h: Any, lower: np.ndarray, upper: np.ndarray, row_upper: np.ndarray) -> None:
        n = len(upper)
        h.changeColsBounds(n, np.arange(n, dtype=np.int32), lower, upper)
        rows = len(row_upper)
        h.changeRowsBounds(rows, np.arange(rows, dtype=np.int32), np.full(rows, -_INF), row_upper)

    def _run(self, h: Any, values: bool) -> Any:
        self.solver_seconds += run(h, "mechanism LP")
        if values:
            return np.asarray(h.getSolution().col_value)
        return float(h.getInfo().objective_function_value)

    def _mechanism(self, x: np.ndarray, rate: float) -> Mechanism:
        return motion(self.rel, self.blocks, self._dof, self.scale, x, rate)


def least_rows(a: Any, c: np.ndarray) -> Any:
    """The second LP's rows over (x, u): a x <= 0, then c.x (row m: the rate kept), then
    x - u <= 0 and -x - u <= 0 (|x| <= u, the motion it minimises)."""
    from scipy import sparse

    m, n = a.shape
    eye = sparse.eye_array(n, format="csr")
    return sparse.vstack([
        sparse.hstack([a, sparse.csr_array((m, n))]),
        sparse.csr_array(np.concatenate([c, np.zeros(n)])[None, :]),
        sparse.hstack([eye, -eye]), sparse.hstack([-eye, -eye]),
    ]).tocsr()  # fmt: skip


def motion(rel: Relations | Contacts, blocks: tuple[str, ...], dof: int, scale: float,
           x: np.ndarray, rate: float) -> Mechanism:  # fmt: skip
    """The mechanism of the velocities x (`dof` per block, in `blocks`' order): who moves
    (a component above MOVES_TOL), how, and (in 2D) about which point."""
    velocity = {b: tuple(float(v) for v in x[dof * i : dof * (i + 1)])
                for i, b in enumerate(blocks)}  # fmt: skip
    moving = {b: v for b, v in velocity.items() if max(map(abs, v)) > MOVES_TOL}
    pivots = {b: _pivot(rel, b, v, scale) if isinstance(rel, Relations) else None
              for b, v in moving.items()}  # fmt: skip
    return Mechanism(frozenset(moving), rate, moving, pivots)


def collapse(
    rel: Relations | Contacts, alive: frozenset[str], mu: float, side_mu: float = 0.0,
    delta: float = 0.0,
) -> Mechanism:  # fmt: skip
    """The collapse mechanism of the blocks `alive` (a pile with some blocks pulled), or the
    empty one when they stand. mu, side_mu and delta as for `statics.max_stable_falls`."""
    if not alive & set(rel.names):
        return STANDS
    return kinematics(rel, mu, side_mu, delta, blocks=alive).collapse(alive)


def kinematics(rel: Relations | Contacts, mu: float, side_mu: float = 0.0, delta: float = 0.0,
               blocks: frozenset[str] | None = None
               ) -> Kinematics | ForceKinematics | LocalKinematics:  # fmt: skip
    """The mechanism LPs of a pile and reading: `Kinematics` in the plane; in depth, their
    force form up to FORCE_FORM_MAX_BLOCKS blocks, and beyond, the same LPs asked near the
    pull (`local.LocalKinematics`). The same answers, faster."""
    if isinstance(rel, Relations):
        return Kinematics(rel, mu, side_mu, delta, blocks)
    if len(rel.names) > FORCE_FORM_MAX_BLOCKS:
        from .local import LocalKinematics

        return LocalKinematics(rel, mu, side_mu, delta, blocks)
    return ForceKinematics(rel, mu, side_mu, delta, blocks)


def _pivot(rel: Relations, block: str, v: tuple[float, ...], scale: float
           ) -> tuple[float, float] | None:  # fmt: skip
    """The instantaneous centre of rotation (metres), or None for a translation."""
    vx, vz, w_scaled = v
    if abs(w_scaled) < MOVES_TOL:
        return None
    w = w_scaled / scale
    # v(p) = 0 where (vx - w (pz - cz), vz + w (px - cx)) = 0
    return (rel.centre[block] - vz / w, rel.centre_z[block] + vx / w)


@dataclass
class LP:
    """The `lp` analyzers: the fall set is the collapse mechanism's movers (module docstring).
    When `robust`, interfaces are `delta_m` shorter at both ends and the scene's friction is
    scaled by `friction_factor`; a verdict that the exact reading (or a pixel longer interface)
    changes is marginal."""

    name: str = "lp"
    robust: bool = True
    friction_factor: float = 0.6  # the share of the scene's friction the verdict relies on
    delta_m: float = MARGIN_M
    side_mu: float = 0.0
    cache_size: int = 200_000
    _cache: OrderedDict = field(default_factory=OrderedDict, repr=False, compare=False)
    _models: OrderedDict = field(default_factory=OrderedDict, repr=False, compare=False)

    def mechanism(self, pile: Any, block: str, kind: str | None = None) -> Mechanism:
        """The mechanism pulling `block` sets off, in the analyzer's own reading or in `kind`
        ("robust", "exact", "longer": `statics.reading`)."""
        rel, alive = pile.relations, pile.present - {block}
        kind = kind or ("robust" if self.robust else "exact")
        mu, delta = reading(rel, kind, self.friction_factor, self.delta_m)

        def solve() -> Mechanism:
            model = memoised(self._models, 64, rel, (mu, delta),
                             lambda: kinematics(rel, mu, self.side_mu, delta))  # fmt: skip
            return model.collapse(alive)

        return memoised(self._cache, self.cache_size, rel, (alive, mu, delta), solve)

    def falls(self, pile: Any, block: str) -> frozenset[str]:
        return self.mechanism(pile, block).falls

    def marginal(self, pile: Any, block: str) -> bool:
        falls = self.falls(pile, block)
        others = {self.mechanism(pile, block, "exact").falls,
                  self.mechanism(pile, block, "longer").falls}  # fmt: skip
        return others != {falls}

    def explain(self, pile: Any, block: str) -> list[str]:
        m = self.mechanism(pile, block)
        how = (f"interfaces {self.delta_m * 1000:g} mm shorter, {self.friction_factor:g} of the "
               "friction" if self.robust else "the exact bitmap and friction")  # fmt: skip
        marginal = "marginal" if self.marginal(pile, block) else "not marginal"
        if not m.falls:
            return [f"{self.name}: without {block} no motion the contacts allow lowers the pile: "
                    f"it stands ({how}; {marginal})"]  # fmt: skip
        lines = [f"{self.name}: without {block} the pile collapses ({how}; {marginal}); its mass "
                 f"centre drops {-m.rate:.3g} (pile size per unit of motion)"]  # fmt: skip
        for b in pile.ordered(m.falls):
            lines.append(f"  {b}: {_motion(m, b)}")
        return lines


def _motion(m: Mechanism, b: str) -> str:
    v, about = m.velocity[b], m.pivots[b]
    if len(v) == 6:  # in depth: the mass centre's velocity and the spin (pile size per unit)
        v = tuple(c if abs(c) >= 5e-3 else 0.0 for c in v)  # no "-0.00"
        turns = "" if max(map(abs, v[3:])) <= MOVES_TOL else (
            " and turns ({:+.2f}, {:+.2f}, {:+.2f})".format(*v[3:]))  # fmt: skip
        return "moves ({:+.2f}, {:+.2f}, {:+.2f})".format(*v[:3]) + turns
    if about is not None:
        return f"turns about ({about[0]:.3f}, {about[1]:.3f}) m"
    return f"slides ({v[0]:+.2f}, {v[1]:+.2f})"
