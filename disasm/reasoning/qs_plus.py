"""`qs+`: the paper's QS, then rules for the failure modes the paper and our simulations show.

QS (reasoning/qs.py, unchanged) gives its fall set first. Then every block whose support or
load changed is examined again, with the rules below, until nothing more falls; a block found
to fall is handed to QS's own FALL in the reduced pile, which says what goes with it. So qs+
only ever adds to QS's answer, and it says nothing QS would not say about a block QS examines
and nothing changes around.

P1  Examine every block that lost a support or load (C2/b10). QS looks at the blocks lying on
    the pulled one and those directly under it (FALL lines 11, 18); pulling C2's b10 takes the
    weight off b7, whose end held the cantilever b6 down two levels below. qs+ examines every
    alive block lying on a removed one and every block below a removed one (lies_on, downwards).
P2  The whole load (C3/b14, C3/b6). QS tests a block's own mass centre (CHECK line 6, FALL
    line 22). qs+ tests the block with its *exclusive load*: the alive blocks resting,
    transitively, on it and on nothing else, which tip with it. C3/b13's own centre (0.725) is
    over b11 [0.40, 0.75]; with b15 on its right end the pair's (0.772) is not.
P3  A counterbalance must be heavy enough (C2/b10). R6 saves a block whose centre lies beyond
    its pivots when something on it reaches back over the pivot. qs+ bounds what such a holder
    k can do: its weight with everything on it, levered between the point of its border with
    the overhanging group farthest inside the pivot and its other supports, plus friction on
    that border (at most mu times what holds k back); if even that moment is less than the
    group's tipping moment, the group tips. C2's b7 alone holds b6 with at most 0.25 N m
    against 0.36; with b10 on b7's right end, easily. A holder tied into the pile above it
    (something on it also rests on other blocks) is *pinned*, which one lever cannot bound:
    then R6 decides, as in QS (brick walls arch: our random walls stood where levers said no).
P4  Sub-groups (C3/b6). QS lets a group A_b stand when its mass centre is between the pivots
    on U_b, as if it were rigid (FALL line 10). P1 and P2 examine each part on its own
    supports: C3's b10 with the stair b12-b14 on it, overhanging the post b4. (C1's b4 and b8,
    where QS drops a whole group, need no rule: the simulation drops the whole group too.)
P5  A neighbour braces (walls). A block that would tip towards a block it touches side by side
    (`Relations.beside`) leans on it and stands, as long as that neighbour stands.

In depth (a pile of `contacts.Contacts`, issue 25) P1, P2 and P4 carry over as they are: they
are about who lies on whom, and the test they feed is QS's own, read on the ground plane
(`model/support.py`: strictly inside the hull of the contact patches). P5 carries over along
the axes: a block whose centre (with its load) is beyond an edge of that hull leans on a
standing neighbour that touches it on that side (`side_x`, `side_y`; for an edge at a slant,
the side of its outward normal's larger component). P3 does not: its bound is a moment about
one pivot point along one line, and beyond an edge in the plane a holder's lever, its other
supports and the friction under it act about a line in any direction, which one number does
not bound. So in depth every holder is treated as P3 treats a pinned one, and R6's
counterbalance (`support.protrudes`) decides, as in QS.

The rules were worked out on C1-C3 and on 60 random piles of seed 1 (docs/algorithms.md); the
benchmark (seed 0) was not looked at until they were fixed.
"""

from __future__ import annotations

from dataclasses import dataclass

from ..model import support
from ..model.contacts import Contacts
from ..model.relations import Pile, Relations, Stacked, above_star, mass_centre, on, pivots, under
from ..model.scene import GROUND
from .qs import PAPER, QSReading, qual_stab


