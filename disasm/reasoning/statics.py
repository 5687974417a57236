"""Rigid-block statics (Blum, Griffith & Neumann 1970, the method the paper cites): the contact
interfaces both `lp` readings share, and `lp-maxset`, the first reading of what falls.

`lp` (`mechanism.py`) answers "does the pile stand?" with the same statics and takes what falls
from the collapse mechanism. `lp-maxset` asks instead: which blocks can no longer be held in
equilibrium by any admissible set of contact forces? The blocks outside the *maximal stable
subset* U of the pile: a set is
stable when its blocks balance under gravity with compressive, Coulomb-bounded forces at their
contacts with each other and the ground. Stable sets are closed under union (set the forces
between them to zero), so U is unique and the blocks that fall are exactly the rest. U is found
by one small mixed-integer program, not by peeling blocks off one at a time.

Formulation (all from the same bitmap relations QS reads, docs/algorithms.md "lp"):
- interfaces: every lies_on(upper, lower) border is a horizontal segment at the upper block's
  bottom, with friction mu (the scene's); every side contact (`Relations.beside`) is a vertical
  segment at the seam, frictionless by default (side friction lets the program "wedge" a block
  between neighbours with unbounded squeeze, a known artefact of the method);
- at each end of a segment, a normal force lam >= 0 and friction phi+ - phi- with
  phi+ + phi- <= mu lam: in 2D that *is* the Coulomb cone, no linearisation;
- per alive block i, three equilibrium rows (Fx, Fz, torque about its mass centre), with the
  weight z_i m_i g; z_i is 1 when i stays, 0 when it falls;
- lam <= M z for both blocks of an interface: a fallen block neither gives nor takes force;
- maximise sum z_i. Lengths are scaled by the pile's size and masses by its total, so M (in
  units of the pile's weight) and the solver's tolerances mean the same on every pile.
After solving, the equilibrium residual with z rounded is re-checked (1e-6 of the weight).

Statics says what *can* stand, not what will: with friction the program may hold a tipping
block through a frame of neighbours that compliant real contacts never load that way, and a
mass centre exactly over an edge is balanced on paper only. So `lp-maxset` asks for a
margin: every interface 1 mm shorter at both ends and half the scene's friction
(`MaxSetLP.robust`). The exact reading ships beside it as `lp-maxset-nominal`; a verdict the
two readings (or interfaces 1 mm longer) disagree on is *marginal*. docs/algorithms.md shows
the cases behind these choices.
"""

from __future__ import annotations

from collections import OrderedDict
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

import numpy as np

from ..model.contacts import Contacts
from ..model.relations import Pile, Relations
from ..model.scene import GROUND

if TYPE_CHECKING:  # scipy loads on the first query: `disasm plan` with qs starts without it
    from scipy.optimize import LinearConstraint

MARGIN_M = 1e-3  # the interfaces' margin: one pixel at 1000 px/m, where it was chosen
RESIDUAL_TOL = 1e-6  # of the pile's weight: what the post-check accepts
DEFAULT_BIG_M = 10.0  # force cap per contact end, in units of the pile's weight


@dataclass(frozen=True)
class Interface:
    """A contact segment between `a` (below or left) and `b` (above or right), metres."""

    a: str  # may be GROUND
    b: str
    ends: tuple[tuple[float, float], tuple[float, float]]  # (x, z) of both ends
    normal: tuple[float, float]  # unit, pointing from a into b
    mu: float


@dataclass(frozen=True)
class StaticsResult:
    """One query: what falls, how sure, and how well the solution balances."""

    falls: frozenset[str]
    marginal: bool
    residual: float  # max equilibrium residual, in units of the pile's weight
    status: str  # "stable" (nothing falls), "solved" (MILP), or the solver's message


def interfaces(
    rel: Relations, alive: frozenset[str], mu: float, side_mu: float = 0.0
) -> list[Interface]:
    """The contact segments among `alive` blocks and the ground, in a fixed order."""
    out: list[Interface] = []
    for (upper, lower), (left, right) in rel.border.items():
        if upper in alive and (lower == GROUND or lower in alive):
            bottom = rel.height[upper][0]
            out.append(Interface(lower, upper, ((left, bottom), (right, bottom)), (0.0, 1.0), mu))
    for (west, east), (low, high) in rel.beside.items():
        if west in alive and east in alive:
            x = (rel.extent[west][1] + rel.extent[east][0]) / 2
            out.append(Interface(west, east, ((x, low), (x, high)), (1.0, 0.0), side_mu))
    return out


