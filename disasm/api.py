"""The public functions: plan a target, survey a pile, simulate removals, evaluate analyzers.

One argument order everywhere: `(pile, block, ...)`, `(scene, blocks, ...)`. Analyzers and
planners are given by name (`"qs"`, `"pd"`) or as objects; errors name the parameter that was
wrong, as the CLI names its options. `plan` and `survey` are the pure reasoning path (no MuJoCo,
OpenCV or SciPy unless `lp` runs); `simulate`, `evaluate` and `pile_of(..., from_render=True)`
load MuJoCo when called.
"""

from __future__ import annotations

import contextlib
from collections.abc import Callable, Iterator, Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any

from .errors import InputError, Problem, unknown_block
from .model.relations import Pile, Relations
from .model.scene import Scene, check_block_names, source_files
from .planning import Plan, get_planner
from .planning import survey as _survey
from .reasoning import Analyzer, get_analyzer

if TYPE_CHECKING:  # annotations only: these load MuJoCo
    from .experiment import Evaluation, Hooks
    from .experiment.benchmark import Benchmark
    from .model.masses import MassKnowledge
    from .sim.params import SimParams
    from .sim.runner import RunOutcome
    from .unload import Episode, Nudge

MODES = ("arm", "vanish")


def _analyzer(analyzer: str | Analyzer) -> Analyzer:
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
    chosen = _analyzer(analyzer)
    if isinstance(pile.relations, Relations):
        return search(target, pile, chosen, all_solutions, **budgets)
    # a pile in depth: the arm reaches a block only once what stands in front of it is out
    from .planning.access import reachable_plan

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
    return _survey(pile, _analyzer(analyzer))


def pile_of(scene: Scene, from_render: bool = False, params: SimParams | None = None,
            masses: MassKnowledge | None = None) -> Pile:  # fmt: skip
    """The pile the analyzers reason on: from the scene's geometry, or from what the front
    camera sees (`from_render`; rendered and segmented, every block must be found), with the
    masses (and ranges) they are told (`masses`; None: the scene's).

    Raises:
        InputError: perception did not find the scene's blocks.
    """
    from .model.masses import SCENE, told

    if not from_render:
        from .model.geometry import geometric_relations

        return Pile.of(told(geometric_relations(scene), scene, masses or SCENE))
    from .perception.seen import relations_seen
    from .sim.params import DEFAULT

    return Pile.of(told(relations_seen(scene, params or DEFAULT), scene, masses or SCENE))


def check_mode(mode: str) -> None:
    """`arm` (the arm pulls each block out) or `vanish` (it leaves the world at once)."""
    if mode not in MODES:
        raise InputError([Problem("mode", "", f"unknown mode '{mode}'; use arm or vanish")])


def simulate(
    scene: Scene, blocks: str | Sequence[str], mode: str = "arm", *, out_dir: Path | None = None,
    params: SimParams | None = None, keep_going: bool = False, pull_friction: float = 0.0,
    log: bool = True, images: bool = True, seed: int = 0, command: str = "",
    progress: Callable[[str], None] | None = None,
) -> RunOutcome:  # fmt: skip
    """Take `blocks` off `scene` in order, in MuJoCo, and report which others moved.

    Args:
        scene: the pile, e.g. `load_scene("c2")`.
        blocks: one block, or several taken off in order.
        mode: `"arm"` (the 7-DoF arm pulls each block out with its suction cup) or `"vanish"`
            (each block leaves the world at once).
        out_dir: the run's folder (scene.xml, manifest.json, run.mcap, outcome.json); None runs
            in memory and writes nothing.
        params: simulation settings (`disasm.sim.params.DEFAULT`).
        keep_going: go on after a step that made blocks move.
        pull_friction: friction of the pulled block against its neighbours (the paper's: 0).
        log, images: write run.mcap, with front-camera frames (only with `out_dir`).
        seed: recorded in the manifest (the simulation is deterministic).
        command, progress: what made the run (for the manifest) and where its news goes.

    Returns:
        The outcome: `steps` (per block: `moved`, displacements), `moved`, `collapsed`.

    Raises:
        InputError: an unknown block or mode; SimulationError: the pile is not at rest.
    """
    sequence = [blocks] if isinstance(blocks, str) else list(blocks)
    check_block_names(scene, "blocks", sequence)
    check_mode(mode)
    from .sim.params import DEFAULT
    from .sim.runner import RUN_FILES
    from .sim.runner import simulate as run

    with _claimed(out_dir, RUN_FILES, command, [scene], progress, "run"):
        return run(scene, sequence, mode, out_dir=out_dir, params=params or DEFAULT,  # type: ignore[arg-type]
                   keep_going=keep_going, pull_friction=pull_friction, log=log, images=images,
                   seed=seed, command=command, progress=progress)  # fmt: skip


