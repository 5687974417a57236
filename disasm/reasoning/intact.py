"""Does the pile stand as given? (issue 33) Asked before any verdict: a pile that cannot stand
with nothing pulled makes every verdict meaningless (qs called a plank centred 20 cm past its
post's edge standing; lp said pulling a block that touches nothing drops the plank).

The judge is rigid-block statics in its most permissive reading: lp's collapse mechanism
(`mechanism.py`) with the contacts exactly as read, the scene's friction on every contact,
side contacts included. Where that finds no motion that lowers the pile, some set of contact
forces holds it; where it finds one, the blocks that move in it cannot stand.

That LP needs SciPy and HiGHS, which `disasm plan c2` with qs never loads (its cold start is
held to twice a bare `import numpy, yaml`). So a proof in NumPy comes first (`held_up`, for 2D
piles of up to PROOF_MAX_BLOCKS blocks): an equilibrium with vertical, compressive forces only,
one at each end of every lies_on border, found by non-negative least squares (Lawson and
Hanson's active set, `_nnls`). Where the weights balance to RESIDUAL_TOL of the pile's weight,
those forces hold every block (vertical and torque balance; no horizontal force is needed, so
no friction), and the pile stands. Where they do not (a block held by a side contact, friction
or a wedge), the proof says nothing and the LP decides.
"""

from __future__ import annotations

import numpy as np

from ..model.contacts import Contacts
from ..model.relations import Relations
from ..model.scene import GROUND

PROOF_MAX_BLOCKS = 60  # beyond, the dense least squares costs more than loading the LP
RESIDUAL_TOL = 1e-9  # of the pile's weight: what the vertical equilibrium must meet


def intact_falls(rel: Relations | Contacts) -> frozenset[str]:
    """The blocks that cannot stand with nothing pulled (empty: the pile stands)."""
    if held_up(rel):
        return frozenset()
    from .mechanism import collapse

    return collapse(rel, frozenset(rel.names), rel.friction, rel.friction, 0.0).falls


def held_up(rel: Relations | Contacts) -> bool:
    """Whether vertical compressive forces at the ends of the lies_on borders balance every
    block (module docstring): True is a proof that the pile stands; False proves nothing."""
    if isinstance(rel, Contacts) or not rel.names or len(rel.names) > PROOF_MAX_BLOCKS:
        return False
    index = {b: i for i, b in enumerate(rel.names)}
    left = min(rel.extent[b][0] for b in rel.names)
    size = max(max(rel.extent[b][1] for b in rel.names) - left, 1e-9)
    total = sum(rel.mass.values())
    weight = np.zeros(2 * len(index))  # per block: its weight, then its moment about `left`
    for b, i in index.items():
        weight[2 * i] = rel.mass[b] / total
        weight[2 * i + 1] = weight[2 * i] * (rel.centre[b] - left) / size
    columns = []
    for (upper, lower), ends in rel.border.items():
        for x in ends:
            col = np.zeros(2 * len(index))
            arm = (x - left) / size
            col[2 * index[upper]], col[2 * index[upper] + 1] = 1.0, arm  # pushes the upper up
            if lower != GROUND:
                col[2 * index[lower]], col[2 * index[lower] + 1] = -1.0, -arm
            columns.append(col)
    if not columns:
        return False
    a = np.array(columns).T
    force = _nnls(a, weight)
    return float(np.abs(a @ force - weight).max()) <= RESIDUAL_TOL


def _nnls(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """min |a x - b| over x >= 0 (Lawson and Hanson 1974, the active-set method), dense."""
    n = a.shape[1]
    x, passive = np.zeros(n), np.zeros(n, dtype=bool)
    tol = 1e-12 * max(1.0, float(np.abs(a).max()) * n)
    for _ in range(3 * n):
        grad = a.T @ (b - a @ x)
        if passive.all() or grad[~passive].max() <= tol:
            break
        passive[int(np.argmax(np.where(passive, -np.inf, grad)))] = True
        for _ in range(3 * n):
            z = np.zeros(n)
            z[passive] = np.linalg.lstsq(a[:, passive], b, rcond=None)[0]
            if (z[passive] > tol).all():
                break
            gone = passive & (z <= tol)
            step = float(np.min(x[gone] / (x[gone] - z[gone] + 1e-300)))
            x = x + step * (z - x)
            passive &= x > tol
        x = np.where(passive, z, 0.0)
    return x
