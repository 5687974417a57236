"""Simulated runs: one per trial and per PD sequence, each in its own folder, run in parallel."""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from concurrent.futures import ProcessPoolExecutor
from dataclasses import dataclass
from functools import partial
from pathlib import Path
from typing import TYPE_CHECKING, Any

from ..model.scene import Scene
from ..planning import Plan
from .paper import PD_TARGETS
from .parallel import parallel_map

if TYPE_CHECKING:  # the simulation loads only where runs happen
    from ..sim.params import SimParams
    from ..sim.settled import Checkpoint, Settled, Shelf


@dataclass(frozen=True)
class Job:
    """One simulated run: the sequence taken off one configuration."""

    kind: str  # "trial" or "pd"
    scene: Scene
    target: str
    sequence: tuple[str, ...]
    run_dir: str  # relative to the evaluation's folder

    @property
    def weight(self) -> int:
        return len(self.sequence)


@dataclass(frozen=True)
class RunSettings:
    mode: str
    folder: Path | None  # None: the runs are made in memory
    params: SimParams
    seed: int
    images: bool


def run_job(
    job: Job, settings: RunSettings, start: Settled | Checkpoint | None = None,
    shelf: Shelf | None = None,
) -> dict[str, Any]:  # fmt: skip
    """Run one job (in a worker process or here) and return what the evaluation keeps; with
    `start`, from its pile settled once for all of the pile's jobs (or from a checkpoint a job
    before it left on the `shelf`)."""
    from ..errors import DisasmError
    from ..sim.runner import simulate

    command = f"disasm evaluate: {job.kind} {job.scene.name}/{job.target}"
    out_dir = None if settings.folder is None else settings.folder / job.run_dir
    try:
        out = simulate(
            job.scene, job.sequence, settings.mode,  # type: ignore[arg-type]
            out_dir=out_dir, params=settings.params, images=settings.images,
            seed=settings.seed, command=command, start=start, shelf=shelf,
        )  # fmt: skip
    except DisasmError as exc:
        return {"error": str(exc), "steps": []}
    return {
        "error": out.error,
        "steps": [
            {
                "moved": s.moved,
                "displacement_cm": {b: round(100 * d, 2) for b, d in s.displacement_m.items()},
                "arm_contacts": s.arm_contacts,
            }
            for s in out.steps
        ],
    }


def settle(scene: Scene, settings: RunSettings) -> Settled | str:
    """The pile settled and checked, for all of its runs; or why its world cannot be built."""
    from ..errors import DisasmError
    from ..sim.settled import Settled

    try:
        return Settled.of(scene, settings.params, arm=settings.mode == "arm")
    except DisasmError as exc:
        return str(exc)


def run_batch(
    batch: Sequence[Job], settings: RunSettings, start: Settled | str | None = None
) -> list[dict[str, Any]]:
    """The jobs of one pile, each from the pile settled and checked once for them all (`start`,
    or settled here); in vanish mode, each distinct beginning of their sequences simulated once
    (through checkpoints on the pile's shelf, sim/settled.Shelf)."""
    from ..sim.settled import Shelf

    start = start or settle(batch[0].scene, settings)
    if isinstance(start, str):  # the pile cannot even be built: no job of it can run
        return [{"error": start, "steps": []} for _ in batch]
    if settings.mode == "arm":  # an arm run plans all its pulls before it moves
        return [run_job(j, settings, start) for j in batch]
    shelf = Shelf(start, [j.sequence for j in batch])
    return [run_job(j, settings, shelf.start_for(j.sequence), shelf) for j in batch]


# batches per worker: enough that the last ones to finish leave no core idle for long
BATCHES_PER_WORKER = 4