@dataclass(frozen=True)
class QSPlus:
    """The `qs+` analyzer (rules P1-P4 in the module docstring)."""

    reading: QSReading = PAPER
    name: str = "qs+"

    def falls(self, pile: Pile, block: str) -> frozenset[str]:
        return self._run(pile, block, None)

    def marginal(self, pile: Pile, block: str) -> bool:
        return False  # qualitative rules have no margin to be near

    def explain(self, pile: Pile, block: str) -> list[str]:
        """QS's trace, then each block the rules examined and what they found."""
        trace: list[str] = []
        self._run(pile, block, trace)
        return trace

    def _run(self, pile: Pile, block: str, trace: list[str] | None) -> frozenset[str]:
        fallen = set(qual_stab(block, pile, self.reading, trace))
        while True:
            reduced = pile.without(fallen)
            affected = _affected(pile, fallen)
            toppling = next((c for c in affected if not stands(c, reduced)), None)
            if trace is not None:
                shown = affected if toppling is None else affected[: affected.index(toppling) + 1]
                trace.append(f"qs+ P1: examining {', '.join(shown) or 'nothing'}")
            if toppling is None:
                return frozenset(fallen - {block})
            if trace is not None:
                load = exclusive_load(pile.relations, toppling, reduced.present)
                trace.append(f"qs+ P2-P5: {toppling} (with {', '.join(sorted(load)) or 'no load'})"
                             " tips; QS's FALL says what goes with it:")  # fmt: skip
            fallen |= set(qual_stab(toppling, reduced, self.reading, trace))


def _affected(pile: Pile, removed: set[str]) -> list[str]:
    """P1: alive blocks that lay on a removed block, or lie below one, in scene order."""
    rel = pile.relations
    alive = pile.present - removed
    found: set[str] = set()
    stack = list(removed)
    while stack:  # downwards from every removed block, through alive blocks
        for low in rel.lies_on[stack.pop()]:
            if low != GROUND and low in alive and low not in found:
                found.add(low)
                stack.append(low)
    for r in removed:
        found.update(x for x in rel.lies_under[r] if x in alive)
    return pile.ordered(found)


def exclusive_load(rel: Stacked, b: str, alive: frozenset[str]) -> set[str]:
    """P2: alive blocks resting, transitively, on b and on nothing outside b and themselves."""
    group = {b}
    grew = True
    while grew:
        grew = False
        for x in {y for g in group for y in on(rel, g, alive)} - group:
            if all(s in group for s in under(rel, x, alive)):
                group.add(x)
                grew = True
    return group - {b}


def stands(b: str, pile: Pile) -> bool:
    """Does b, with its exclusive load, stay on its supports in `pile` (P2, P3)?"""
    if isinstance(pile.relations, Contacts):
        return _stands_in_depth(b, pile.relations, pile.present)
    rel, alive = pile.relations, pile.present
    supports = under(rel, b, alive)
    span = pivots(rel, [b], supports) if supports else None
    if span is None:
        return False
    load = exclusive_load(rel, b, alive)
    x = mass_centre(rel, [b, *load])
    if span[0] < x < span[1]:
        return True
    pivot = span[1] if x >= span[1] else span[0]
    if _braced(rel, b, x >= span[1], alive):
        return True
    tipping = sum(rel.mass[g] for g in (b, *load)) * abs(x - pivot)
    group = {b, *load}
    holders = [(k, g) for g in group for k in on(rel, g, alive) if k not in group]
    moments = [_most_moment(rel, k, g, (pivot, rel.height[b][0]), x >= pivot, alive)
               for k, g in holders]  # fmt: skip
    # a holder tied into the pile above it (something on it rests on other blocks too) is
    # pinned, which one lever cannot bound (walls arch): R6's counterbalance decides, as in QS
    if any(m > 0 and _pinned(rel, k, alive) for (k, _), m in zip(holders, moments, strict=True)):
        return True
    return sum(moments) > tipping