@contextlib.contextmanager
def _claimed(
    out_dir: Path | None, owned: Sequence[str], command: str, scenes: Sequence[Scene],
    progress: Callable[[str], None] | None, what: str,
) -> Iterator[None]:  # fmt: skip
    """The output folder claimed (outputs.claim) for the command's length, and a line naming
    what an earlier command's files were removed; nothing without a folder."""
    if out_dir is None:
        yield
        return
    from .outputs import claim

    with claim(out_dir, owned, command=command, inputs=source_files(scenes)) as taken:
        if taken.removed and progress:
            progress(f"removed what an earlier {what} left in {out_dir}: "
                     f"{', '.join(taken.removed)}")  # fmt: skip
        yield


def evaluate(
    scenes: str | Sequence[str | Scene] = "all-configs", *, analyzers: str | Sequence[str] = "qs",
    mode: str = "arm", geometry: bool = False, out_dir: Path | None = None,
    workers: int | None = None, seed: int = 0, params: SimParams | None = None,
    images: bool = False, pd_budget: int | None = 10_000, planner: str = "pd",
    cluster: str | None = None, command: str = "", hooks: Hooks | None = None,
    masses: str = "scene", mass_range: str | None = None,
) -> Evaluation:  # fmt: skip
    """The paper's experiment on any scenes: every block pulled out of the intact pile in
    simulation against each analyzer's prediction, and PD's sequences executed.

    Args:
        scenes: `"all-configs"` (C1-C3), bundled scene names, scene files, globs, or `Scene`s.
        analyzers: one name or several (`"qs,lp"`), compared on the same trials; the first
            one's predictions are the evaluation's own.
        mode: `"arm"` or `"vanish"`, as for `simulate`.
        geometry: predict from the exact geometry instead of the front camera's render.
        out_dir: the folder for the runs and the report (report.md, summary.json, matrices);
            None evaluates in memory and writes nothing.
        workers: parallel processes (default: the usable cores).
        seed, params, images: as for `simulate`.
        pd_budget: analyzer calls the planner may make per target.
        planner: `"pd"` or `"optimal"`.
        cluster: a Dask scheduler's address to run on instead of local processes.
        command, hooks: what made the evaluation (for the manifest); progress callbacks.
        masses, mass_range: what the analyzers are told each block weighs, as `--masses`
            and `--mass-range` spell it (`model.masses`); the simulation weighs the scene's.

    Returns:
        The `Evaluation`: per configuration its trials and counts, PD's runs, `summary()`.

    Raises:
        InputError: a bad scene, analyzer, planner or mode.
    """
    from .experiment import Hooks, Request, default_workers, resolve_suite, run_evaluation
    from .model.masses import parse_masses
    from .reasoning import get_analyzers
    from .sim.params import DEFAULT

    check_mode(mode)
    chosen = get_analyzers(analyzers, "analyzer")
    get_planner(planner, "planner")
    knowledge = parse_masses(masses, mass_range)
    names = [scenes] if isinstance(scenes, str) else list(scenes)
    if all(isinstance(s, Scene) for s in names):
        specs = [s for s in names if isinstance(s, Scene)]
        suite = "+".join(s.name for s in specs)
    else:
        suite, specs = resolve_suite([str(s) for s in names])
    request = Request(
        suite=suite, scenes=tuple(specs), mode=mode, analyzers=chosen, geometry=geometry,
        folder=out_dir, workers=workers or default_workers(), seed=seed, params=params or DEFAULT,
        images=images, pd_budget=pd_budget, planner=planner, cluster=cluster, masses=knowledge,
    )  # fmt: skip
    return run_evaluation(request, command, hooks or Hooks())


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
    from .model.masses import parse_masses
    from .model.scene import DEFAULT_DENSITY
    from .sim.params import DEFAULT
    from .unload import Settings
    from .unload import unload as run

    check_mode(mode)
    knowledge = parse_masses(masses, mass_range)
    if target is not None:
        check_block_names(scene, "target", [target])
    for n in nudges:
        check_block_names(scene, "nudge", [n.block])
    check_resolvable([scene], params or DEFAULT)
    settings = Settings(
        analyzer=_analyzer(analyzer), planner=get_planner(planner, "planner"),
        analyzer_name=analyzer if isinstance(analyzer, str) else type(analyzer).__name__,
        planner_name=planner, target=target, mode=mode, max_pulls=max_pulls, max_calls=max_calls,
        accept_risk=accept_risk, nudges=tuple(nudges), density=density or DEFAULT_DENSITY,
        params=params or DEFAULT, command=command, masses=knowledge,
        log=out_dir / "episode.mcap" if out_dir is not None and log else None,
    )  # fmt: skip
    from .unload.report import EPISODE_FILES

    with _claimed(out_dir, EPISODE_FILES, command, [scene], progress, "episode"):
        episode = run(scene, settings, progress)
        if out_dir is not None:
            from .unload.report import write_episode

            write_episode(episode, out_dir)
    return episode


