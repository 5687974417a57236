"""Predictions: every analyzer's plan for every block of a scene, timed, from the geometry or
from what the front camera sees.
"""

from __future__ import annotations

import time
from dataclasses import dataclass
from functools import partial
from typing import TYPE_CHECKING

from ..model.contacts import Contacts
from ..model.geometry import geometric_relations
from ..model.masses import SCENE, MassKnowledge, told
from ..model.relations import Pile, Relations, relations_of
from ..model.scene import Scene
from ..planning import Plan, get_planner, pile_dec
from ..reasoning import Analyzer
from .paper import PD_TARGETS

if TYPE_CHECKING:  # the simulation loads only where runs happen
    from ..sim.params import SimParams


DEFAULT_PD_BUDGET = 10_000  # analyzer calls per PD target


def predict(
    scene: Scene, analyzer: Analyzer, relations: Relations | Contacts,
    budget: int | None = DEFAULT_PD_BUDGET, planner: str = "pd", access: bool = False,
) -> dict[str, Plan]:  # fmt: skip
    """The planner's plan (with the analyzer's fall set) for every block; the paper's PD
    cases get every shortest solution, so both C3/b11 orders can be executed. With `access`
    (the arm pulls), a block behind others in a pile in depth is planned with them out first
    (`planning.access.Reachable`)."""
    from ..planning.access import reachable_plan

    pile = Pile.of(relations)
    search = get_planner(planner)
    # PD also needs a bound on the orderings it enumerates, and its failed lists (up to
    # millions of sequences) are not kept: nothing here reads them
    extra = {"max_sequences": None if budget is None else 100 * budget, "keep_failed": False}
    options = {"max_calls": budget, **(extra if search is pile_dec else {})}
    plan = partial(reachable_plan, search) if access and scene.in_depth else search
    return {b: plan(b, pile, analyzer, (scene.name, b) in PD_TARGETS, **options)
            for b in pile.present}  # fmt: skip


def time_calls(analyzer: Analyzer, rel: Relations | Contacts) -> tuple[float, int]:
    """Seconds for one call per block of an intact pile, and the calls made. Run before
    planning, so no cache answers for the analyzer (and planning then reuses the answers)."""
    pile = Pile.of(rel)
    start = time.perf_counter()
    for b in rel.names:
        analyzer.falls(pile, b)
    return time.perf_counter() - start, len(rel.names)


@dataclass(frozen=True)
class PredictTask:
    """Every analyzer's plans for one scene: a unit of work for a worker process. `relations`
    are the scene's geometric ones; without them the task reads them itself, in the worker:
    from the geometry, or with `perceived` from the front camera's render (with `params`'
    camera)."""

    scene: Scene
    relations: Relations | Contacts | None
    analyzers: tuple[str, ...]
    budget: int | None
    planner: str = "pd"
    params: SimParams | None = None
    perceived: bool = False
    access: bool = False  # the arm pulls: `predict`'s access
    masses: MassKnowledge = SCENE  # what the analyzers are told (the world weighs the scene's)

    @property
    def weight(self) -> int:
        return len(self.scene.blocks)


@dataclass(frozen=True)
class Predicted:
    """One scene's plans per analyzer, and what the timed calls took."""

    plans: dict[str, dict[str, Plan]]
    seconds: dict[str, float]
    calls: dict[str, int]
    relations: Relations | Contacts  # what the plans were made on
    relations_match: bool  # they are the geometric ones


def predict_task(task: PredictTask) -> Predicted:
    from ..reasoning import ANALYZERS

    geometric = task.relations or (None if task.perceived else geometric_relations(task.scene))
    rel: Relations | Contacts
    if geometric is not None:
        rel, match = geometric, True
    else:
        seen = _seen(task.scene, task.params)
        rel, match = seen, set(seen.pairs()) == set(relations_of(task.scene).pairs())
    rel = told(rel, task.scene, task.masses)
    plans, seconds, calls = {}, {}, {}
    for a in task.analyzers:
        seconds[a], calls[a] = time_calls(ANALYZERS[a], rel)
        plans[a] = predict(task.scene, ANALYZERS[a], rel, task.budget, task.planner, task.access)
    return Predicted(plans, seconds, calls, rel, match)


def _seen(scene: Scene, params: SimParams | None) -> Relations:
    from ..perception.seen import relations_seen  # renders: only when asked for
    from ..sim.params import DEFAULT

    return relations_seen(scene, params or DEFAULT)
