"""What the analyzers are told of the masses, apart from what the world weighs (issue 26).

The paper weighs every block before piling; a robot unloading a truck knows sizes, not weights.
`MassKnowledge` says what it is told instead, and `told` gives the relations it reasons on:
the same geometry with those masses (and ranges). The world, and so every ground truth, keeps
the scene's own masses: nothing here is ever handed to the simulation.

- `scene`: the scene's masses (the paper's assumption, and the default);
- `density[:KG_PER_M3]`: each block weighs density x its volume (DEFAULT_DENSITY when not
  given, what `perceive` writes for a carton of goods);
- `jitter:PCT[:SEED]`: each scene mass off by up to PCT % either way, uniformly, drawn from its
  own stream (seed, scene, block), so a block's guess does not depend on the others';
- `--mass-range LO,HI` on top of any of them: every block may weigh LO to HI times its told
  mass. A block's own `mass_range` in the scene file (kg) is what it says, whatever is told;
  the file's `mass_range_factor` applies where neither says anything.
"""

from __future__ import annotations

import math
import re
import zlib
from collections.abc import Mapping
from dataclasses import dataclass, replace
from typing import Any, TypeVar

import numpy as np

from ..errors import InputError, Problem
from .contacts import Contacts
from .relations import Relations
from .scene import DEFAULT_DENSITY, MAX_SEED, RANGES, Scene

KINDS = ("scene", "density", "jitter")
MAX_JITTER_PCT = 95.0  # a guess off by 100 % either way would weigh nothing
R = TypeVar("R", bound=Relations | Contacts)


@dataclass(frozen=True)
class MassKnowledge:
    """What the analyzers are told each block weighs (module docstring)."""

    kind: str = "scene"
    density: float = DEFAULT_DENSITY  # kg/m^3, for "density"
    jitter_pct: float = 0.0  # for "jitter"
    seed: int = 0  # for "jitter"
    factor: tuple[float, float] | None = None  # --mass-range: LO, HI x the told mass

    @property
    def exact(self) -> bool:
        """The scene's masses and no range: what every command did before issue 26."""
        return self.kind == "scene" and self.factor is None

    def label(self) -> str:
        """The choice as the option spells it, with the range: `density:110, range 0.5-2`."""
        text = {"scene": "scene", "density": f"density:{self.density:g}",
                "jitter": f"jitter:{self.jitter_pct:g}:{self.seed}"}[self.kind]  # fmt: skip
        if self.factor is None:
            return text
        return f"{text}, range {self.factor[0]:g}-{self.factor[1]:g}"

    def to_json(self) -> dict[str, object]:
        out: dict[str, object] = {"masses": self.kind}
        if self.kind == "density":
            out["density_kg_m3"] = self.density
        if self.kind == "jitter":
            out["jitter_pct"], out["seed"] = self.jitter_pct, self.seed
        out["mass_range_factor"] = None if self.factor is None else list(self.factor)
        return out

    @staticmethod
    def of_json(doc: Mapping[str, Any]) -> MassKnowledge:
        """The choice `to_json` wrote (a summary's `masses`)."""
        factor = doc.get("mass_range_factor")
        return MassKnowledge(doc.get("masses", "scene"),
                             density=doc.get("density_kg_m3", DEFAULT_DENSITY),
                             jitter_pct=doc.get("jitter_pct", 0.0), seed=doc.get("seed", 0),
                             factor=None if factor is None else (factor[0], factor[1]))  # fmt: skip

    def range_factor(self, scene: Scene) -> tuple[float, float] | None:
        """The factors on the told masses for a block without a range of its own: the
        option's, else the scene file's."""
        return self.factor or scene.mass_range_factor

    def masses(self, scene: Scene) -> dict[str, float]:
        """The masses the analyzers are told (kg), by block."""
        if self.kind == "density":  # not floored: a common factor must change no verdict
            return {b.name: self.density * b.w * b.h * scene.depth_of(b) for b in scene.blocks}
        if self.kind == "jitter":
            share = self.jitter_pct / 100
            return {b.name: b.mass * (1 + share * float(_stream(self.seed, scene, b.name)
                                                       .uniform(-1, 1)))
                    for b in scene.blocks}  # fmt: skip
        return {b.name: b.mass for b in scene.blocks}


SCENE = MassKnowledge()


def _stream(seed: int, scene: Scene, block: str) -> np.random.Generator:
    return np.random.default_rng([seed, zlib.crc32(scene.name.encode()),
                                  zlib.crc32(block.encode())])  # fmt: skip