def _stands_in_depth(b: str, con: Contacts, alive: frozenset[str]) -> bool:
    """`stands` in depth: P2 and P5 on the ground plane, R6 where P3 would be (docstring)."""
    supports = under(con, b, alive)
    hull = support.pivots(con, [b], supports) if supports else None
    if not isinstance(hull, support.Hull):
        return False
    group = [b, *exclusive_load(con, b, alive)]
    centre = support.mass_centre(con, group)
    assert isinstance(centre, tuple)
    if support.between(hull, centre):
        return True
    if _braced_in_depth(con, b, _outward(hull, centre), alive):
        return True
    holders = {k for g in group for k in on(con, g, alive)} - set(group)
    return bool(holders) and support.protrudes(
        hull, centre, support.projection(con, holders)) is None  # fmt: skip


def _outward(hull: support.Hull, centre: tuple[float, float]) -> tuple[float, float]:
    """The outward normal of the hull's edge the centre lies farthest beyond (or on)."""

    def beyond(edge: tuple[support.Point2, support.Point2]) -> float:
        (ax, ay), (bx, by) = edge
        length = max(((bx - ax) ** 2 + (by - ay) ** 2) ** 0.5, 1e-12)
        return ((bx - ax) * (centre[1] - ay) - (by - ay) * (centre[0] - ax)) / length

    if len(hull.vertices) < 3:  # a patch of no area: the centre's side of it, roughly
        return (0.0, 0.0)
    (ax, ay), (bx, by) = min(hull.edges(), key=beyond)
    return (by - ay, ax - bx)  # counter-clockwise: right of a -> b is outside


def _braced_in_depth(con: Contacts, b: str, outward: tuple[float, float],
                     alive: frozenset[str]) -> bool:  # fmt: skip
    """P5 in depth: a standing neighbour touches b on the side it would tip to."""
    nx, ny = outward
    if nx == ny == 0.0:
        return False
    sides, axis_sign = (con.side_x, nx) if abs(nx) >= abs(ny) else (con.side_y, ny)
    if axis_sign > 0:  # towards +x (+y): b is the pair's first
        return any(a == b and n in alive for a, n in sides)
    return any(n == b and a in alive for a, n in sides)


def _pinned(rel: Relations, k: str, alive: frozenset[str]) -> bool:
    return any(len(under(rel, a, alive)) > 1 for a in on(rel, k, alive))


def _braced(rel: Relations, b: str, tip_right: bool, alive: frozenset[str]) -> bool:
    """P5: b touches a standing neighbour side by side on the side it would tip to."""
    if tip_right:
        return any(a == b and n in alive for a, n in rel.beside)
    return any(n == b and a in alive for a, n in rel.beside)


def _most_moment(
    rel: Relations, k: str, b: str, pivot_at: tuple[float, float], tip_right: bool,
    alive: frozenset[str],
) -> float:  # fmt: skip
    """P3: the largest moment about the pivot that k can put on b against the tip.

    k's weight, with everything on it, is levered between the point of its border with b
    farthest inside the pivot and the farthest point of its other supports; friction on top of
    b adds at most mu times the lesser of the force on b and the rest of k's weight (what
    holds k back), at the height of that border above the pivot. An upper bound, so a block
    this cannot hold certainly tips.
    """
    pivot, pivot_z = pivot_at
    left, right = rel.border[(k, b)]
    p = left if tip_right else right  # farthest inside the pivot
    if (p >= pivot) if tip_right else (p <= pivot):
        return 0.0
    group = [k, *above_star(rel, k, alive)]
    weight, x = sum(rel.mass[g] for g in group), mass_centre(rel, group)
    others = [rel.border[(k, s)] for s in under(rel, k, alive) if s != b]
    force = weight
    if others:
        # the other support's point farthest from p, beyond k's centre
        q = min(lo for lo, _ in others) if x < p else max(r for _, r in others)
        if min(p, q) < x < max(p, q):
            force = weight * abs(x - q) / abs(p - q)
    lever, height = abs(pivot - p), rel.height[k][0] - pivot_z
    mu = rel.friction
    return max(
        f * lever + mu * min(f, weight - f) * height for f in (force, min(force, weight / 2))
    )
