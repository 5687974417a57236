"""`lp-robust`: a pull is safe only if the pile stands for every mass in the blocks' ranges
(issue 26), and what falls is what falls for the worst masses found, reported as a witness.

`lp`'s collapse mechanism (`mechanism.py`) is a motion x that no contact forbids (A x <= 0,
|x| <= 1) with a negative potential-energy rate sum_i m_i vz_i. For a fixed motion the rate
is linear in the masses, so the worst masses in the box prod [lo_i, hi_i] are a corner: hi on
a block that sinks, lo on one that rises. The pile stands for every mass in the box exactly
when

    min over admissible x of  f(x) = sum_i min(lo_i vz_i, hi_i vz_i)  is 0.

f is concave, so this is no LP, and the answer is found by branch and bound on the blocks'
corners (`worst_corner`), every node an LP of lp's rows (`CornerLP`):
- a block that cannot sink in any admissible motion (an LP: min vz_i = 0) is light in its worst
  corner; only the others are branched on, each either heavy (vz_i <= 0) or light (vz_i >= 0);
- at a node, a block not yet branched on has its term replaced by the chord of min(lo v, hi v)
  over v in [a_i, 1] (a_i its least vz_i), the tightest convex bound below it: the node's LP
  is a lower bound on f over the node, and a node whose bound is >= -DROP_TOL holds no
  collapse;
- a node whose motion x has f(x) < -DROP_TOL is a collapse for the corner of x: found.
At a leaf every block is branched on and the bound is f itself, so the search is exact: the
pile stands for every corner (so for every mass in the box: the rate is linear in the masses)
exactly when no node finds a collapse. It is tested against enumerating every corner of piles
of up to 10 blocks. Beyond NODES nodes the same question goes to a mixed-integer program
that HiGHS solves (`CornerMILP`: one binary per block), exact too but 200-600 ms on a 15-block
pile where the LPs take a few milliseconds.

Reading (issue 33). The corners are searched in lp's margin reading (0.6 of the friction,
interfaces 1 mm shorter at both ends): a mass range never removes lp's margin, so knowing the
masses better never makes the verdict less safe. Until issue 33 the default searched them in
the exact reading ("the range is its margin"): told the range 1-1, or 0.9-1.1 around C2's true
masses, it called C2/b10 safe where lp (and MuJoCo) drop b6 and b7. That reading ships as
`lp-robust-nominal`, beside lp-nominal and with the same caveat; `lp-robust-margin`, the
margin reading's old name, is an alias of `lp-robust`. Three rules make lp-robust lp's
superset by construction, each tested by a property test:
- a block's box always holds its told mass (`bounds`), so lp's masses are a point of the box;
- a box of zero width everywhere is known masses: the question is lp's, answered by lp;
- where lp with the told masses finds a collapse, so does lp-robust (its mechanism, with the
  told masses as the witness, if the corner search, solved from another basis, missed it).
Measured with density masses and the range 0.5-2 on the 200 benchmark piles, before issue 33:
0 dangerous verdicts in either reading, 291 over-cautious in the exact reading against 327 in
the margin reading, the witness dropping something in MuJoCo for 93 % and 84 % of them. The
threshold is lp's (DROP_TOL of the alive blocks' heaviest weight). The witness is looked for in
the exact reading first (a collapse under the margin alone is a corner of a pile that stands),
and only where there is none is it the margin reading's. In either reading it starts as the
told masses (if lp falls with them) or the found corner, and is made worse while that lowers the
rate: the corner of its collapse's motion (heavy where it sinks, light where it rises, the
witness's mass on the blocks that do not move vertically), at most IMPROVE times. What falls is
lp's collapse mechanism for the witness masses. A block without a range weighs what it is told.
"""

from __future__ import annotations

from collections import OrderedDict
from dataclasses import dataclass, field, replace

import numpy as np

from ..model.contacts import Contacts
from ..model.relations import Pile, Relations
from .admissible import rows_of
from .highs import general, model, run
from .mechanism import DROP_TOL, LP, MOVES_TOL, STANDS, Mechanism, kinematics
from .statics import MARGIN_M, memoised, reading

_INF = float("inf")
NODES = 400  # branch-and-bound nodes before the mixed-integer program decides
IMPROVE = 6  # corners tried to make a collapse's witness worse


@dataclass(frozen=True)
class RobustMechanism:
    """What falls for the worst masses found in the ranges, and those masses."""

    mechanism: Mechanism  # lp's, for the witness masses (STANDS: the pile stands for all)
    witness: dict[str, float]  # kg per alive block; empty when the pile stands for all
    nodes: int = 0  # branch-and-bound nodes it took