def _resized(face: Interface, delta: float) -> Interface:
    """The segment lengthened by delta at each end (shortened when delta < 0, never reversed)."""
    (x0, z0), (x1, z1) = face.ends
    length = float(np.hypot(x1 - x0, z1 - z0))
    if length == 0.0:
        return face
    grow = max(delta, -length / 2)
    ux, uz = (x1 - x0) / length, (z1 - z0) / length
    ends = ((x0 - grow * ux, z0 - grow * uz), (x1 + grow * ux, z1 + grow * uz))
    return Interface(face.a, face.b, ends, face.normal, face.mu)


@dataclass(frozen=True)
class _Program:
    """The MILP's matrices for one set of interfaces (nondimensional)."""

    c: np.ndarray
    eq: LinearConstraint
    ub: LinearConstraint | None
    integrality: np.ndarray
    blocks: tuple[str, ...]
    n_force: int


class _Sparse:
    """Entries of a sparse matrix, row by row."""

    def __init__(self) -> None:
        self.rows: list[int] = []
        self.cols: list[int] = []
        self.vals: list[float] = []
        self.n_rows = 0

    def add(self, row: int, col: int, value: float) -> None:
        self.rows.append(row)
        self.cols.append(col)
        self.vals.append(value)

    def new_row(self, entries: list[tuple[int, float]]) -> None:
        for col, value in entries:
            self.add(self.n_rows, col, value)
        self.n_rows += 1

    def matrix(self, n_rows: int, n_cols: int) -> Any:  # a scipy sparse array
        from scipy.sparse import coo_array

        # 32-bit indices, even for a matrix with no entries (a block alone on the ground): SciPy
        # 1.11-1.12 gave those 64-bit ones, which their HiGHS wrapper rejects (make test-matrix)
        index = np.int32
        rows, cols = np.asarray(self.rows, index), np.asarray(self.cols, index)
        matrix = coo_array((np.asarray(self.vals, float), (rows, cols)), shape=(n_rows, n_cols))
        return matrix.tocsr()


_End = tuple[Interface, tuple[float, float], int, int]  # face, end point, lam column, phi column


def _layout(faces: list[Interface]) -> tuple[list[_End], int]:
    """A column for lam at each segment end, and two (phi+, phi-) after it where mu > 0."""
    ends: list[_End] = []
    col = 0
    for f in faces:
        for end in f.ends:
            ends.append((f, end, col, col + 1 if f.mu > 0 else -1))
            col += 3 if f.mu > 0 else 1
    return ends, col


def _scale(rel: Relations, blocks: tuple[str, ...], faces: list[Interface]) -> float:
    """The pile's size, so that lengths are nondimensional."""
    xs = [x for f in faces for x, _ in f.ends] + [rel.extent[b][k] for b in blocks for k in (0, 1)]
    zs = [z for f in faces for _, z in f.ends] + [rel.height[b][k] for b in blocks for k in (0, 1)]
    return max(max(xs) - min(xs), max(zs) - min(zs), 1e-9)


def _balance(rel: Relations, blocks: tuple[str, ...], ends: list[_End], scale: float,
             n_force: int) -> _Sparse:  # fmt: skip
    """Three rows per block: Fx = 0, Fz - z m = 0, torque about its mass centre = 0."""
    index = {b: i for i, b in enumerate(blocks)}
    eq = _Sparse()
    for f, (px, pz), lam, phi in ends:
        (nx, nz), (tx, tz) = f.normal, (-f.normal[1], f.normal[0])
        forces = [(lam, (nx, nz))] + ([(phi, (tx, tz)), (phi + 1, (-tx, -tz))] if phi >= 0 else [])
        for body, sign in ((f.b, 1.0), (f.a, -1.0)):  # the force on b, its reaction on a
            if body == GROUND:
                continue
            dx = (px - rel.centre[body]) / scale
            dz = (pz - rel.centre_z[body]) / scale
            for col, (fx, fz) in forces:
                for k, v in enumerate((fx, fz, dx * fz - dz * fx)):  # (p - c) x F
                    if v:
                        eq.add(3 * index[body] + k, col, sign * v)
    total = sum(rel.mass[b] for b in blocks)
    for i, b in enumerate(blocks):  # the supports carry z_b m_b g
        eq.add(3 * i + 1, n_force + i, -rel.mass[b] / total)
    return eq


