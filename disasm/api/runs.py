"""Runs in MuJoCo and the experiments built on them: simulate, evaluate, benchmark, rescore."""

from __future__ import annotations

import contextlib
from collections.abc import Callable, Iterator, Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any

from ..errors import InputError, Problem
from ..model.scene import Scene, check_block_names, source_files
from ..planning import get_planner

if TYPE_CHECKING:  # annotations only: these load MuJoCo
    from ..experiment import Evaluation, Hooks
    from ..experiment.benchmark import Benchmark
    from ..sim.params import SimParams
    from ..sim.runner import RunOutcome

MODES = ("arm", "vanish")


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
    from ..sim.params import DEFAULT
    from ..sim.runner import RUN_FILES
    from ..sim.runner import simulate as run

    with claimed(out_dir, RUN_FILES, command, [scene], progress, "run"):
        return run(scene, sequence, mode, out_dir=out_dir, params=params or DEFAULT,  # type: ignore[arg-type]
                   keep_going=keep_going, pull_friction=pull_friction, log=log, images=images,
                   seed=seed, command=command, progress=progress)  # fmt: skip


@contextlib.contextmanager
def claimed(
    out_dir: Path | None, owned: Sequence[str], command: str, scenes: Sequence[Scene],
    progress: Callable[[str], None] | None, what: str,
) -> Iterator[None]:  # fmt: skip
    """The output folder claimed (outputs.claim) for the command's length, and a line naming
    what an earlier command's files were removed; nothing without a folder."""
    if out_dir is None:
        yield
        return
    from ..outputs import claim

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
    from ..experiment import Hooks, Request, default_workers, resolve_suite, run_evaluation
    from ..model.masses import parse_masses
    from ..reasoning import get_analyzers
    from ..sim.params import DEFAULT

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
    from ..experiment import default_workers
    from ..experiment.benchmark import Hooks, Spec, run_benchmark
    from ..experiment.generate import STYLES, WALL_STYLE, Draw
    from ..model.masses import parse_masses
    from ..reasoning import check_in_depth, get_analyzers
    from ..sim.params import DEFAULT
    from ..sim.runner import with_thresholds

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
    from ..experiment import default_workers
    from ..experiment.rescore import rescore as run
    from ..model.masses import parse_masses
    from ..reasoning import get_analyzers

    names = tuple(a.name for a in get_analyzers(analyzers, "analyzer"))
    knowledge = parse_masses(masses, mass_range)
    return run(Path(source), names, knowledge, out_dir=out_dir,
               workers=workers or default_workers(), command=command, on_start=on_start,
               on_pile=on_pile)  # fmt: skip


def workers_or_default(workers: int | None) -> int:
    """The worker processes a command will use."""
    from ..experiment import default_workers

    return min(workers, default_workers()) if workers else default_workers()