class CornerLP:
    """lp's rows of one pile and reading as one HiGHS model, min sum_i k_i vz_i over A x <= 0,
    |x| <= 1, with vz_i's sign bounded per block: re-costed and re-bounded per question, every
    solve from the first solve's basis (so that an answer depends on its question only)."""

    def __init__(self, rel: Relations | Contacts, mu: float, side_mu: float, delta: float):
        from scipy import sparse

        rows = rows_of(rel, rel.names, mu, side_mu, delta)
        self.blocks, self._dof, self._up = rows.blocks, rows.dof, rows.up
        a = sparse.csr_array(rows.a)
        self._m, self._n = a.shape
        self.lo, self.hi = box(rel, self.blocks)
        self.told = np.clip([rel.mass[b] for b in self.blocks], self.lo, self.hi)
        self.weight = float(self.hi.sum())  # costs are per this weight
        self._h = model(self._cost(self.told), np.ones(self._n), a)
        self._bodies = rows.bodies()
        self.solver_seconds = 0.0
        self._h.clearSolver()
        self.solver_seconds += run(self._h, "lp-robust's LP")
        self._basis = self._h.getBasis()
        self._alive: bytes = b""

    def _cost(self, per_block: np.ndarray) -> np.ndarray:
        c = np.zeros(self._n)
        c[self._up :: self._dof] = per_block / self.weight
        return c

    def solve(self, alive: np.ndarray, per_block: np.ndarray, sign: np.ndarray,
              fresh: bool = False) -> tuple[float, np.ndarray]:  # fmt: skip
        """min sum_i per_block_i vz_i / weight over the admissible motions of the `alive`
        blocks (a mask) with vz_i <= 0 where sign is -1 and >= 0 where it is +1: the optimum
        and the motion's vz per block. A question's first solve is `fresh`: it starts from the
        first solve's basis, and the question's next solves from the one before (so the
        answer depends on the question only, not on the questions asked before it)."""
        h, n = self._h, self._n
        if alive.tobytes() != self._alive:  # the rows of a removed block are switched off
            present = np.append(alive, True)
            upper = np.where(present[self._bodies].all(axis=1), 0.0, _INF)
            h.changeRowsBounds(self._m, np.arange(self._m, dtype=np.int32),
                               np.full(self._m, -_INF), upper)  # fmt: skip
            self._alive = alive.tobytes()
        on = np.repeat(alive, self._dof).astype(float)
        lower, upper = -on, on.copy()
        lower[self._up :: self._dof] *= sign != 1
        upper[self._up :: self._dof] *= sign != -1
        h.changeColsCost(n, np.arange(n, dtype=np.int32), self._cost(per_block))
        h.changeColsBounds(n, np.arange(n, dtype=np.int32), lower, upper)
        if fresh:
            h.setBasis(self._basis)
        self.solver_seconds += run(h, "lp-robust's LP")
        x = np.asarray(h.getSolution().col_value)
        return float(h.getInfo().objective_function_value), x[self._up :: self._dof]

    def rate(self, vz: np.ndarray, masses: np.ndarray, alive: np.ndarray) -> float:
        """The rate of a motion for `masses`, per the alive blocks' heaviest weight."""
        return float(masses @ vz) / float(self.hi[alive].sum())

    def worst_rate(self, vz: np.ndarray, alive: np.ndarray) -> float:
        """f(x) (module docstring), per the alive blocks' heaviest weight."""
        return self.rate(vz, np.where(vz < 0, self.hi, self.lo), alive)

    def corner_of(self, vz: np.ndarray, masses: np.ndarray) -> np.ndarray:
        """The motion's worst corner: heavy where it sinks, light where it rises."""
        return np.where(vz < -MOVES_TOL, self.hi, np.where(vz > MOVES_TOL, self.lo, masses))


