"""lp on a big pile in depth, answered near the pull: the whole pile's two mechanism LPs, with
their optima proved on a neighbourhood of the blocks pulled.

`mechanism.Kinematics` solves a query's LPs over the whole pile: on a 240-carton wall that is
1 440 velocity components and 15 232 admissibility rows, about a second for a pull that moves
nothing and several for one that drops a carton, though a pull sets moving only blocks near it.
`LocalKinematics` solves the same LPs on a neighbourhood W of the pulled blocks and proves from
two bounds that their optima are the whole pile's. Where the bounds do not meet it grows W, and
after ROUNDS growths (or when W would hold half the pile) it asks `Kinematics`, built then.

The bounds, with x the velocities of W's blocks:

- **From above**, the LP with every block outside W held still, the rows between W and the rest
  kept: a motion it finds is a motion of the whole pile, so its optimum is at least the whole
  pile's.
- **From below**, W's LP with those rows replaced by the forces their contacts carry in an
  equilibrium lam0 of the intact pile (the cost c + B' lam0, B the rows to the rest): its dual
  solution, with lam0 on every other contact, is a dual solution of the whole pile's LP (every
  block outside W stays balanced, to the residual lam0 leaves there, which is subtracted), so its
  optimum is at most the whole pile's.
- Where the lower bound is 0 (to `DROP_TOL`) the pile stands. Where the two meet (to GAP) the
  optimum is the upper one, and so is the rate. The second LP (least motion at that rate) is
  bounded alike, its dual taking mu lam0 outside W (mu: the dual of its rate row); where its
  bounds meet, the upper LP's motion is an optimum of the whole pile's second LP, and its movers
  are the fall set.

lam0 is an interior point (HiGHS's IPM, no crossover) of the intact pile's equilibria that push
least across frictionless side contacts. At a vertex, a corner carries force on one or two of
its eight pyramid edges, and a contact carrying no force along an edge prices at nothing a
motion of W's block through it, so the lower bound leaks and W grows; pushes across the sides,
which the vertex chooses freely, must be carried on sideways when a pull removes one end.

W starts as the pulled blocks' neighbours and theirs, and everything beneath the pulled blocks
to the ground (a block's weight leaves the pile with it, down every support below it: held at
lam0, those rows would push the blocks under it up). It grows by the blocks outside W at the
contacts the lower LP's motion leaks through, or by a ring of neighbours where there are none.

Measured on the 240-carton wall (`make bench`): the same verdict and fall set as `Kinematics`
for every one of its 240 pulls, in both readings (bench/local_check.py).
"""

from __future__ import annotations

import time
from dataclasses import dataclass
from typing import Any

import numpy as np

from .. import interrupts
from ..model.contacts import Contacts
from .admissible import energy, rows_in_depth
from .highs import _CORE, general, run
from .mechanism import DROP_TOL, KEEP_RATE, STANDS, Kinematics, Mechanism, motion

GAP = 1e-7  # the two bounds of the first LP meet: relative to its optimum (HiGHS: 1e-7),
ABS_GAP = 1e-13  # or absolutely (per the pile's weight; lp calls a rate above -1e-9 standing)
POLISH_ABOVE = 1e-13  # lam0 leaving more unbalanced (per the pile's weight) is polished
LEAST_GAP = 1e-7  # the second LP's (a sum of speeds, order 1; HiGHS's own tolerance is 1e-7)
ROUNDS = 6  # growths of W before the whole pile's LPs decide
OVER_MAX = 16  # what rests on the pulled blocks joins W from the start up to this many blocks
LEAK_TOL = 1e-9  # a row the lower LP's motion violates by more leaks
_INF = float("inf")


@dataclass(frozen=True)
class _Region:
    """W and the rows of its two LPs."""

    comps: np.ndarray  # their velocity components
    inner: Any  # rows among W and the ground (sparse, rows x comps)
    outer: Any  # rows between W and the rest
    rows: np.ndarray  # `outer`'s row indices in the whole pile's rows
    cost: np.ndarray  # c on W
    priced: np.ndarray  # c + B' lam0: the rest's contacts as the forces lam0 gives them
    residual: float  # the sum of |c + A' lam0| over the alive blocks outside W