def check_resolvable(scenes: Sequence[Scene], params: SimParams) -> None:
    """The camera must tell the blocks apart before anything acts on what it sees: a merged
    segment would send the gripper to a block under another (perceive only warns)."""
    from .perception.segment import coarse_view_warning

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
    from .experiment import default_workers
    from .experiment.unloading import UNLOAD_BENCHMARK_FILES
    from .experiment.unloading import unload_benchmark as run
    from .model.masses import parse_masses
    from .reasoning import get_analyzers
    from .sim.params import DEFAULT

    check_mode(mode)
    names = (
        [a.strip() for a in analyzers.split(",")] if isinstance(analyzers, str) else list(analyzers)
    )
    get_analyzers(names, "analyzer")
    parse_masses(masses, mass_range)  # refused before anything is claimed
    check_resolvable(scenes, params or DEFAULT)
    with _claimed(out_dir, UNLOAD_BENCHMARK_FILES, command, scenes, None, "unload benchmark"):
        return run(scenes, names, mode, workers=workers or default_workers(),
                   max_calls=max_calls, out_dir=out_dir, command=command,
                   on_done=on_done, params=params or DEFAULT, masses=masses,
                   mass_range=mass_range)  # fmt: skip


def benchmark(
    piles: int, *, seed: int = 0, blocks: tuple[int, int] = (8, 20), style: str = "mixed",
    analyzers: str | Sequence[str] = "qs,qs+,lp,lp-nominal,lp-maxset,lp-maxset-nominal",
    mode: str = "vanish", pd_budget: int | None = 2000, planner: str = "pd",
    out_dir: Path, resume: bool = False, workers: int | None = None, cluster: str | None = None,
    max_attempts: int = 200, moved_cm: float | None = None, moved_deg: float | None = None,
    command: str = "", on_start: Callable[[int, int], None] | None = None,
    on_pile: Callable[[Any], None] | None = None, masses: str = "scene",
    mass_range: str | None = None,
) -> Benchmark:  # fmt: skip
    """Draw `piles` random piles at rest (as `generate` does) and evaluate every analyzer on
    them from the exact geometry (as `evaluate --geometry` does on their files), one pile per
    task, streaming each finished pile into `out_dir/piles.jsonl`.

    Args:
        resume: continue the benchmark already in `out_dir` (the same seed, draw, analyzers and
            settings; the pile count may grow): only missing piles are run.
        workers, cluster: local processes (default: the usable cores), or a Dask scheduler.
        on_start, on_pile: progress callbacks: (piles to run, piles already done); a pile done.
        masses, mass_range: what the analyzers are told, as for `evaluate`.

    Returns:
        The `experiment.benchmark.Benchmark`: its `evaluation` (as `evaluate` returns), the
        piles' results in order, and how many were resumed.
    """
    from .experiment import default_workers
    from .experiment.benchmark import Hooks, Spec, run_benchmark
    from .experiment.generate import STYLES, WALL_STYLE, Draw
    from .model.masses import parse_masses
    from .reasoning import check_in_depth, get_analyzers
    from .sim.params import DEFAULT
    from .sim.runner import with_thresholds

    check_mode(mode)
    names = tuple(a.name for a in get_analyzers(analyzers, "analyzer"))
    get_planner(planner, "planner")
    if style == WALL_STYLE:
        check_in_depth(names)
    if style not in (*STYLES, "mixed", WALL_STYLE):
        raise InputError([Problem("style", "", f"unknown style '{style}'")])
    params = with_thresholds(DEFAULT, moved_cm, moved_deg)
    spec = Spec(seed=seed, draw=Draw(blocks, style), analyzers=names, pd_budget=pd_budget,
                planner=planner, mode=mode, params=params, max_attempts=max_attempts,
                masses=parse_masses(masses, mass_range))  # fmt: skip
    return run_benchmark(spec, piles, out_dir, resume=resume,
                         workers=workers or default_workers(), cluster=cluster, command=command,
                         hooks=Hooks(start=on_start, done=on_pile))  # fmt: skip


def rescore(
    source: Path, analyzers: str | Sequence[str] = "qs,qs+,lp,lp-robust", *,
    masses: str = "scene", mass_range: str | None = None, out_dir: Path | None = None,
    workers: int | None = None, command: str = "", on_start: Callable[[int], None] | None = None,
    on_pile: Callable[[Any], None] | None = None,
) -> Any:  # fmt: skip
    """The piles of the benchmark in `source` (its piles.jsonl) judged again by `analyzers`,
    told the masses `masses` and `mass_range` say, against the same simulated trials.

    Returns:
        The `experiment.rescore.Rescored`: its `evaluation` (as `benchmark` returns, without
        PD runs) and, per analyzer with a witness, (over-cautious verdicts, witnesses that drop
        something in MuJoCo).
    """
    from .experiment import default_workers
    from .experiment.rescore import rescore as run
    from .model.masses import parse_masses
    from .reasoning import get_analyzers

    names = tuple(a.name for a in get_analyzers(analyzers, "analyzer"))
    knowledge = parse_masses(masses, mass_range)
    return run(Path(source), names, knowledge, out_dir=out_dir,
               workers=workers or default_workers(), command=command, on_start=on_start,
               on_pile=on_pile)  # fmt: skip


def workers_or_default(workers: int | None) -> int:
    """The worker processes a command will use."""
    from .experiment import default_workers

    return min(workers, default_workers()) if workers else default_workers()