def worst_corner(lp: CornerLP, alive: np.ndarray) -> tuple[np.ndarray | None, int]:
    """A corner for which the `alive` blocks collapse, or None if none does; and the nodes
    searched (module docstring). Beyond NODES nodes the answer is (None, -1): undecided."""
    count = len(lp.blocks)
    free = np.zeros(count)
    ranged = alive & (lp.hi > lp.lo)
    least = np.zeros(count)  # a_i: the least vz_i of an admissible motion
    for i in np.flatnonzero(ranged):
        unit = np.zeros(count)
        unit[i] = lp.weight
        least[i] = min(lp.solve(alive, unit, free)[0], 0.0)
    open_ = ranged & (least < -MOVES_TOL)  # may sink: branched on; the others are light
    # chord of min(lo v, hi v) over [a, 1]: slope and (non-positive) value at v = 0
    span = np.where(open_, 1 - least, 1.0)
    slope = np.where(open_, (lp.lo - lp.hi * least) / span, lp.lo)
    offset = np.where(open_, least * (lp.hi - lp.lo) / span, 0.0)
    scale = lp.weight / float(lp.hi[alive].sum())
    stack = [np.zeros(count, dtype=int)]  # per open block: -1 heavy, +1 light, 0 not yet
    nodes = 0
    while stack:
        sign = stack.pop()
        nodes += 1
        if nodes > NODES:
            return None, -1
        unfixed = open_ & (sign == 0)
        coef = np.where(sign == -1, lp.hi, np.where(sign == 1, lp.lo, slope))
        value, vz = lp.solve(alive, coef, sign)
        bound = (value + float(offset[unfixed].sum()) / lp.weight) * scale
        if bound >= -DROP_TOL:
            continue
        if lp.worst_rate(vz, alive) < -DROP_TOL:
            return lp.corner_of(vz, lp.told), nodes
        gap = np.where(unfixed, np.minimum(lp.lo * vz, lp.hi * vz) - (slope * vz + offset), -1)
        j = int(np.argmax(gap))
        heavy, lighter = sign.copy(), sign.copy()
        heavy[j], lighter[j] = -1, 1
        # the side the relaxation leans to is searched first
        stack += [lighter, heavy] if vz[j] < 0 else [heavy, lighter]
    return None, nodes


class CornerMILP:
    """The worst-corner program of one pile and reading, built once and re-bounded per query
    (module docstring). Columns: x (dof per block), then p, q and z per block."""

    def __init__(self, rel: Relations | Contacts, mu: float, side_mu: float, delta: float):
        from scipy import sparse

        rows = rows_of(rel, rel.names, mu, side_mu, delta)
        self.blocks, self._dof = rows.blocks, rows.dof
        count, n = len(self.blocks), rows.dof * len(self.blocks)
        self._lo, self._hi = box(rel, self.blocks)
        self._scale = float(self._hi.sum())  # rates per the heaviest pile's weight
        a = sparse.csr_array(rows.a)
        m = a.shape[0]
        eye = sparse.eye_array(count, format="csr")
        up = sparse.csr_array((np.ones(count), (np.arange(count),
                                                rows.up + rows.dof * np.arange(count))),
                              shape=(count, n))  # fmt: skip
        zero = sparse.csr_array((count, n))
        block = sparse.csr_array((count, count))
        matrix = sparse.vstack([
            sparse.hstack([a, sparse.csr_array((m, 3 * count))]),
            sparse.hstack([up, -eye, eye, block]),  # vz - p + q = 0
            sparse.hstack([zero, eye, block, eye]),  # p + z <= 1
            sparse.hstack([zero, block, eye, -eye]),  # q - z <= 0
        ]).tocsc()  # fmt: skip
        cost = np.concatenate([np.zeros(n), self._lo / self._scale, -self._hi / self._scale,
                               np.zeros(count)])  # fmt: skip
        self._h = general(cost, np.zeros(n + 3 * count), np.ones(n + 3 * count), matrix,
                          np.full(matrix.shape[0], -_INF), np.zeros(matrix.shape[0]))  # fmt: skip
        self._h.changeColsIntegrality(count, np.arange(n + 2 * count, n + 3 * count,
                                                       dtype=np.int32),
                                      np.ones(count, dtype=np.uint8))  # fmt: skip
        self._n, self._m, self._count = n, m, count
        self._ranged = self._hi > self._lo
        self._bodies = rows.bodies()
        self.solver_seconds = 0.0

    def worst(self, alive: frozenset[str]) -> tuple[float, np.ndarray, np.ndarray]:
        """The worst corner's rate (per the alive blocks' heaviest weight; >= 0: stands for
        all), the motion and the corner (True: heavy)."""
        n, m, count = self._n, self._m, self._count
        present = np.array([b in alive for b in self.blocks] + [True])
        on = np.repeat(present[:-1], self._dof).astype(float)
        alive_blocks = present[:-1].astype(float)
        lower = np.concatenate([-on, np.zeros(3 * count)])
        upper = np.concatenate([on, alive_blocks, alive_blocks, alive_blocks * self._ranged])
        cols = n + 3 * count
        self._h.changeColsBounds(cols, np.arange(cols, dtype=np.int32), lower, upper)
        row_upper = np.concatenate([
            np.where(present[self._bodies].all(axis=1), 0.0, _INF),
            np.zeros(count),  # vz - p + q = 0 (its lower bound is set below)
            np.where(self._ranged, 1.0, _INF),  # a block without a range: p, q free of z
            np.where(self._ranged, 0.0, _INF),
        ])  # fmt: skip
        row_lower = np.concatenate([np.full(m, -_INF), np.zeros(count), np.full(2 * count, -_INF)])
        rows = len(row_upper)
        self._h.changeRowsBounds(rows, np.arange(rows, dtype=np.int32), row_lower, row_upper)
        self._h.clearSolver()  # a query never starts from the one before: answers in any order
        self.solver_seconds += run(self._h, "lp-robust's corner MILP")
        value = float(self._h.getInfo().objective_function_value)
        x = np.asarray(self._h.getSolution().col_value)
        weight = float(self._hi[present[:-1]].sum())  # the rate per the alive's heaviest weight
        return value * self._scale / weight, x[:n], x[n + 2 * count :] > 0.5