class LocalKinematics:
    """`mechanism.Kinematics` for a big pile in depth, asked near the pull (module docstring)."""

    def __init__(self, con: Contacts, mu: float, side_mu: float = 0.0, delta: float = 0.0,
                 blocks: frozenset[str] | None = None):  # fmt: skip
        from scipy import sparse

        self.rel, self._reading = con, (mu, side_mu, delta, blocks)
        chosen = tuple(b for b in con.names if blocks is None or b in blocks)
        rows = rows_in_depth(con, chosen, mu, side_mu, delta)
        self.blocks, self.scale, self._dof, self._up = rows.blocks, rows.scale, rows.dof, rows.up
        self._a = sparse.csr_array(rows.a)
        self._bodies = rows.bodies()
        self._total = sum(con.mass[b] for b in self.blocks)
        # side rows: no lies_on patch joins their bodies (a row is (lower, upper), a patch is
        # keyed (upper, lower))
        self._side = np.array([(b, a) not in con.patch for a, b in rows.pairs], dtype=float)
        index = {b: i for i, b in enumerate(self.blocks)}
        self._below = [[index[x] for x in con.lies_on[b] if x in index] for b in self.blocks]
        self._above = [[index[x] for x in con.lies_under[b] if x in index] for b in self.blocks]
        self._neighbours: list[set[int]] = [set() for _ in self.blocks]
        for a, b in self._bodies:
            if a >= 0 and b >= 0:
                self._neighbours[a].add(b)
                self._neighbours[b].add(a)
        self._full: Kinematics | None = None
        self.handed_back = 0  # queries the whole pile's LPs answered (bench/local_check.py)
        self._seconds = 0.0
        self.reweigh(dict(con.mass))

    @property
    def solver_seconds(self) -> float:
        """Inside HiGHS's run(), summed (the whole pile's LPs too, once built)."""
        return self._seconds + (self._full.solver_seconds if self._full else 0.0)

    def reweigh(self, mass: dict[str, float]) -> None:
        """`Kinematics.reweigh`: new weights; the intact pile's equilibrium under them is
        solved when a query first needs it (lp-sampled reweighs every model it builds)."""
        self.mass = dict(mass)
        self._cost = energy(self.blocks, self._dof, self._up, mass, self._total)
        self._weighed = False
        if self._full is not None:
            self._full.reweigh(mass)

    def _equilibrium(self) -> None:
        """lam0, and what it leaves unbalanced on each block; None when the intact pile has no
        equilibrium (every query then goes to the whole pile's LPs)."""
        self._weighed = True
        m = self._a.shape[0]
        h = general(self._side, np.zeros(m), np.full(m, _INF), self._a.T.tocsc(),
                    -self._cost, -self._cost)  # fmt: skip
        h.setOptionValue("solver", "ipm")
        h.setOptionValue("run_crossover", "off")
        start = time.perf_counter()
        with interrupts.deferred():  # Ctrl-C or SIGTERM stops the solve, then is raised
            h.run()
        self._seconds += time.perf_counter() - start
        self._forces: np.ndarray | None = None
        if h.getModelStatus() != _CORE[0].HighsModelStatus.kOptimal:
            return
        forces = np.maximum(np.asarray(h.getSolution().col_value), 0.0)
        residual = self._cost + self._a.T @ forces  # per component
        if np.abs(residual).sum() > POLISH_ABOVE:  # the IPM's 1e-11: one least-squares step
            from scipy.sparse.linalg import lsqr

            step = lsqr(self._a.T, -residual, atol=1e-15, btol=1e-15, iter_lim=100)[0]
            polished = np.maximum(forces + step, 0.0)
            left = self._cost + self._a.T @ polished
            if np.abs(left).sum() < np.abs(residual).sum():
                forces, residual = polished, left
        self._forces, self._unbalanced = forces, np.abs(residual)

    def collapse(self, alive: frozenset[str]) -> Mechanism:
        """The collapse mechanism of the blocks `alive`, or STANDS (`Kinematics.collapse`)."""
        weight = sum(self.mass[b] for b in self.blocks if b in alive)
        if not weight:
            return STANDS
        present = np.array([b in alive for b in self.blocks] + [True])  # [-1]: the ground
        if not self._weighed:
            self._equilibrium()
        found = self._near(present, weight) if self._forces is not None else None
        if found is not None:
            return found
        self.handed_back += 1
        return self._whole().collapse(alive)

    def _whole(self) -> Kinematics:
        if self._full is None:
            self._full = Kinematics(self.rel, *self._reading)
            if self.mass != dict(self.rel.mass):
                self._full.reweigh(self.mass)
        return self._full

    def _near(self, present: np.ndarray, weight: float) -> Mechanism | None:
        """The answer proved on a neighbourhood of the pulled blocks, or None."""
        removed = set(np.flatnonzero(~present[:-1]).tolist())
        per_weight = self._total / weight  # the LPs' optima are per the whole pile's weight
        if not removed:  # the intact pile: lam0 holds it
            return STANDS if self._unbalanced.sum() * per_weight <= DROP_TOL else None
        on = present[self._bodies].all(axis=1)  # the rows still there
        w: set[int] | None = self._start(removed)
        region = upper_region = None
        upper = 0.0
        for _ in range(ROUNDS):
            if w is None:
                return None
            region = self._region(w, on, present)
            low, x = self._drop(region.inner, region.priced)
            if (low - region.residual) * per_weight >= -DROP_TOL:
                return STANDS
            if upper_region is None:  # held still outside W: the bound from above
                upper_region = region
                upper, _ = self._drop(_stacked(region), region.cost)
            if upper - (low - region.residual) <= max(GAP * -upper, ABS_GAP):
                break
            w = self._grow(w, region, x, removed)
        else:
            return None
        assert upper_region is not None and region is not None
        rho = upper * KEEP_RATE
        least, motion_x, _ = self._least(_stacked(upper_region), upper_region.cost, rho)
        for _ in range(ROUNDS):
            low, x, mu = self._least(region.inner, region.priced, rho)
            low -= self._leftover(region, present, mu)
            if least - low <= LEAST_GAP * least:
                return self._mechanism(upper_region, motion_x, upper * per_weight)
            w = self._grow(w, region, x, removed)
            if w is None:
                return None
            region = self._region(w, on, present)
        return None

    def _start(self, removed: set[int]) -> set[int] | None:
        """W's first blocks: the pulled blocks' neighbours and theirs, what is under them and
        what rests on them (what falls is mostly above a pull: a straight wall's column)."""
        near: set[int] = set()
        for b in removed:
            near |= self._neighbours[b]
        for b in list(near):
            near |= self._neighbours[b]
        under = _closure(removed, self._below)
        over = _closure(removed, self._above)
        if len(over) > OVER_MAX:  # a bonded wall's pyramid: grown to instead, as needed
            over = set()
        return self._bounded((near | under | over) - removed)

    def _bounded(self, w: set[int]) -> set[int] | None:
        return w if 0 < len(w) <= len(self.blocks) // 2 else None

    def _grow(self, w: set[int], region: _Region, x: np.ndarray, removed: set[int]
              ) -> set[int] | None:  # fmt: skip
        """W with the blocks at the contacts the lower LP's motion x leaks through (opens
        against a force of lam0, or closes), or with a ring of neighbours."""
        assert self._forces is not None
        moved = region.outer @ x
        force = self._forces[region.rows]
        leaks = region.rows[(moved > LEAK_TOL) | ((force > 0) & (moved < -LEAK_TOL))]
        new = set(self._bodies[leaks].ravel().tolist()) - {-1} - removed - w
        if not new:
            new = {x for b in w for x in self._neighbours[b]} - removed - w
        return self._bounded(w | new) if new else None

    def _region(self, w: set[int], on: np.ndarray, present: np.ndarray) -> _Region:
        assert self._forces is not None
        inside = np.zeros(len(self.blocks) + 1, bool)
        inside[sorted(w)] = True
        grounded = inside.copy()
        grounded[-1] = True
        both = grounded[self._bodies].all(axis=1)
        touches = inside[self._bodies].any(axis=1)
        inner_rows = np.flatnonzero(on & both)
        outer_rows = np.flatnonzero(on & touches & ~both)
        blocks = np.flatnonzero(inside[:-1])
        comps = (self._dof * blocks[:, None] + np.arange(self._dof)).ravel()
        inner, outer = self._a[inner_rows][:, comps], self._a[outer_rows][:, comps]
        cost = self._cost[comps]
        rest = present[:-1] & ~inside[:-1]
        residual = float(self._unbalanced.reshape(-1, self._dof)[rest].sum())
        return _Region(comps, inner, outer, outer_rows, cost,
                       cost + outer.T @ self._forces[outer_rows], residual)  # fmt: skip

    def _leftover(self, region: _Region, present: np.ndarray, mu: float) -> float:
        """What the second LP's dual loses outside W with mu lam0 there: each component's
        |mu (c + A' lam0)| beyond 1."""
        rest = np.repeat(present[:-1], self._dof)
        rest[region.comps] = False
        return float(np.maximum(mu * self._unbalanced[rest] - 1.0, 0.0).sum())

    def _drop(self, a: Any, cost: np.ndarray) -> tuple[float, np.ndarray]:
        """min c.x over a x <= 0, |x| <= 1: its optimum and x, solved as its dual (forces.py:
        a basis of a row per velocity component, not per admissibility row; 3-4x faster here)."""
        at, n, m = _columns(a)
        h = general(np.concatenate([np.zeros(m), np.ones(2 * n)]), np.zeros(m + 2 * n),
                    np.full(m + 2 * n, _INF), _balance(at, n), -cost, -cost)  # fmt: skip
        _steady(h)
        self._seconds += run(h, "local mechanism LP")
        return -float(h.getInfo().objective_function_value), np.asarray(h.getSolution().row_dual)

    def _least(self, a: Any, cost: np.ndarray, rho: float) -> tuple[float, np.ndarray, float]:
        """The second LP on W: its optimum, x, and its rate row's dual. x = p - q with p, q in
        [0, 1] (twice the columns, none of the 2n rows |x| <= u takes: twice as fast here)."""
        from scipy import sparse

        n, m = len(cost), a.shape[0]
        rows = sparse.vstack(
            [sparse.hstack([a, -a]), sparse.csr_array(np.concatenate([cost, -cost])[None, :])]
        ).tocsr()
        h = general(np.ones(2 * n), np.zeros(2 * n), np.ones(2 * n), rows,
                    np.full(m + 1, -_INF), np.concatenate([np.zeros(m), [rho]]))  # fmt: skip
        self._seconds += run(h, "local least-motion LP")
        solution = h.getSolution()
        x = np.asarray(solution.col_value)
        mu = -float(solution.row_dual[m])  # HiGHS: <= 0 on an active upper bound of a minimum
        return float(h.getInfo().objective_function_value), x[:n] - x[n:], mu

    def _mechanism(self, region: _Region, x: np.ndarray, rate: float) -> Mechanism:
        full = np.zeros(self._a.shape[1])
        full[region.comps] = x
        return motion(self.rel, self.blocks, self._dof, self.scale, full, rate)


