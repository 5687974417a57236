"""The reasoning path: the pile an analyzer reads, what falls when a block is pulled, and
the shortest safe sequence (no MuJoCo, OpenCV or SciPy unless `lp` runs or the pile is read from
the camera)."""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

from ..errors import InputError, Problem, unknown_block
from ..model.contacts import Contacts
from ..model.relations import Pile, Relations
from ..model.scene import Scene
from ..planning import Plan, get_planner
from ..planning import survey as _survey
from ..reasoning import Analyzer, get_analyzer

if TYPE_CHECKING:
    from ..model.masses import MassKnowledge
    from ..sim.params import SimParams


def analyzer_of(analyzer: str | Analyzer) -> Analyzer:
    """An analyzer given by name (the error names the parameter `analyzer`) or as itself."""
    return get_analyzer(analyzer, "analyzer") if isinstance(analyzer, str) else analyzer


def plan(
    pile: Pile, target: str, analyzer: str | Analyzer = "qs", planner: str = "pd", *,
    all_solutions: bool = False, **budgets: Any,
) -> Plan:  # fmt: skip
    """A shortest safe sequence of pulls that ends with `target` (the paper's PD, Alg. 4).

    Args:
        pile: the pile, e.g. `Pile.of(relations_of(load_scene("c2")))`.
        target: the block to pull out.
        analyzer: `"qs"` (the paper's QS), `"qs-literal"`, `"qs+"`, `"lp"`, `"lp-nominal"`,
            `"lp-maxset"`, `"lp-maxset-nominal"`, or an analyzer object.
        planner: `"pd"` (the paper's brute force over orderings) or `"optimal"` (a search over
            sets: the same answer, far fewer calls).
        all_solutions: also collect every other shortest sequence (`Plan.solutions`).
        **budgets: `max_calls`, `max_seconds` (both planners); `max_sequences` (PD only).

    Returns:
        The plan: `sequence` (None when no safe sequence exists or a budget ran out; see
        `exhausted`), `falls` (what pulling the target now would drop), `failed`, `analyzer_calls`.

    Raises:
        InputError: an unknown target, analyzer or planner.
    """
    if target not in pile.present:
        raise unknown_block("target", target, pile.ordered(pile.present), "the pile")
    search = get_planner(planner, "planner")
    chosen = analyzer_of(analyzer)
    if isinstance(pile.relations, Relations):
        return search(target, pile, chosen, all_solutions, **budgets)
    # a pile in depth: the arm reaches a block only once what stands in front of it is out
    from ..planning.access import reachable_plan

    return reachable_plan(search, target, pile, chosen, all_solutions, **budgets)


def survey(pile: Pile, analyzer: str | Analyzer = "qs") -> dict[str, tuple[str, ...]]:
    """For every block of the pile, what falls if it is pulled now (empty: safe).

    Args:
        pile: the pile.
        analyzer: a name (as for `plan`) or an analyzer object.

    Returns:
        Block name -> the blocks that would fall, both in scene order.

    Raises:
        InputError: an unknown analyzer.
    """
    return _survey(pile, analyzer_of(analyzer))


def standing(scene: Scene, rel: Relations | Contacts) -> None:
    """Refuse a scene whose pile cannot stand with nothing pulled (`reasoning.intact`), in one
    line naming the file and the first block that falls."""
    from ..reasoning.intact import intact_falls

    falls = intact_falls(rel)
    if falls:
        names = [b for b in scene.names if b in falls]
        why = (f"the pile cannot stand as given: with nothing pulled, {', '.join(names)} "
               f"{'falls' if len(names) == 1 else 'fall'} (rigid-block statics with the scene's "
               "friction on every contact), so no verdict on it would mean anything; fix the "
               "geometry (docs/scene-format.md)")  # fmt: skip
        raise InputError([Problem(scene.where(scene.block(names[0])), "", why)])


def pile_of(scene: Scene, from_render: bool = False, params: SimParams | None = None,
            masses: MassKnowledge | None = None) -> Pile:  # fmt: skip
    """The pile the analyzers reason on: from the scene's geometry, or from what the front
    camera sees (`from_render`; rendered and segmented, every block must be found), with the
    masses (and ranges) they are told (`masses`; None: the scene's).

    Raises:
        InputError: the scene cannot stand as given (no verdict means anything on it), or
            perception did not find the scene's blocks.
    """
    from ..model.geometry import geometric_relations
    from ..model.masses import SCENE, told

    exact = geometric_relations(scene)
    standing(scene, exact)
    if not from_render:
        return Pile.of(told(exact, scene, masses or SCENE))
    from ..perception.seen import relations_seen
    from ..sim.params import DEFAULT

    return Pile.of(told(relations_seen(scene, params or DEFAULT), scene, masses or SCENE))
