"""The public functions: plan a target, survey a pile, simulate removals, evaluate analyzers.

One argument order everywhere: `(pile, block, ...)`, `(scene, blocks, ...)`. Analyzers and
planners are given by name (`"qs"`, `"pd"`) or as objects; errors name the parameter that was
wrong, as the CLI names its options. `plan` and `survey` are the pure reasoning path (no MuJoCo,
OpenCV or SciPy unless `lp` runs); `simulate`, `evaluate` and `pile_of(..., from_render=True)`
load MuJoCo when called.

They live by what they run: `piles` (the reasoning path), `runs` (MuJoCo runs and the
experiments made of them) and `unloading` (the closed loop and its benchmark).
"""

from .piles import pile_of, plan, survey
from .runs import MODES, benchmark, check_mode, evaluate, rescore, simulate, workers_or_default
from .unloading import check_resolvable, unload, unload_benchmark

__all__ = [
    "MODES", "benchmark", "check_mode", "check_resolvable", "evaluate", "pile_of", "plan",
    "rescore", "simulate", "survey", "unload", "unload_benchmark", "workers_or_default",
]  # fmt: skip
