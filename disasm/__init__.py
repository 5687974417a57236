"""disasm: which blocks of a pile can be pulled out without a collapse.

The public API, for notebooks and scripts:

    >>> import disasm
    >>> pile = disasm.Pile.of(disasm.relations_of(disasm.load_scene("c2")))
    >>> disasm.plan(pile, "b2").sequence
    ('b6', 'b7', 'b5', 'b2')
    >>> disasm.survey(pile)["b10"]  # QS calls b10 safe (the simulation disagrees)
    ()

`load_scene` reads and validates a scene file (or a bundled scene: c1, c2, c3) into a `Scene`;
`relations_of` draws its bitmap and reads the lies_on relations from it; a `Pile` is what the
analyzers reason on (`pile_of(scene)` makes one, from the geometry or from the camera's render).
`plan` is the paper's PD (Alg. 4; or `planner="optimal"`), `survey` runs an analyzer (QS,
Alg. 1-3, by default; `QS`, `QSPlus`, `LP` are the analyzer classes) on every block.
`simulate` takes blocks off in MuJoCo (in memory unless given `out_dir`) and returns a
`RunOutcome`; `evaluate` runs the paper's experiment and returns an `Evaluation`;
`benchmark` draws random piles and evaluates them in one go, resumably (a `Benchmark`).
Every error is a `DisasmError` whose message names what was wrong. `versions()` says what
produced a result.

Importing disasm loads nothing heavy: the names load on first use, and the reasoning path never
loads MuJoCo, OpenCV or SciPy (the `lp` analyzer loads SciPy when it runs; `simulate` and
`evaluate` load MuJoCo).
"""

from __future__ import annotations

import importlib
from typing import Any

# the one place the version is written: pyproject reads it from here (importlib.metadata would
# say the same, and cost every start of the CLI 30 ms)
__version__ = "0.1.0"

# public name -> the module that holds it
_HOMES = {
    "load_scene": "model.scene_file", "parse_scene": "model.scene_file", "Scene": "model.scene",
    "Block": "model.scene",
    "relations_of": "model.relations", "Relations": "model.relations", "Pile": "model.relations",
    "get_analyzer": "reasoning", "get_analyzers": "reasoning", "Analyzer": "reasoning",
    "ANALYZERS": "reasoning", "QS": "reasoning", "QSPlus": "reasoning", "LP": "reasoning",
    "MaxSetLP": "reasoning",
    "plan": "api", "survey": "api", "pile_of": "api", "simulate": "api", "evaluate": "api",
    "benchmark": "api", "Benchmark": "experiment.benchmark",
    "unload": "api", "unload_order": "planning.unload", "UnloadPlan": "planning.unload",
    "Episode": "unload",
    "Plan": "planning", "Survey": "planning",
    "RunOutcome": "sim.runner", "Evaluation": "experiment",
    "DisasmError": "errors", "InputError": "errors", "SceneError": "errors",
    "versions": "provenance",
}  # fmt: skip

__all__ = sorted(_HOMES)


def __getattr__(name: str) -> Any:
    if name in _HOMES:
        value = getattr(importlib.import_module(f".{_HOMES[name]}", __name__), name)
        globals()[name] = value  # once loaded, a plain attribute
        return value
    raise AttributeError(f"module 'disasm' has no attribute {name!r}")


def __dir__() -> list[str]:
    return sorted([*globals(), *__all__])
