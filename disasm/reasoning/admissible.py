"""The admissible motions: the rows a contact puts on the velocities of the blocks it joins.

`lp`'s collapse mechanism (`mechanism.py`) is a motion that no contact forbids: at every point
p of a contact between a (below, behind or left) and b, the velocity of b relative to a,
dv = v_b(p) - v_a(p), must not close the contact, n.dv >= mu |t.dv| (associative Coulomb
friction: a contact slides only while it opens). Each point gives rows A x <= 0 of the LP.

- **In the plane** (a 2D pile, `flat_rows`): x = (vx, vz, wL) per block, the points are both
  ends of every contact segment, and the friction cone is two rows, exactly.
- **In depth** (`rows_in_depth`): x = (vx, vy, vz, wx L, wy L, wz L) per block, with
  v(p) = v + w x (p - c). The points are the four corners of every contact patch (the rectangle
  a lies_on pair or two side faces share; a velocity field linear over a convex patch is
  admissible on it when it is at its corners). Coulomb's circular cone is linearised as a
  pyramid of `FACETS` = 8 faces: the friction forces allowed are those inside the polygon
  inscribed in the circle mu |f_n|, so the rows are n.dv >= mu t_k.dv for its 8 directions
  t_k. Inscribed, because less friction allowed means more motions admitted: the pyramid never
  calls a pile standing that the cone would let fall; 8, because then the directions include
  both axes of the patch, so a motion in the x-z plane meets exactly the plane's two rows (a 2D
  pile read in depth gives the 2D answer for every planar mechanism), and the worst direction
  keeps cos(22.5 deg) = 92 % of the friction (4 facets keep 71 %).

The margin reading is the same in both: every segment or patch `delta` longer at both ends of
each of its spans (shorter when delta < 0, never reversed).
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np

from ..model.contacts import Contacts
from ..model.relations import Relations
from ..model.scene import GROUND
from .statics import Interface, _resized, _scale, interfaces

FACETS = 8  # faces of the friction pyramid in depth (module docstring)


@dataclass(frozen=True)
class Rows:
    """The admissibility rows A x <= 0 of one pile and reading, and what they are rows of."""

    blocks: tuple[str, ...]
    dof: int  # velocity components per block: (vx, vz, wL) in the plane, six in depth
    up: int  # which of them is the mass centre's vertical velocity
    a: Any  # rows x (dof * blocks), dense or sparse
    pairs: list[tuple[str, str]]  # each row's two bodies (below or behind first)
    scale: float  # the pile's size (m): lengths are in units of it

    def bodies(self) -> np.ndarray:
        """Each row's two bodies as indices into `blocks`, -1 for the ground: a query switches
        off the rows whose bodies are not all present."""
        index = {b: i for i, b in enumerate(self.blocks)}
        return np.array([[index.get(x, -1) for x in p] for p in self.pairs],
                        dtype=int).reshape(-1, 2)  # fmt: skip


def energy(blocks: tuple[str, ...], dof: int, up: int, mass: Mapping[str, float],
           total: float) -> np.ndarray:  # fmt: skip
    """The mechanism LPs' objective c: each block's share of the weight `total` on its
    vertical velocity (`up` of its `dof` components), so c.x is the rate the mass centre drops."""
    c = np.zeros(dof * len(blocks))
    c[up::dof] = [mass[b] / total for b in blocks]
    return c


def rows_of(rel: Relations | Contacts, blocks: tuple[str, ...], mu: float, side_mu: float,
            delta: float) -> Rows:  # fmt: skip
    """The rows of a pile, in the plane (`Relations`) or in depth (`Contacts`)."""
    if isinstance(rel, Relations):
        return flat_rows(rel, blocks, mu, side_mu, delta)
    return rows_in_depth(rel, blocks, mu, side_mu, delta)


def flat_rows(rel: Relations, blocks: tuple[str, ...], mu: float, side_mu: float, delta: float
               ) -> Rows:  # fmt: skip
    faces = [_resized(f, delta) for f in interfaces(rel, frozenset(blocks), mu, side_mu)]
    scale = _scale(rel, blocks, faces)
    a, pairs = _rows(rel, blocks, faces, scale)
    return Rows(blocks, 3, 1, a, pairs, scale)


def _rows(rel: Relations, blocks: tuple[str, ...], faces: list[Interface], scale: float
          ) -> tuple[np.ndarray, list[tuple[str, str]]]:  # fmt: skip
    """A_ub of the admissibility rows (A x <= 0), x = (vx, vz, wL) per block: per segment end,
    -n.dv + mu t.dv <= 0 and, with friction, -n.dv - mu t.dv <= 0; and each row's two bodies."""
    index = {b: i for i, b in enumerate(blocks)}
    n = 3 * len(blocks)
    ends = [(f, p) for f in faces for p in f.ends]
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
    pairs = [(f.a, f.b) for f, _ in ends]
    return rows, pairs + [p for p, rub in zip(pairs, rubbing, strict=True) if rub]


@dataclass(frozen=True)
class Patch:
    """A contact in depth: the rectangle where `a` (below, behind or left) meets `b`."""

    a: str  # may be GROUND
    b: str
    corners: np.ndarray  # (4, 3): x, y, z of its corners, metres
    normal: tuple[float, float, float]  # unit, from a into b
    mu: float


