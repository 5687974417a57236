"""`lp-sampled`: the baseline lp-robust is measured against (issue 26). A pull is safe only if
lp calls it safe for the told masses and for each of DRAWS random mass draws in the ranges, and
what falls is what falls in any of them (the told masses are one of them since issue 33: five
draws alone could all miss a collapse lp finds with the told masses, and a range must never
make a verdict less safe than lp's).

Each draw gives every block a mass uniform in its range, from one stream per pile and draw
(`SEED`, k), in the pile's block order: every question about a pile meets the same draws, so
PD's answers agree with each other. A pile with no range anywhere is lp's question. Sampling
guarantees nothing: a corner that collapses can lie between the draws (lp-robust,
`robust.py`, searches the corners instead).
"""

from __future__ import annotations

from collections import OrderedDict
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from ..model.relations import Pile
from .mechanism import LP, kinematics
from .robust import bounds
from .statics import MARGIN_M, memoised, reading

DRAWS = 5
SEED = 0


@dataclass
class SampledLP:
    """`lp-sampled` (module docstring)."""

    name: str = "lp-sampled"
    draws: int = DRAWS
    friction_factor: float = 0.6  # lp's margin
    delta_m: float = MARGIN_M
    side_mu: float = 0.0
    _cache: OrderedDict = field(default_factory=OrderedDict, repr=False, compare=False)
    _models: OrderedDict = field(default_factory=OrderedDict, repr=False, compare=False)
    _lp: LP = field(default_factory=LP, repr=False, compare=False)

    def falls(self, pile: Pile, block: str) -> frozenset[str]:
        rel, alive = pile.relations, pile.present - {block}
        if not rel.mass_range:
            return self._lp.falls(pile, block)
        mu, delta = reading(rel, "robust", self.friction_factor, self.delta_m)

        def solve() -> frozenset[str]:
            out = self._lp.falls(pile, block)  # the told masses: never safer than lp
            for k in range(self.draws):
                model = memoised(self._models, 64, rel, (k, mu, delta),
                                 lambda k=k: self._drawn(rel, k, mu, delta))  # fmt: skip
                out |= model.collapse(alive).falls
            return out

        return memoised(self._cache, 200_000, rel, (alive, mu, delta), solve)

    def _drawn(self, rel: Any, k: int, mu: float, delta: float) -> Any:
        """lp's LPs of the pile with draw k's masses."""
        rng = np.random.default_rng([SEED, k])
        mass = dict(rel.mass)
        for b in rel.names:
            mass[b] = float(rng.uniform(*bounds(rel, b)))
        model = kinematics(rel, mu, self.side_mu, delta)
        model.reweigh(mass)
        return model

    def marginal(self, pile: Pile, block: str) -> bool:
        return False

    def explain(self, pile: Pile, block: str) -> list[str]:
        falls = self.falls(pile, block)
        verdict = f"drops {', '.join(pile.ordered(falls))}" if falls else "stands"
        return [f"{self.name}: without {block} the pile {verdict} (lp for {self.draws} random "
                "mass draws in the ranges; safe only if safe for all)"]  # fmt: skip
