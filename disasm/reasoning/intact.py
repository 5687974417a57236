"""Does the pile stand as given? (issue 33) Asked before any verdict: a pile that cannot stand
with nothing pulled makes every verdict meaningless (qs called a plank centred 20 cm past its
post's edge standing; lp said pulling a block that touches nothing drops the plank).

The judge is rigid-block statics in its most permissive reading: lp's collapse mechanism
(`mechanism.py`) with the contacts exactly as read, the scene's friction on every contact,
side contacts included. Where that finds no motion that lowers the pile, some set of contact
forces holds it; where it finds one, the blocks that move in it cannot stand.

That LP needs SciPy and HiGHS, which `disasm plan c2` with qs never loads (its cold start is
held to twice a bare `import numpy, yaml`), and on a wall of 1000 cartons it takes minutes. So
two proofs in NumPy come first, each an equilibrium of vertical, compressive forces (vertical
and torque balance; no horizontal force is needed, so no friction): where they balance every
block to RESIDUAL_TOL of its load, the pile stands.
- `carried_down`, in time linear in the pile's size: each block's load handed down from the
  top, spread over its footing as a rigid footing's linear pressure where that is nowhere in
  tension, else as forces at the footing's corners (a load beyond its middle third).
- `held_up`, for 2D piles of up to PROOF_MAX_BLOCKS blocks, where a load must be shared in
  another way (a counterweight): forces at both ends of every lies_on border, found at once by
  non-negative least squares (Lawson and Hanson's active set, `_nnls`).
Where neither proves it (a block held by a side contact, by friction, by a wedge), the LP
decides. On 200 drawn 2D piles and 100 drawn walls, every pile that stands but 6 of the 2D ones
is proved in NumPy; no proof was ever given for a pile the LP drops (tests/reasoning).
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
    if carried_down(rel) or held_up(rel):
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


def carried_down(rel: Relations | Contacts) -> bool:
    """Whether each block's load (its weight and what the blocks above hand down), spread over
    its footing as a linear pressure, is nowhere in tension (a rigid footing's rule): a proof
    that the pile stands, in time linear in its size (a 1000-carton wall in depth, where the
    least squares would be too big); False proves nothing."""
    loads = {b: [(rel.mass[b], _centre(rel, b))] for b in rel.names}
    for b in sorted(rel.names, key=lambda n: -_bottom(rel, n)):
        force = sum(f for f, _ in loads[b])
        at = np.sum([f * p for f, p in loads[b]], axis=0) / force
        footing = _footing(rel, b)
        shares = _footing_shares([shape for _, shape in footing], force, at)
        if shares is None:
            return False
        for (low, _), (share, point) in zip(footing, shares, strict=True):
            if low != GROUND and share > 0:
                loads[low].append((share, point))
    return True


def _centre(rel: Relations | Contacts, b: str) -> np.ndarray:
    """The block's mass centre on the ground plane: (x) in 2D, (x, y) in depth."""
    if isinstance(rel, Contacts):
        return np.array(rel.centre[b][:2])
    return np.array([rel.centre[b]])


def _bottom(rel: Relations | Contacts, b: str) -> float:
    return rel.box[b][4] if isinstance(rel, Contacts) else rel.height[b][0]


def _footing(rel: Relations | Contacts, b: str) -> list[tuple[str, tuple[float, ...]]]:
    """What b stands on and where: intervals (x0, x1) in 2D, rectangles (x0, x1, y0, y1) in
    depth."""
    if isinstance(rel, Contacts):
        return [(low, tuple(map(float, rel.patch[(b, low)]))) for low in rel.lies_on[b]]
    return [(low, tuple(map(float, rel.border[(b, low)]))) for low in rel.lies_on[b]]


def _footing_shares(parts: list[tuple[float, ...]], force: float, at: np.ndarray
                    ) -> list[tuple[float, np.ndarray]] | None:  # fmt: skip
    """Each part's share of `force` (acting at `at`) and where it acts: a linear pressure over
    the parts (intervals in 2D, rectangles in depth) where that is nowhere in tension, else
    forces at their corners (a load beyond a footing's middle third, as on a carton at a
    wall's end half over its support); None where no such forces balance it."""
    moments = [_moments(p) for p in parts]
    area = sum(m[0] for m in moments)
    if not parts or area <= 0:
        return None
    first, second = sum(m[1] for m in moments), sum(m[2] for m in moments)
    centroid = first / area
    inertia = second - area * np.outer(centroid, centroid)
    if abs(float(np.linalg.det(inertia))) > 1e-18 * area**2:
        beta = np.linalg.solve(inertia, force * (at - centroid))
        alpha = force / area
        lowest = min(alpha + float(beta @ (np.array(c) - centroid))
                     for part, m in zip(parts, moments, strict=True) if m[0] > 0
                     for c in _corners(part))  # fmt: skip
        if lowest >= -1e-12 * force:
            out = []
            for a, f, s in moments:
                share = alpha * a + float(beta @ (f - a * centroid))
                moment = alpha * f + s @ beta - f * float(centroid @ beta)
                out.append((share, moment / share if share > 0 else f / max(a, 1e-300)))
            return out
    return _corner_shares(parts, force, at)


def _corner_shares(parts: list[tuple[float, ...]], force: float, at: np.ndarray
                   ) -> list[tuple[float, np.ndarray]] | None:  # fmt: skip
    """Compressive forces at the parts' corners with resultant `force` at `at`, or None."""
    corners = [(k, np.array(c)) for k, part in enumerate(parts) for c in _corners(part)]
    a = np.array([[1.0, *c] for _, c in corners]).T
    b = force * np.array([1.0, *at])
    f = _nnls(a, b)
    if float(np.abs(a @ f - b).max()) > RESIDUAL_TOL * force:
        return None
    out = []
    for k in range(len(parts)):
        mine = [(fk, c) for (j, c), fk in zip(corners, f, strict=True) if j == k]
        share = sum(fk for fk, _ in mine)
        point = sum(fk * c for fk, c in mine) / share if share > 0 else mine[0][1]
        out.append((float(share), np.asarray(point)))
    return out


def _moments(part: tuple[float, ...]) -> tuple[float, np.ndarray, np.ndarray]:
    """Area, first and second moments (about the origin) of an interval or a rectangle."""
    if len(part) == 2:
        x0, x1 = part
        return x1 - x0, np.array([(x1**2 - x0**2) / 2]), np.array([[(x1**3 - x0**3) / 3]])
    x0, x1, y0, y1 = part
    lx, ly = x1 - x0, y1 - y0
    sx, sy = (x1**2 - x0**2) / 2, (y1**2 - y0**2) / 2
    qx, qy = (x1**3 - x0**3) / 3, (y1**3 - y0**3) / 3
    return lx * ly, np.array([sx * ly, sy * lx]), np.array([[qx * ly, sx * sy], [sx * sy, qy * lx]])


def _corners(part: tuple[float, ...]) -> list[tuple[float, ...]]:
    if len(part) == 2:
        return [(part[0],), (part[1],)]
    return [(x, y) for x in part[:2] for y in part[2:]]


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
