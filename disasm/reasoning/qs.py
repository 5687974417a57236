"""QS, the paper's qualitative stability check: Alg. 1 QUALSTAB, Alg. 2 FALL, Alg. 3 CHECK.

Each function follows its algorithm line by line; the comments carry the paper's line numbers.
Where the paper is ambiguous, the choice is named in `QSReading` and documented at the line it
concerns (also in docs/algorithms.md):

R1  Relations inside FALL and CHECK are taken in the pile reduced by the current `fall` list
    (B \\ fall), at the moment the line runs. The paper's running example demands it:
    "after b6 is pulled, LU(b7) = {b5}" although b7 also lay on b6. FALL line 2 takes the
    transitive closure lies_on* through alive blocks only.
R2  The ground is a support that never falls: it may belong to U_b, C_bi and LU_b, it is never
    added to `fall`, and nothing protrudes beyond it.
R3  "Between" is strict (pl < x < pr): a mass centre exactly above a pivot point is not
    between, and its object falls (knife edges count as unstable).
R4  FALL is called at most once per block (the paper's termination argument relies on it,
    the printed pseudocode has no explicit guard): CHECK returns at once for a block already in
    `fall`, and FALL's loops skip blocks that have fallen meanwhile.
R5  CHECK line 6, "x(b) and LO_b entirely protrude beyond LU_b from one side": with
    [l, r] the horizontal projection of the union of LU_b, the left case is x(b) <= l (not
    strictly inside, as R3) and every pixel column of LO_b at or left of l; the right case
    mirrors it. An empty LO_b protrudes vacuously, so a block with nothing on it falls when its
    own mass centre protrudes (the proof of Prop. 1, case 1, argues exactly this way).
R6  FALL line 22, "x(b_i) does not lie between the pivot points between b_i and C_bi".
    Read literally, x(b_i) is b_i's own mass centre ("own"); then the C2 facts cannot all hold
    (b8 lies on b6 and is safe, yet (b7) fails while (b6, b7) does not; docs/algorithms.md
    works it through). The default ("counterbalance") follows the proof of Prop. 1, case 2,
    which says what line 22 is for: b_i falls when its mass centre "protrudes beyond b_i's
    supports having no counterbalance". So b_i falls when its own mass centre is not between
    its pivot points on C_bi *and* the alive blocks lying on it (LO_bi) give no counterbalance:
    LO_bi is empty or lies entirely beyond the same pivot point (CHECK line 6's test, taken
    against the pivot points that line 22 names).
R7  Iteration order everywhere (FALL lines 11 and 18, the `fall` list of lines 7 and 15) is
    scene order: the order of the blocks in the scene file.
R8  FALL line 18 iterates over all of U_b+ as the pseudocode says (the prose, step Seventh,
    narrows it to the blocks directly under b when A_b stands; `QSReading.ub_plus` "prose").
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Literal

from ..model.contacts import Contacts
from ..model.relations import Pile, Relations, above_star, on, under
from ..model.scene import GROUND
from ..model.support import (
    Point,
    Support,
    between,
    mass_centre,
    own_centre,
    pivots,
    projection,
    protrudes,
    shown_point,
    shown_support,
)


@dataclass(frozen=True)
class QSReading:
    """The interpretation choices of QS where the paper leaves room (see the module docstring)."""

    line22: Literal["counterbalance", "own"] = "counterbalance"  # R6
    ub_plus: Literal["pseudocode", "prose"] = "pseudocode"  # R8


PAPER = QSReading()  # the reading under which the paper's C2 facts hold together
LITERAL = QSReading(line22="own")  # line 22 read word for word


@dataclass
class _Run:
    """One QUALSTAB call: the pile, the reading and the `fall` list being filled."""

    pile: Pile
    reading: QSReading
    fall: list[str] = field(default_factory=list)
    fallen: set[str] = field(default_factory=set)
    trace: list[str] | None = None  # filled with one line per decision when asked (explain)
    depth: int = 0

    def note(self, text: str) -> None:
        if self.trace is not None:
            self.trace.append("  " * self.depth + text)

    @property
    def rel(self) -> Relations | Contacts:
        return self.pile.relations

    def alive(self) -> frozenset[str]:
        """B reduced by the current fall list (R1)."""
        return self.pile.present - self.fallen

    def add(self, blocks: list[str]) -> None:
        for b in blocks:
            if b not in self.fallen:
                self.fall.append(b)
                self.fallen.add(b)


def qual_stab(
    b: str, pile: Pile, reading: QSReading = PAPER, trace: list[str] | None = None
) -> tuple[str, ...]:
    """Alg. 1 QUALSTAB(b, B): every block that falls if b is pulled out of B (b first).

    Pass a list as `trace` to receive one line per decision, with the algorithm's line numbers.
    """
    if b not in pile.present:
        raise ValueError(f"block '{b}' is not in the pile")
    run = _Run(pile, reading, trace=trace)  # 1: initialize an empty list of blocks fall
    fall(b, run)  # 2: run FALL(b, fall)
    return tuple(run.fall)


def _names(blocks: list[str] | set[str]) -> str:
    return "{" + ", ".join(blocks) + "}"


def fall(b: str, run: _Run) -> None:
    """Alg. 2 FALL(b, fall): b falls (or is pulled); decide what falls with it."""
    rel = run.rel
    run.add([b])  # 1: add b to fall
    run.note(f"FALL({b})")
    run.depth += 1
    alive = run.alive()
    a_b = run.pile.ordered(above_star(rel, b, alive))  # 2: A_b, lies_on* in B \ fall (R1)
    # 3-4: the pseudo-block A_b and the abscissa of its mass centre (in depth: its ground point)
    x_a: Point = mass_centre(rel, a_b) if a_b else 0.0
    # 5: U_b = alive blocks (or the ground, R2) under a member of A_b, outside A_b;
    #    U_b+ = U_b plus the blocks directly under b
    in_a = set(a_b)
    u_b = {u for a in a_b for u in under(rel, a, alive) if u not in in_a}
    u_plus = run.pile.ordered(u_b | set(under(rel, b, alive)))
    a_stands = bool(a_b)
    run.note(f"2,5: A_{b} = {_names(a_b)}, U_{b} = {_names(run.pile.ordered(u_b))}")
    if not u_b:  # 6: b was the only support of A_b
        if a_b:
            run.note(f"6-7: U_{b} is empty, so all of A_{b} falls")
        run.add(a_b)  # 7: fall <- fall ∪ A_b
        a_stands = False
    else:
        span = pivots(rel, a_b, u_b)  # 9: the pseudo-block U_b; pivot points of A_b on it
        if span is not None and between(span, x_a):  # 10: between the pivots (R3)
            run.note(_stands(b, span, x_a))
            for b_i in on(rel, b, alive):  # 11: each block lying on b (R7)
                check(b_i, run)  # 12
        else:
            where = "no border" if span is None else shown_support(span)
            run.note(f"10,15: x(A_{b}) {shown_point(x_a)} not between the pivots {where}: "
                     f"A_{b} falls")  # fmt: skip
            run.add(a_b)  # 15: fall <- fall ∪ A_b
            a_stands = False
    if a_stands and run.reading.ub_plus == "prose":  # R8
        u_plus = [u for u in u_plus if u in rel.lies_on[b]]
    for b_i in u_plus:  # 18
        if b_i == GROUND or b_i in run.fallen:  # R2, R4
            continue
        now = run.alive()
        c_bi = under(rel, b_i, now)  # 19: C_bi, what b_i lies on in B \ fall (R1)
        if not c_bi:  # 20: line 20 leaves unsupported blocks to CHECK
            continue
        span = pivots(rel, [b_i], c_bi)  # 21: pseudo-block C_bi; b_i's pivots on it
        if _line22_falls(b_i, c_bi, span, run, now):  # 22 (R6)
            fall(b_i, run)  # 23
    run.depth -= 1


def _stands(b: str, span: Support, x_a: Point) -> str:
    """Line 10's note when A_b stands: the paper's pl < x < pr, or the hull in depth."""
    if isinstance(span, tuple) and isinstance(x_a, float):
        return f"10: pl {span[0]:.3f} < x(A_{b}) {x_a:.3f} < pr {span[1]:.3f}: A_{b} stands"
    return (f"10: x(A_{b}) {shown_point(x_a)} inside the pivots' hull {shown_support(span)}: "
            f"A_{b} stands")  # fmt: skip


def _line22_falls(
    b_i: str, c_bi: list[str], span: Support | None, run: _Run, alive: frozenset[str]
) -> bool:
    """FALL line 22: is b_i's mass centre outside its pivots, with no counterbalance (R6)?"""
    x_i = own_centre(run.rel, b_i)
    if span is not None and between(span, x_i):
        return False
    lo = on(run.rel, b_i, alive)
    # b_i's centre is outside: LO_bi counterbalances unless it lies beyond the same side
    if (
        run.reading.line22 == "counterbalance" and lo and span is not None
        and protrudes(span, x_i, projection(run.rel, lo)) is None
    ):  # fmt: skip
        run.note(
            f"22: x({b_i}) {shown_point(x_i)} outside its pivots {shown_support(span)}, "
            f"counterbalanced by {_names(lo)}"
        )
        return False
    run.note(f"22: x({b_i}) {shown_point(x_i)} not between its pivots on {_names(c_bi)} "
             f"{shown_support(span)}")  # fmt: skip
    return True