def told_scene(scene: Scene, knowledge: MassKnowledge) -> Scene:
    """The scene as the analyzers know it: told masses, and every block's range written out
    (a block's own `mass_range`, else the option's factor, else the file's)."""
    if knowledge.exact:
        return scene
    masses = knowledge.masses(scene)
    factor = knowledge.range_factor(scene)
    blocks = []
    for b in scene.blocks:
        known = b.mass_range
        if known is None and factor is not None:
            known = (factor[0] * masses[b.name], factor[1] * masses[b.name])
        blocks.append(replace(b, mass=masses[b.name], mass_range=known))
    return replace(scene, blocks=tuple(blocks), mass_range_factor=None)


def told(rel: R, scene: Scene, knowledge: MassKnowledge) -> R:
    """The relations `rel` of `scene` with the masses and ranges the analyzers are told;
    `rel` itself when they are told the scene's."""
    if knowledge.exact:
        return rel
    known = told_scene(scene, knowledge)
    mass = {b.name: b.mass for b in known.blocks if b.name in rel.mass}
    ranges = {n: r for n, r in known.mass_ranges().items() if n in rel.mass}
    if isinstance(rel, Contacts):
        return replace(rel, mass=mass, mass_range=ranges, scene=known)
    return replace(rel, mass=mass, mass_range=ranges)


def parse_masses(text: str, mass_range: str | None = None, parameter: str = "masses"
                 ) -> MassKnowledge:  # fmt: skip
    """`scene`, `density[:KG_PER_M3]` or `jitter:PCT[:SEED]`, and `LO,HI` for the range; a
    one-line InputError naming the option otherwise."""
    kind, *args = text.strip().split(":")
    usage = "use scene, density[:KG_PER_M3] or jitter:PCT[:SEED]"
    if kind not in KINDS:
        raise InputError([Problem(parameter, "", f"'{text}': unknown masses '{kind}'; {usage}")])
    factor = None if mass_range is None else parse_range(mass_range)
    low, high, _ = RANGES["density"]
    if kind == "scene" and not args:
        return MassKnowledge(factor=factor)
    if kind == "density" and len(args) <= 1:
        density = DEFAULT_DENSITY if not args else _number(text, args[0], parameter, low, high,
                                                            "kg/m^3")  # fmt: skip
        return MassKnowledge("density", density=density, factor=factor)
    if kind == "jitter" and len(args) in (1, 2):
        pct = _number(text, args[0], parameter, 0.0, MAX_JITTER_PCT, "%")
        seed = 0 if len(args) == 1 else _whole(text, args[1], parameter)
        return MassKnowledge("jitter", jitter_pct=pct, seed=seed, factor=factor)
    raise InputError([Problem(parameter, "", f"'{text}': {usage}")])


def parse_range(text: str, parameter: str = "mass_range") -> tuple[float, float]:
    """`LO,HI`: factors on the told masses, 0 < LO <= HI."""
    low, high, unit = RANGES["mass_factor"]
    parts = text.split(",")
    if len(parts) != 2:
        raise InputError([Problem(parameter, "", f"'{text}': give LO,HI, two factors on the "
                                  "told masses, e.g. 0.5,2")])  # fmt: skip
    lo, hi = (_number(text, p, parameter, low, high, unit) for p in parts)
    if lo > hi:
        raise InputError([Problem(parameter, "", f"'{text}': LO is above HI")])
    return (lo, hi)


_NUMBER = re.compile(r"[-+]?(\d+(\.\d*)?|\.\d+)([eE][-+]?\d+)?", re.ASCII)


def _number(text: str, part: str, parameter: str, low: float, high: float, unit: str) -> float:
    """A number as the scene files write them (float() also takes '1_000' and '٣')."""
    value = float(part) if _NUMBER.fullmatch(part.strip()) else math.nan
    if not low <= value <= high:  # NaN fails this too
        why = f"'{text}': '{part.strip()}' is not a number from {low:g} to {high:g} ({unit})"
        raise InputError([Problem(parameter, "", why)])
    return value


def _whole(text: str, part: str, parameter: str) -> int:
    """A seed as `--seed` takes it: ASCII digits (str.isdigit passes '²', which int() refuses),
    0 to MAX_SEED."""
    digits = part.strip()
    if not re.fullmatch(r"[0-9]{1,20}", digits) or int(digits) > MAX_SEED:
        raise InputError([Problem(parameter, "", f"'{text}': the seed '{part}' is not a whole "
                                  f"number from 0 to {MAX_SEED:,}")])  # fmt: skip
    return int(digits)