def bounds(rel: Relations | Contacts, block: str) -> tuple[float, float]:
    """What the block may weigh (kg): its range widened to hold its told mass (so that lp's
    masses are a point of the box), or its told mass when it has none."""
    told = rel.mass[block]
    lo, hi = rel.mass_range.get(block, (told, told))
    return (min(lo, told), max(hi, told))


def box(rel: Relations | Contacts, blocks: tuple[str, ...]) -> tuple[np.ndarray, np.ndarray]:
    """The blocks' lower and upper masses (kg), in their order."""
    pairs = np.array([bounds(rel, b) for b in blocks], dtype=float).reshape(-1, 2)
    return pairs[:, 0], pairs[:, 1]


def ranged(rel: Relations | Contacts) -> bool:
    """Whether any block may weigh other than it is told: a box of zero width is known masses."""
    return any(lo < hi for lo, hi in (bounds(rel, b) for b in rel.mass_range))


@dataclass
class RobustLP:
    """`lp-robust` (module docstring): lp for every mass in the ranges, in lp's reading
    (`robust`: its margin; `lp-robust-nominal`: the exact reading, as lp-nominal)."""

    name: str = "lp-robust"
    robust: bool = True
    friction_factor: float = 0.6  # lp's margin (module docstring, "Reading")
    delta_m: float = MARGIN_M
    side_mu: float = 0.0
    cache_size: int = 50_000
    _cache: OrderedDict = field(default_factory=OrderedDict, repr=False, compare=False)
    _models: OrderedDict = field(default_factory=OrderedDict, repr=False, compare=False)
    _lp: LP = field(default_factory=LP, repr=False, compare=False)

    def worst(self, pile: Pile, block: str, kind: str | None = None) -> RobustMechanism:
        """What pulling `block` sets off for the worst masses found, and the witness; in the
        analyzer's own reading or in `kind` ("robust", "exact", "longer": `statics.reading`)."""
        rel, alive = pile.relations, pile.present - {block}
        kind = kind or ("robust" if self.robust else "exact")
        told = self._lp.mechanism(pile, block, kind)  # lp, told the masses: never safer
        if not ranged(rel):  # masses known: lp's question, in lp's reading
            return RobustMechanism(told, {})
        mu, delta = reading(rel, kind, self.friction_factor, self.delta_m)

        def solve() -> RobustMechanism:
            if not alive:
                return RobustMechanism(STANDS, {})
            lp = memoised(self._models, 16, rel, ("lp", mu, delta),
                          lambda: CornerLP(rel, mu, self.side_mu, delta))  # fmt: skip
            mask = np.array([b in alive for b in lp.blocks])
            masses, nodes = self._collapsing(lp, mask, rel, mu, delta)
            if masses is None:
                if told.falls:  # the corner search, from another basis, missed lp's collapse
                    return RobustMechanism(told, {b: rel.mass[b] for b in alive}, nodes)
                return RobustMechanism(STANDS, {}, nodes)
            if kind != "exact":  # a witness without the margin, where there is one
                plain = self._plain_witness(rel, mask)
                masses = masses if plain is None else plain
            witness = {b: float(m) for b, m in zip(lp.blocks, masses, strict=True) if b in alive}
            lp_of = memoised(self._models, 16, rel, ("kinematics", mu, delta),
                             lambda: kinematics(rel, mu, self.side_mu, delta))  # fmt: skip
            lp_of.reweigh({**rel.mass, **witness})  # lp's own LPs, for the witness masses
            found = lp_of.collapse(alive)
            if not found.falls and told.falls:  # a witness at the tolerance's edge
                return RobustMechanism(told, {b: rel.mass[b] for b in alive}, nodes)
            return RobustMechanism(found, witness, nodes)

        return memoised(self._cache, self.cache_size, rel, (alive, mu, delta), solve)

    def _plain_witness(self, rel: Relations | Contacts, mask: np.ndarray) -> np.ndarray | None:
        """Masses in the box for which the pile collapses in lp's exact reading (the scene's
        friction, the contacts as read), or None."""
        mu, delta = reading(rel, "exact", self.friction_factor, self.delta_m)
        lp = memoised(self._models, 16, rel, ("lp", mu, delta),
                      lambda: CornerLP(rel, mu, self.side_mu, delta))  # fmt: skip
        return self._collapsing(lp, mask, rel, mu, delta)[0]

    def _collapsing(self, lp: CornerLP, mask: np.ndarray, rel: Relations | Contacts,
                    mu: float, delta: float) -> tuple[np.ndarray | None, int]:  # fmt: skip
        """Masses in the box for which the pile collapses, made as bad as a few corners make
        them, or None: it stands for every mass in the box; and the nodes searched."""
        free = np.zeros(len(lp.blocks))
        masses, nodes = lp.told, 0
        _, vz = lp.solve(mask, masses, free, fresh=True)
        if lp.rate(vz, masses, mask) >= -DROP_TOL:
            corner, nodes = worst_corner(lp, mask)
            if nodes < 0:
                corner = self._decide(rel, mask, mu, delta, lp)
            if corner is None:
                return None, nodes
            masses = corner
            _, vz = lp.solve(mask, masses, free)
        rate = lp.rate(vz, masses, mask)
        for _ in range(IMPROVE):
            corner = lp.corner_of(vz, masses)
            _, motion = lp.solve(mask, corner, free)
            worse = lp.rate(motion, corner, mask)
            if worse >= rate - DROP_TOL:
                break
            masses, rate, vz = corner, worse, motion
        return masses, nodes

    def _decide(self, rel: Relations | Contacts, mask: np.ndarray, mu: float, delta: float,
                lp: CornerLP) -> np.ndarray | None:  # fmt: skip
        """The mixed-integer program's worst corner, or None if no corner collapses."""
        milp = memoised(self._models, 16, rel, ("milp", mu, delta),
                        lambda: CornerMILP(rel, mu, self.side_mu, delta))  # fmt: skip
        value, _, heavy = milp.worst(frozenset(b for b, on in zip(lp.blocks, mask, strict=True)
                                       if on))  # fmt: skip
        return None if value >= -DROP_TOL else np.where(heavy, lp.hi, lp.lo)

    def falls(self, pile: Pile, block: str) -> frozenset[str]:
        return self.worst(pile, block).mechanism.falls

    def marginal(self, pile: Pile, block: str) -> bool:
        falls = self.falls(pile, block)
        others = {self.worst(pile, block, "exact").mechanism.falls,
                  self.worst(pile, block, "longer").mechanism.falls}  # fmt: skip
        return others != {falls}

    def _how(self) -> str:
        if not self.robust:
            return "the exact contacts and friction"
        return (f"interfaces {self.delta_m * 1000:g} mm shorter, {self.friction_factor:g} of the "
                "friction")  # fmt: skip

    def explain(self, pile: Pile, block: str) -> list[str]:
        worst = self.worst(pile, block)
        ranged = len(pile.relations.mass_range)
        if not worst.mechanism.falls:
            return [f"{self.name}: without {block} the pile stands for every mass in the ranges "
                    f"({ranged} blocks with a range; {self._how()})"]  # fmt: skip
        told = pile.relations.mass
        moved = ", ".join(
            f"{b} {kg:.3g} kg (told {told[b]:.3g})"
            for b, kg in worst.witness.items()
            if b in worst.mechanism.falls
        )
        lines = [f"{self.name}: without {block} the pile collapses for masses in the ranges; "
                 f"the worst found weighs {moved}"]  # fmt: skip
        heavier = Pile(replace(pile.relations, mass={**told, **worst.witness}), pile.present)
        return lines + self._lp.explain(heavier, block)[1:]


def nominal() -> RobustLP:
    """`lp-robust-nominal`: the ranges searched in the exact reading (module docstring)."""
    return RobustLP(name="lp-robust-nominal", robust=False)