def batches(jobs: Sequence[Job], mode: str, workers: int) -> list[tuple[Job, ...]]:
    """The jobs grouped by pile, so that each pile settles once for its jobs (vanish trials
    are short, and the at-rest check was most of each). A pile is split when there are too few
    piles to keep the workers busy. An arm run is long beside its settling, and an arm batch
    would finish alone at the end: arm jobs run one by one."""
    if mode == "arm":
        return [(j,) for j in jobs]
    by_pile: dict[int, list[Job]] = {}
    for j in jobs:
        by_pile.setdefault(id(j.scene), []).append(j)
    split = -(-BATCHES_PER_WORKER * workers // max(len(by_pile), 1))
    out: list[tuple[Job, ...]] = []
    for pile in by_pile.values():
        # runs that begin with the same block stay together: they share that beginning
        first: dict[str, list[Job]] = {}
        for j in pile:
            first.setdefault(j.sequence[0] if j.sequence else "", []).append(j)
        bins: list[list[Job]] = [[] for _ in range(max(1, min(split, len(first))))]
        for group in sorted(first.values(), key=lambda g: -_weight(g)):
            min(bins, key=_weight).extend(group)
        out += [tuple(b) for b in bins]
    return out


def run_all(
    jobs: Sequence[Job],
    settings: RunSettings,
    workers: int,
    on_done: Callable[[Job], None] | None = None,
    cluster: str | None = None,
    pool: ProcessPoolExecutor | None = None,
    starts: Mapping[Scene, Settled | str] | None = None,
) -> list[dict[str, Any]]:
    """Every job's result, in the order of `jobs`, whatever order they finish in (on `pool`'s
    processes, when given; from `starts`, each pile's settled world, when given)."""
    groups = batches(jobs, settings.mode, workers if cluster is None else 2 * workers)
    items = [(g, starts[g[0].scene] if starts else None) for g in groups]

    def batch_done(item: tuple[tuple[Job, ...], Any]) -> None:
        for j in item[0]:
            on_done(j)  # type: ignore[misc]

    done = parallel_map(partial(_run_item, settings=settings), items, workers,
                        batch_done if on_done else None, lambda i: _weight(i[0]), cluster,
                        pool=pool)  # fmt: skip
    results = {id(j): r for batch, rs in zip(groups, done, strict=True)
               for j, r in zip(batch, rs, strict=True)}  # fmt: skip
    return [results[id(j)] for j in jobs]


def _run_item(item: tuple[tuple[Job, ...], Settled | str | None], settings: RunSettings
              ) -> list[dict[str, Any]]:  # fmt: skip
    return run_batch(item[0], settings, item[1])


def _weight(batch: Sequence[Job]) -> int:
    """The removals a batch simulates: each distinct beginning once (and one settling)."""
    return len({j.sequence[:k] for j in batch for k in range(1, len(j.sequence) + 1)}) + 2


def trial_jobs(scenes: Sequence[Scene]) -> list[Job]:
    """A trial per block: pulled out of the intact pile."""
    return [Job("trial", s, b, (b,), f"trials/{s.name}/{b}") for s in scenes for b in s.names]


def pd_jobs(
    scenes: Sequence[Scene], plans: dict[str, dict[str, Plan]], folder: str = "pd"
) -> list[Job]:
    """PD's sequences for blocks that cannot be pulled at once (every shortest one for the
    paper's cases). A job with no sequence stands for "no safe sequence" and is not run."""
    pd: list[Job] = []
    for s in scenes:
        for b in s.names:
            plan = plans[s.name][b]
            if plan.safe:
                continue
            if plan.sequence is None:
                pd.append(Job("pd", s, b, (), ""))
                continue
            sequences = plan.solutions if (s.name, b) in PD_TARGETS else (plan.sequence,)
            for k, seq in enumerate(sequences):
                name = f"{folder}/{s.name}_{b}" + (f"_{k + 1}" if k else "")
                pd.append(Job("pd", s, b, seq, name))
    return pd


def runs_to_make(trials: list[Job], pd: dict[str, list[Job]]) -> tuple[list[Job], dict[str, str]]:
    """Each distinct run once: analyzers that plan the same sequence share its run."""
    jobs = list(trials)
    first: dict[tuple[str, tuple[str, ...]], str] = {}
    alias: dict[str, str] = {}  # a PD job's run_dir -> the run that answers it
    for job in (j for js in pd.values() for j in js if j.sequence):
        key = (job.scene.name, job.sequence)
        if key in first:
            alias[job.run_dir] = first[key]
        else:
            first[key] = alias[job.run_dir] = job.run_dir
            jobs.append(job)
    return jobs, alias
