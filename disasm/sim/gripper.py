"""The gripper: a vacuum pad of several cups, and what it holds (issue 34).

Truck unloaders grip cartons with a pad of many suction cups on the front face (Boston
Dynamics' Stretch, Pickle, Dexterity) and pull them onto a conveyor nose instead of carrying
them at arm's length. The pad here is a grid of bellows cups whose hold is computed per cup
from its area and the vacuum, and whose moment limit follows from the grid's footprint:

- a cup holds F = vacuum x area x seal (the share of the ideal force a cup keeps on cardboard,
  which leaks through its paper and creases);
- only the cups that lie wholly on the face seal (a small carton gets the middle ones);
- the pad is rigid, so a wrench on it loads the cups as a bolt group: each carries the tension
  shared out, plus the moment over its lever (the cup's offset from the pad's centre);
- it lets go when one cup would carry more than it holds, or when the shear exceeds the
  friction of the cups still pressed on (friction x (the cups' hold less the tension)).
At plan time the arm asks for the same with a safety factor (the vendors' rule: 1.5 to 2 for a
load along the cups' axis, 2 and more across it), and refuses a carton the pad cannot hold.

The numbers are one named parameter set (`PADS`), written into every arm run's manifest, with
their sources in docs/simulation.md. `cup-60` is the single 60 mm cup at -80 kPa the arm had
before, kept for comparison.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass

import numpy as np


@dataclass(frozen=True)
class Pad:
    """A grid of suction cups (module docstring)."""

    name: str
    rows: int  # cups up the face
    cols: int  # cups across it
    cup_diameter_m: float
    pitch_m: float  # centre to centre
    vacuum_kpa: float  # below ambient, as the generator holds it on cardboard
    seal: float  # share of the ideal force a cup keeps on cardboard
    friction: float  # cup on cardboard, for the shear the pad takes
    safety: float  # what the plan-time check asks beyond the load

    @property
    def cup_hold_n(self) -> float:
        """What one sealed cup holds along its axis (N)."""
        return self.vacuum_kpa * 1e3 * math.pi * (self.cup_diameter_m / 2) ** 2 * self.seal

    @property
    def size_m(self) -> tuple[float, float]:
        """The pad's footprint: across (x) and up (z)."""
        return ((self.cols - 1) * self.pitch_m + self.cup_diameter_m,
                (self.rows - 1) * self.pitch_m + self.cup_diameter_m)  # fmt: skip

    def cups(self) -> np.ndarray:
        """Every cup's centre (u across, v up), from the pad's centre (m)."""
        us = (np.arange(self.cols) - (self.cols - 1) / 2) * self.pitch_m
        vs = (np.arange(self.rows) - (self.rows - 1) / 2) * self.pitch_m
        return np.array([(u, v) for v in vs for u in us])

    def cups_on(self, width: float, height: float, at: tuple[float, float] = (0.0, 0.0)
                ) -> np.ndarray:  # fmt: skip
        """The cups that lie wholly on a `width` x `height` face when the pad's centre is `at`
        from the face's centre (the others do not seal)."""
        r = self.cup_diameter_m / 2
        c = self.cups() + np.asarray(at)
        inside = (np.abs(c[:, 0]) <= width / 2 - r) & (np.abs(c[:, 1]) <= height / 2 - r)
        return self.cups()[inside]

    def lets_go(self, cups: np.ndarray, wrench: np.ndarray, factor: float = 1.0) -> str | None:
        """Why the pad, sealed with `cups`, cannot hold `wrench` (times `factor`), or None.
        The wrench is what the pad must exert on the carton, in the pad's frame at its centre:
        (tension along the pull, shear across, shear up, moment about the across axis, moment
        about the up axis)."""
        if len(cups) == 0:
            return "no cup lies wholly on the face"
        tension, shear_u, shear_v, moment_u, moment_v = (factor * w for w in wrench)
        u, v = cups[:, 0], cups[:, 1]
        per_cup = np.full(len(cups), tension / len(cups))
        if np.any(v):
            per_cup += moment_u * v / float(v @ v)
        if np.any(u):
            per_cup += moment_v * u / float(u @ u)
        hold = self.cup_hold_n
        worst = float(per_cup.max())
        if worst > hold:
            return (
                f"a cup would carry {worst:.0f} N where it holds {hold:.0f} N ({len(cups)} "
                f"of {self.name}'s cups on the face)"
            )
        shear = math.hypot(shear_u, shear_v)
        grip = self.friction * float(np.maximum(hold - per_cup, 0.0).sum())
        if shear > grip:
            return (
                f"the shear, {shear:.0f} N, is beyond the {grip:.0f} N its cups' friction "
                f"holds ({len(cups)} of {self.name}'s cups on the face)"
            )
        return None

    def to_json(self) -> dict[str, object]:
        return {**asdict(self), "cup_hold_n": round(self.cup_hold_n, 1),
                "size_m": [round(s, 3) for s in self.size_m]}  # fmt: skip


PADS = {
    # a carton pad of six 80 mm bellows cups, 3 across and 2 up at 100 mm (docs/simulation.md)
    "pad-3x2": Pad("pad-3x2", rows=2, cols=3, cup_diameter_m=0.08, pitch_m=0.10,
                   vacuum_kpa=60.0, seal=0.8, friction=0.5, safety=2.0),
    # the arm's single cup before issue 34: 60 mm at -80 kPa, sealing perfectly
    "cup-60": Pad("cup-60", rows=1, cols=1, cup_diameter_m=0.06, pitch_m=0.0, vacuum_kpa=80.0,
                  seal=1.0, friction=0.5, safety=1.0),
}  # fmt: skip
DEFAULT_PAD = PADS["pad-3x2"]