def _columns(a: Any) -> tuple[Any, int, int]:
    """a' (components x rows, by columns) and its shape."""
    from scipy import sparse

    at = sparse.csc_array(a).T.tocsc()
    return at, at.shape[0], at.shape[1]


def _eye(n: int) -> Any:
    from scipy import sparse

    return sparse.eye_array(n, format="csc")


def _balance(at: Any, n: int) -> Any:
    """[a' | -I | I]: each component's balance, a' lam - s+ + s-."""
    from scipy import sparse

    return sparse.hstack([at, -_eye(n), _eye(n)]).tocsc()


def _steady(h: Any) -> None:
    """Devex pricing: with HiGHS's default (its choice among them) one of the bench wall's
    local LPs took 4 631 dual simplex iterations where these take 450."""
    h.setOptionValue("simplex_dual_edge_weight_strategy", 1)


def _closure(start: set[int], step: list[list[int]]) -> set[int]:
    """`start` and every block reached from it by `step` (what each lies on, or under)."""
    reached, frontier = set(start), set(start)
    while frontier:
        frontier = {x for b in frontier for x in step[b]} - reached
        reached |= frontier
    return reached


def _stacked(region: _Region) -> Any:
    """The upper LP's rows: W's own and those to the rest (which stays still)."""
    from scipy import sparse

    return sparse.vstack([region.inner, region.outer]).tocsr()
