"""Unloading in closed loop: look, decide, pull, look again; and its benchmark."""

from __future__ import annotations

from collections.abc import Callable, Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any

from ..errors import InputError, Problem
from ..model.scene import Scene, check_block_names
from ..planning import get_planner
from ..reasoning import Analyzer
from .piles import analyzer_of
from .runs import check_mode, claimed

if TYPE_CHECKING:
    from ..sim.params import SimParams
    from ..unload import Episode, Nudge


def unload(
    scene: Scene, target: str | None = None, analyzer: str | Analyzer = "lp",
    planner: str = "pd", mode: str = "vanish", *, max_pulls: int | None = None,
    max_calls: int | None = 200_000,
    accept_risk: bool = False, nudges: Sequence[Nudge] = (), density: float | None = None,
    out_dir: Path | None = None, log: bool = True, params: SimParams | None = None,
    command: str = "", progress: Callable[[str], None] | None = None, masses: str = "scene",
    mass_range: str | None = None,
) -> Episode:  # fmt: skip
    """Take a pile apart from the camera in MuJoCo: look, decide, pull, look again.

    Args:
        scene: the pile as it stands at the start (what the robot is told).
        target: the block to get out (the planner's sequence, replanned after every pull);
            None unloads everything (an order searched over what remains).
        analyzer, planner: as for `plan`; they reason on what the camera sees.
        mode: `"vanish"` or `"arm"`, as for `simulate`.
        max_pulls: stop after this many pulls.
        max_calls: analyzer calls each search may make (`Episode.exhausted` says if one ran out).
        accept_risk: when no block is safe, pull the one with the smallest predicted fall set.
        nudges: test hooks that shift a block between two steps (`disasm.unload.Nudge`).
        density: kg/m^3 for blocks the camera finds that the scene does not name.
        masses, mass_range: what the analyzer is told of the scene's blocks, as for
            `evaluate` (the world weighs the scene's masses).
        out_dir: the episode's folder (episode.json, report.md, strip.png, episode.mcap unless
            `log` is off); None writes nothing.
        params: simulation settings; command, progress: what started it (for the log's
            manifest) and where its news goes.

    Returns:
        The `Episode`: its steps (pulled, predicted, moved, seen, replanned), `stop`, `clean`.

    Raises:
        InputError: an unknown target, analyzer, planner or mode; SimulationError: the pile is
        not at rest.
    """
    from ..model.masses import parse_masses
    from ..model.scene import DEFAULT_DENSITY
    from ..sim.params import DEFAULT
    from ..unload import Settings
    from ..unload import unload as run

    check_mode(mode)
    knowledge = parse_masses(masses, mass_range)
    if target is not None:
        check_block_names(scene, "target", [target])
    for n in nudges:
        check_block_names(scene, "nudge", [n.block])
    check_resolvable([scene], params or DEFAULT)
    settings = Settings(
        analyzer=analyzer_of(analyzer), planner=get_planner(planner, "planner"),
        analyzer_name=analyzer if isinstance(analyzer, str) else type(analyzer).__name__,
        planner_name=planner, target=target, mode=mode, max_pulls=max_pulls, max_calls=max_calls,
        accept_risk=accept_risk, nudges=tuple(nudges), density=density or DEFAULT_DENSITY,
        params=params or DEFAULT, command=command, masses=knowledge,
        log=out_dir / "episode.mcap" if out_dir is not None and log else None,
    )  # fmt: skip
    from ..unload.report import EPISODE_FILES

    with claimed(out_dir, EPISODE_FILES, command, [scene], progress, "episode"):
        episode = run(scene, settings, progress)
        if out_dir is not None:
            from ..unload.report import write_episode

            write_episode(episode, out_dir)
    return episode


def check_resolvable(scenes: Sequence[Scene], params: SimParams) -> None:
    """The camera must tell the blocks apart before anything acts on what it sees: a merged
    segment would send the gripper to a block under another (perceive only warns)."""
    from ..perception.segment import coarse_view_warning

    problems = []
    for scene in scenes:
        why = coarse_view_warning(scene, params)
        if why:
            message = f"the camera cannot tell its blocks apart ({why}); unload acts only on "
            problems.append(Problem(scene.source or scene.name, "", message + "what it sees"))
    if problems:
        raise InputError(problems)


def unload_benchmark(
    scenes: Sequence[Scene], analyzers: str | Sequence[str] = ("qs", "qs+", "lp", "none"),
    mode: str = "vanish", *, workers: int | None = None, max_calls: int = 20_000,
    out_dir: Path | None = None, command: str = "", on_done: Callable[[Any], None] | None = None,
    params: SimParams | None = None, masses: str = "scene", mass_range: str | None = None,
) -> list[Any]:  # fmt: skip
    """Unload every scene with every analyzer (closed loop, no nudges) and count how it went.

    Returns:
        One `experiment.unloading.Row` per analyzer: piles unloaded with no collapse, blocks
        lost to collapses, pulls, replans, stops for lack of a safe block, wall time.
    """
    from ..experiment import default_workers
    from ..experiment.unloading import UNLOAD_BENCHMARK_FILES
    from ..experiment.unloading import unload_benchmark as run
    from ..model.masses import parse_masses
    from ..reasoning import get_analyzers
    from ..sim.params import DEFAULT

    check_mode(mode)
    names = (
        [a.strip() for a in analyzers.split(",")] if isinstance(analyzers, str) else list(analyzers)
    )
    get_analyzers(names, "analyzer")
    parse_masses(masses, mass_range)  # refused before anything is claimed
    check_resolvable(scenes, params or DEFAULT)
    with claimed(out_dir, UNLOAD_BENCHMARK_FILES, command, scenes, None, "unload benchmark"):
        return run(scenes, names, mode, workers=workers or default_workers(),
                   max_calls=max_calls, out_dir=out_dir, command=command,
                   on_done=on_done, params=params or DEFAULT, masses=masses,
                   mass_range=mass_range)  # fmt: skip