_TANGENTS = {  # two unit tangents of each normal, the first along the patch's first span
    (0.0, 0.0, 1.0): ((1.0, 0.0, 0.0), (0.0, 1.0, 0.0)),
    (1.0, 0.0, 0.0): ((0.0, 1.0, 0.0), (0.0, 0.0, 1.0)),
    (0.0, 1.0, 0.0): ((1.0, 0.0, 0.0), (0.0, 0.0, 1.0)),
}


def patches(con: Contacts, alive: frozenset[str], mu: float, side_mu: float, delta: float
            ) -> list[Patch]:  # fmt: skip
    """The contact rectangles among `alive` blocks and the ground, each grown by `delta`."""

    def corners(span0: tuple[float, float], span1: tuple[float, float], at: float, axis: int
                ) -> np.ndarray:  # fmt: skip
        (a0, a1), (b0, b1) = (_grown(span0, delta), _grown(span1, delta))
        plane = [(u, v) for u, v in ((a0, b0), (a1, b0), (a1, b1), (a0, b1))]
        return np.array([(at, u, v) if axis == 0 else (u, at, v) if axis == 1 else (u, v, at)
                         for u, v in plane])  # fmt: skip

    out: list[Patch] = []
    for (upper, lower), (x0, x1, y0, y1) in con.patch.items():
        if upper in alive and (lower == GROUND or lower in alive):
            bottom = con.box[upper][4]
            out.append(Patch(lower, upper, corners((x0, x1), (y0, y1), bottom, 2),
                             (0.0, 0.0, 1.0), mu))  # fmt: skip
    for (left, right), (y0, y1, z0, z1) in con.side_x.items():
        if left in alive and right in alive:
            seam = (con.box[left][1] + con.box[right][0]) / 2
            out.append(Patch(left, right, corners((y0, y1), (z0, z1), seam, 0),
                             (1.0, 0.0, 0.0), side_mu))  # fmt: skip
    for (front, back), (x0, x1, z0, z1) in con.side_y.items():
        if front in alive and back in alive:
            seam = (con.box[front][3] + con.box[back][2]) / 2
            out.append(Patch(front, back, corners((x0, x1), (z0, z1), seam, 1),
                             (0.0, 1.0, 0.0), side_mu))  # fmt: skip
    return out


def _grown(span: tuple[float, float], delta: float) -> tuple[float, float]:
    lo, hi = span
    grow = max(delta, -(hi - lo) / 2)
    return (lo - grow, hi + grow)


def _directions(face: Patch) -> np.ndarray:
    """The rows' directions d (d.dv <= 0): -n + mu t_k for the pyramid's facets, or -n."""
    n = np.array(face.normal)
    if face.mu <= 0:
        return -n[None, :]
    t1, t2 = (np.array(t) for t in _TANGENTS[face.normal])
    angles = 2 * np.pi * np.arange(FACETS) / FACETS
    # exact axes: cos and sin of multiples of 90 degrees are 0 and +-1, not 6e-17
    cos, sin = np.round(np.cos(angles), 15), np.round(np.sin(angles), 15)
    return -n[None, :] + face.mu * (cos[:, None] * t1 + sin[:, None] * t2)


def rows_in_depth(con: Contacts, blocks: tuple[str, ...], mu: float, side_mu: float,
                  delta: float) -> Rows:  # fmt: skip
    """The rows of a pile in depth (module docstring): per patch corner p and direction d,
    d.(v_b(p) - v_a(p)) <= 0, with d.v(p) = d.v + (r x d).(w L), r = (p - c) / L."""
    from scipy.sparse import coo_array

    index = {b: i for i, b in enumerate(blocks)}
    faces = patches(con, frozenset(blocks), mu, side_mu, delta)
    scale = _size(con, blocks, faces)
    rows, cols, vals, pairs = [], [], [], []
    r = 0
    for f in faces:
        d = _directions(f)
        for p in f.corners:
            for body, sign in ((f.b, 1.0), (f.a, -1.0)):
                if body == GROUND:
                    continue
                lever = (p - np.array(con.centre[body])) / scale
                coef = sign * np.hstack([d, np.cross(lever, d)])  # (directions, 6)
                k = 6 * index[body]
                rows.append(np.repeat(np.arange(r, r + len(d)), 6))
                cols.append(np.tile(np.arange(k, k + 6), len(d)))
                vals.append(coef.ravel())
            pairs += [(f.a, f.b)] * len(d)
            r += len(d)
    shape = (r, 6 * len(blocks))
    if not rows:
        return Rows(blocks, 6, 2, coo_array(shape), pairs, scale)
    a = coo_array((np.concatenate(vals), (np.concatenate(rows), np.concatenate(cols))), shape)
    return Rows(blocks, 6, 2, a, pairs, scale)


def _size(con: Contacts, blocks: tuple[str, ...], faces: list[Patch]) -> float:
    """The pile's size, so that lengths are nondimensional: its extent in x or z, as in the
    plane (`statics._scale`), so that a 2D pile read in depth weighs a spin against a motion
    as the plane does when the least motion is sought (the depth is left out: any size would
    do, and this one makes the two readings' least motions the same)."""
    points = [f.corners for f in faces] + [np.array(con.box[b]).reshape(3, 2).T for b in blocks]
    if not points:
        return 1e-9
    every = np.vstack(points)
    extent = every.max(axis=0) - every.min(axis=0)
    return max(float(extent[0]), float(extent[2]), 1e-9)
