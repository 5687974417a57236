"""lp in depth solved in its force form: `mechanism.Kinematics`' two LPs handed to HiGHS as
their duals, for the same answers in a fraction of the time.

A pile in depth has 32 admissibility rows per contact patch (4 corners x 8 facets) and 6
velocity components per block: 992 rows for 180 columns on a 30-carton wall, 41 856 for 1 440
on one of 240. The simplex on the velocity LP carries every one of those rows in its basis. The
dual has a row per velocity component instead (each block's balance of force and moment) and
a column per admissibility row (a force along one edge of the friction pyramid, at one
corner), so its basis is 6 rows per block. LP duality gives the same optimum, and the motion is
read off the duals of the balance rows (x is them, with HiGHS's sign; tested: the motion
drops the pile at the LP's rate).

With A x <= 0 the admissibility rows, c the weights (c.x the potential-energy rate), u_j 1 for a
component of an alive block and 0 for a removed one:

- "drop", the first LP: min_x c.x over A x <= 0, |x_j| <= u_j. Its dual:
  min_{lam >= 0} sum_j u_j |c_j + (A' lam)_j|, the weight the contact forces leave unbalanced
  (with r = s+ - s-, both >= 0). The two optima are each other's negatives.
- "least", the second: min sum |x_j| over the same and c.x <= rho (the rate kept). Its dual:
  min_{lam, m >= 0} m rho + sum_j u_j max(0, |r_j| - 1), r = A' lam + m c (with r = t + s+ - s-,
  t in [-1, 1]).

A removed block's balance rows cost nothing (u_j = 0) and a force on it is held at 0. Every
query starts from the intact pile's optimal bases, as in `Kinematics`.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

import numpy as np

from ..model.contacts import Contacts
from .admissible import energy, rows_in_depth
from .highs import general, run

if TYPE_CHECKING:
    from .mechanism import Mechanism

_INF = float("inf")


class ForceKinematics:
    """`mechanism.Kinematics` for a pile in depth, in the force form (module docstring)."""

    def __init__(self, con: Contacts, mu: float, side_mu: float = 0.0, delta: float = 0.0,
                 blocks: frozenset[str] | None = None):  # fmt: skip
        from scipy import sparse

        self.rel = con
        chosen = tuple(b for b in con.names if blocks is None or b in blocks)
        rows = rows_in_depth(con, chosen, mu, side_mu, delta)
        self.blocks, self.scale, self._dof, self._up = rows.blocks, rows.scale, rows.dof, rows.up
        self.mass = dict(con.mass)
        at = sparse.csc_array(rows.a).T.tocsc()  # (n components, m rows)
        n, m = at.shape
        self._n, self._m = n, m
        self._total = sum(con.mass[b] for b in self.blocks)
        c = energy(self.blocks, rows.dof, rows.up, con.mass, self._total)
        eye = sparse.eye_array(n, format="csc")
        zeros, ones, inf = np.zeros, np.ones, np.full
        # drop: columns lam (m), s+ (n), s- (n); rows A' lam - s+ + s- = -c
        self._drop = general(
            np.concatenate([zeros(m), ones(2 * n)]), zeros(m + 2 * n), inf(m + 2 * n, _INF),
            sparse.hstack([at, -eye, eye]), -c, -c)  # fmt: skip
        # least: columns lam (m), mu (1), t (n), s+, s- (n each); A' lam + mu c - t - s+ + s- = 0
        self._least = general(
            np.concatenate([zeros(m + 1 + n), ones(2 * n)]),
            np.concatenate([zeros(m + 1), -ones(n), zeros(2 * n)]),
            np.concatenate([inf(m + 1, _INF), ones(n), inf(2 * n, _INF)]),
            sparse.hstack([at, sparse.csc_array(c[:, None]), -eye, -eye, eye]), zeros(n), zeros(n),
        )  # fmt: skip
        self._bodies = rows.bodies()
        self.solver_seconds = 0.0
        every = np.ones(len(self.blocks) + 1, bool)
        self._basis = {id(h): self._start(h, every) for h in (self._drop, self._least)}
        for h in (self._drop, self._least):
            # queries by the primal simplex: from the intact basis a query changes costs and
            # fixes some forces at 0, and then needs tens of iterations where the dual simplex
            # (which solves the intact pile far faster) needs hundreds
            h.setOptionValue("simplex_strategy", 4)

    def reweigh(self, mass: dict[str, float]) -> None:
        """`Kinematics.reweigh`: in this form the weights are the drop LP's right-hand side
        and the least LP's rate column."""
        c = energy(self.blocks, self._dof, self._up, mass, self._total)
        rows = np.arange(self._n, dtype=np.int32)
        self._drop.changeRowsBounds(self._n, rows, -c, -c)
        for row in rows[self._up :: self._dof]:
            self._least.changeCoeff(int(row), self._m, float(c[row]))
        self.mass = dict(mass)

    def collapse(self, alive: frozenset[str]) -> Mechanism:
        """The collapse mechanism of the blocks `alive`, or STANDS (`Kinematics.collapse`)."""
        from .mechanism import DROP_TOL, KEEP_RATE, STANDS

        weight = sum(self.mass[b] for b in self.blocks if b in alive)
        if not weight:
            return STANDS
        present = np.array([b in alive for b in self.blocks] + [True])  # [-1]: the ground
        unbalanced = self._solve(self._drop, present)
        drop = -unbalanced  # the first LP's optimum, per the whole pile's weight
        rate = drop * self._total / weight
        if rate >= -DROP_TOL:
            return STANDS
        x = self._solve(self._least, present, rho=drop * KEEP_RATE, values=True)
        from .mechanism import motion

        return motion(self.rel, self.blocks, self._dof, self.scale, x, rate)

    def _bound(self, h: Any, present: np.ndarray, rho: float) -> None:
        n, m = self._n, self._m
        on = np.repeat(present[:-1], self._dof).astype(float)
        force = np.where(present[self._bodies].all(axis=1), _INF, 0.0)
        h.changeColsBounds(m, np.arange(m, dtype=np.int32), np.zeros(m), force)
        first = m if h is self._drop else m + 1 + n
        h.changeColsCost(2 * n, np.arange(first, first + 2 * n, dtype=np.int32),
                         np.concatenate([on, on]))  # fmt: skip
        if h is self._least:
            h.changeColsCost(1, np.array([m], dtype=np.int32), np.array([rho]))

    def _start(self, h: Any, present: np.ndarray) -> Any:
        self._bound(h, present, 0.0)
        h.clearSolver()
        self._run(h, False)
        return h.getBasis()

    def _solve(self, h: Any, present: np.ndarray, rho: float = 0.0, values: bool = False
               ) -> Any:  # fmt: skip
        self._bound(h, present, rho)
        h.setBasis(self._basis[id(h)])
        return self._run(h, values)

    def _run(self, h: Any, values: bool) -> Any:
        self.solver_seconds += run(h, "force LP")
        if values:
            return np.asarray(h.getSolution().row_dual)
        return float(h.getInfo().objective_function_value)