def _limits(blocks: tuple[str, ...], ends: list[_End], big_m: float, n_force: int) -> _Sparse:
    """phi+ + phi- <= mu lam (Coulomb), and lam <= M z on both sides (fallen blocks carry
    nothing)."""
    z_col = {b: n_force + i for i, b in enumerate(blocks)}
    ub = _Sparse()
    for f, _, lam, phi in ends:
        if phi >= 0:
            ub.new_row([(phi, 1.0), (phi + 1, 1.0), (lam, -f.mu)])
        for body in (f.a, f.b):
            if body != GROUND:
                ub.new_row([(lam, 1.0), (z_col[body], -big_m)])
    return ub


def _program(
    rel: Relations, blocks: tuple[str, ...], faces: list[Interface], big_m: float
) -> _Program:
    from scipy.optimize import LinearConstraint

    ends, n_force = _layout(faces)
    n = n_force + len(blocks)
    eq = _balance(rel, blocks, ends, _scale(rel, blocks, faces), n_force)
    ub = _limits(blocks, ends, big_m, n_force)
    c = np.zeros(n)
    c[n_force:] = -1.0  # maximise the blocks that stay
    integrality = np.zeros(n)
    integrality[n_force:] = 1
    return _Program(
        c, LinearConstraint(eq.matrix(3 * len(blocks), n), 0.0, 0.0),
        LinearConstraint(ub.matrix(ub.n_rows, n), -np.inf, 0.0) if ub.n_rows else None,
        integrality, blocks, n_force,
    )  # fmt: skip


def _solve(program: _Program, fixed_stay: bool) -> tuple[frozenset[str] | None, float, str]:
    """Solve; with fixed_stay, only ask whether everything can stay (an LP). None: infeasible."""
    from scipy.optimize import Bounds, milp

    n = len(program.c)
    lower = np.zeros(n)
    upper = np.full(n, np.inf)
    upper[program.n_force :] = 1.0
    if fixed_stay:
        lower[program.n_force :] = 1.0
    constraints = [program.eq] + ([program.ub] if program.ub is not None else [])
    # HiGHS's presolve has been seen to call a feasible MILP (z = 0 always is) infeasible; the
    # MILP is then solved again without it. An LP said infeasible goes on to the MILP anyway.
    for options in ({}, {"presolve": False}):
        res = milp(
            program.c,
            constraints=constraints,
            integrality=np.zeros(n) if fixed_stay else program.integrality,
            bounds=Bounds(lower, upper),
            options=options,
        )
        if res.x is not None or fixed_stay:
            break
    if res.x is None:  # infeasible
        return None, 0.0, res.message
    x = res.x.copy()
    stay = np.round(x[program.n_force :])
    x[program.n_force :] = stay
    residual = float(np.max(np.abs(program.eq.A @ x), initial=0.0))
    if program.ub is not None:  # milp has reported success while violating a bound
        residual = max(residual, float(np.max(program.ub.A @ x, initial=0.0)))
    falls = frozenset(b for b, s in zip(program.blocks, stay, strict=True) if s < 0.5)
    return falls, residual, "stable" if fixed_stay else "solved"


def equilibrium_exists(
    rel: Relations, alive: frozenset[str], mu: float, side_mu: float = 0.0,
    big_m: float = DEFAULT_BIG_M, delta: float = 0.0,
) -> bool:  # fmt: skip
    """Can every block of `alive` stay, held by admissible contact forces? (The LP.)"""
    blocks = tuple(b for b in rel.names if b in alive)
    if not blocks:
        return True
    faces = [_resized(f, delta) for f in interfaces(rel, alive, mu, side_mu)]
    return _solve(_program(rel, blocks, faces, big_m), fixed_stay=True)[0] is not None


def max_stable_falls(
    rel: Relations, alive: frozenset[str], mu: float, side_mu: float = 0.0,
    big_m: float = DEFAULT_BIG_M, delta: float = 0.0,
) -> tuple[frozenset[str], float, str]:  # fmt: skip
    """Blocks of `alive` outside the maximal stable subset, with residual and how it was found.

    mu is the friction at lies_on interfaces, side_mu at side contacts; delta lengthens (> 0)
    or shortens (< 0) every interface at both ends, in metres.
    """
    blocks = tuple(b for b in rel.names if b in alive)
    if not blocks:
        return frozenset(), 0.0, "stable"
    faces = [_resized(f, delta) for f in interfaces(rel, alive, mu, side_mu)]
    program = _program(rel, blocks, faces, big_m)
    falls, residual, status = _solve(program, fixed_stay=True)  # an LP: can everything stay?
    if falls is None:
        falls, residual, status = _solve(program, fixed_stay=False)
    if falls is None:  # cannot happen: everything falling is always feasible
        raise RuntimeError(f"statics program infeasible: {status}")
    if residual > RESIDUAL_TOL:
        raise RuntimeError(f"statics solution does not balance (residual {residual:.2g})")
    return falls, residual, status