def check(b: str, run: _Run) -> None:
    """Alg. 3 CHECK(b, fall): does b, which lay on a pulled or fallen block, still stand?"""
    if b in run.fallen:  # R4
        return
    rel = run.rel
    alive = run.alive()
    lo_b = on(rel, b, alive)  # 1: LO_b, blocks lying on b, in B \ fall (R1)
    lu_b = under(rel, b, alive)  #    LU_b, what b lies on
    if not lu_b:  # 2: b has no support from below
        run.note(f"CHECK({b}) 2: nothing left under {b}")
        fall(b, run)  # 3
        return
    lu = projection(rel, lu_b)  # 5: pseudo-blocks LO_b, LU_b (R5)
    x_b = own_centre(rel, b)
    lo = projection(rel, lo_b) if lo_b else None
    side = protrudes(lu, x_b, lo)  # 6 (R5): beyond LU_b from one side, or None
    lo_text = f"LO {_names(lo_b)} {shown_support(lo)}" if lo_b else "LO {}"
    if side is not None:
        run.note(
            f"CHECK({b}) 6: x({b}) {shown_point(x_b)} and {lo_text} protrude {side} of "
            f"LU {_names(lu_b)} {shown_support(lu)}"
        )
        fall(b, run)  # 7
    else:
        run.note(
            f"CHECK({b}): stands on LU {_names(lu_b)} {shown_support(lu)}, "
            f"x {shown_point(x_b)}, {lo_text}"
        )