@dataclass
class MaxSetLP:
    """The `lp-maxset` analyzers: the complement of the maximal stable subset after the pull.
    (A block may "fall" here while it rests wholly on one that stays, when without it that one
    would balance: the seesaw of docs/algorithms.md. `lp` reads the fall set correctly.)

    The verdict asks for stability with a margin (`robust`, the default): every interface
    shortened by `delta_m` at both ends and friction scaled by `friction_factor`. A block
    that stands only on a knife edge the bitmap cannot resolve, or only through friction taken
    to its last newton (a rigid "frame" that compliant real contacts do not form), counts as
    falling. `robust=False` reads the bitmap and the scene's friction exactly.
    """

    name: str = "lp-maxset"
    robust: bool = True
    friction_factor: float = 0.5  # the share of the scene's friction the verdict relies on
    delta_m: float = MARGIN_M  # interfaces shortened / lengthened by this much
    side_mu: float = 0.0  # friction at side contacts (0: no squeeze artefact)
    big_m: float = DEFAULT_BIG_M
    cache_size: int = 200_000
    _cache: OrderedDict = field(default_factory=OrderedDict, repr=False, compare=False)

    def falls(self, pile: Pile, block: str) -> frozenset[str]:
        return self._falls(pile, block, "robust" if self.robust else "exact")[0]

    def analyze(self, pile: Pile, block: str) -> StaticsResult:
        """The verdict, flagged marginal when the exact reading (or a pixel more of every
        interface) says otherwise."""
        falls = self.falls(pile, block)
        exact, residual, status = self._falls(pile, block, "exact")
        longer = self._falls(pile, block, "longer")[0]
        return StaticsResult(falls, {exact, longer} != {falls}, residual, status)

    def marginal(self, pile: Pile, block: str) -> bool:
        return self.analyze(pile, block).marginal

    def explain(self, pile: Pile, block: str) -> list[str]:
        r = self.analyze(pile, block)
        falls = ", ".join(pile.ordered(r.falls)) or "nothing"
        how = (f"interfaces {self.delta_m * 1000:g} mm shorter, half the friction" if self.robust
               else "the exact bitmap and friction")  # fmt: skip
        return [
            f"{self.name}: the largest set of blocks that can stand without {block} ({how})",
            f"falls: {falls}; {'marginal' if r.marginal else 'not marginal'} "
            f"(exact reading or {self.delta_m * 1000:g} mm longer interfaces "
            f"{'differ' if r.marginal else 'agree'}); "
            f"residual {r.residual:.1e} of the weight",
        ]

    def _falls(self, pile: Pile, block: str, kind: str) -> tuple[frozenset[str], float, str]:
        rel, alive = pile.flat, pile.present - {block}
        mu, delta = reading(rel, kind, self.friction_factor, self.delta_m)

        def solve() -> tuple[frozenset[str], float, str]:
            return max_stable_falls(rel, alive, mu, self.side_mu, self.big_m, delta)

        return memoised(self._cache, self.cache_size, rel, (alive, mu, delta), solve)


def reading(rel: Relations | Contacts, kind: str, friction_factor: float, delta_m: float
            ) -> tuple[float, float]:  # fmt: skip
    """(mu, delta) of one reading of the bitmap, for both lp analyzers: "robust" (the margin:
    friction scaled, interfaces `delta_m` shorter at both ends), "exact", or "longer" (the
    exact friction, interfaces `delta_m` longer: with "exact", what a marginal verdict is
    told from). The margin is a length, not a pixel count: it was chosen as one pixel of the
    1000 px/m bitmaps the benchmark reads, and one pixel of the camera's 400-600 px/m bitmap
    is twice that (on unload-benchmark pile s0_040 it stopped lp on a pile that comes apart
    cleanly; on C1-C3's perceived trials both give the same verdicts)."""
    step = delta_m
    return {"robust": (rel.friction * friction_factor, -step), "exact": (rel.friction, 0.0),
            "longer": (rel.friction, step)}[kind]  # fmt: skip


def memoised(cache: OrderedDict, size: int, rel: object, key: tuple, compute: Any) -> Any:
    """compute(), remembered per (rel, key) in `cache`, the least recently used dropped beyond
    `size`: PD asks for the same remaining set in many orders."""
    full = (id(rel), *key)
    hit = cache.get(full)
    if hit is not None and hit[0] is rel:  # an id can be reused once its object is gone
        cache.move_to_end(full)
        return hit[1]
    value = compute()
    cache[full] = (rel, value)
    if len(cache) > size:
        cache.popitem(last=False)
    return value
