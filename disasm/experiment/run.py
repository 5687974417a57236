"""The paper's experiment: for every block of every configuration, QS's prediction against what
the simulation shows, and PD's sequences executed.

`evaluate` predicts in this process (perception renders here), then runs one simulation per
trial, in parallel worker processes when asked. Every trial writes its own run folder (MCAP
included). The result is an `Evaluation`; `report.py` turns it into files. Nothing here depends
on how many workers ran: the same scenes and seed give the same summary.
"""

from __future__ import annotations

import contextlib
import time
from collections.abc import Callable, Sequence
from concurrent.futures import ProcessPoolExecutor
from dataclasses import dataclass, replace
from functools import partial
from pathlib import Path
from typing import TYPE_CHECKING, Any

from ..model.contacts import Contacts
from ..model.masses import SCENE, MassKnowledge
from ..model.relations import Pile, Relations
from ..model.scene import Scene
from ..planning import Plan
from ..reasoning import Analyzer
from .jobs import Job, RunSettings, pd_jobs, run_all, runs_to_make, settle, trial_jobs
from .paper import PD_TARGETS, paper_pd
from .parallel import parallel_map, usable_cores, worker_pool
from .predict import DEFAULT_PD_BUDGET, Predicted, PredictTask, predict_task
from .results import Config, Evaluation, PdRun, Trial

if TYPE_CHECKING:  # the simulation loads only where runs happen
    from ..sim.params import SimParams


def default_workers() -> int:
    """The cores this process may use."""
    return usable_cores()


# what an evaluation writes into its folder, cleared before a new evaluation there
EVALUATION_FILES = ("summary.json", "report.md", "manifest.json", "matrix_*.png", "analyzers.png",
                    "trials", "pd")  # fmt: skip


@dataclass(frozen=True, kw_only=True)
class Request:
    """What to evaluate and how: the scenes, the analyzers compared (the first is the
    evaluation's own), the removal mode, and where the runs go (`folder` None: in memory)."""

    suite: str
    scenes: tuple[Scene, ...]
    mode: str
    analyzers: tuple[Analyzer, ...]
    geometry: bool  # predict from the exact geometry, not from the front camera's render
    folder: Path | None
    workers: int
    seed: int
    params: SimParams
    images: bool = False
    pd_budget: int | None = DEFAULT_PD_BUDGET
    planner: str = "pd"
    cluster: str | None = None  # a Dask scheduler's address: run there, not in local processes
    masses: MassKnowledge = SCENE  # what the analyzers are told (the world weighs the scene's)

    @property
    def analyzer(self) -> Analyzer:
        return self.analyzers[0]


@dataclass(frozen=True)
class Hooks:
    """What an evaluation tells its caller while it runs (for progress bars and lines)."""

    say: Callable[[str], None] | None = None  # a line of news
    planning: Callable[[int, str], None] | None = None  # planning starts: scenes, analyzers
    planned: Callable[[PredictTask], None] | None = None  # one scene planned
    jobs: Callable[[int], None] | None = None  # planning is over: this many runs follow
    done: Callable[[Job], None] | None = None  # one run finished


def run_evaluation(request: Request, command: str = "", hooks: Hooks = Hooks()) -> Evaluation:
    """`evaluate`, and with a folder its files: the runs' folders, then the report
    (report.md, matrices, manifest.json, summary.json last). What an earlier evaluation left in
    the folder is removed first."""
    if request.folder is None:
        return evaluate(request, hooks)
    from ..model.scene import source_files
    from ..outputs import claim

    inputs = source_files(request.scenes)
    with claim(request.folder, EVALUATION_FILES, command=command, inputs=inputs) as taken:
        if taken.removed and hooks.say:
            hooks.say(f"removed what an earlier evaluation left in {request.folder}: "
                      f"{', '.join(taken.removed)}")  # fmt: skip
        start = time.perf_counter()
        evaluation = evaluate(request, hooks)
        from .report import write_report

        write_report(evaluation, request.folder, time.perf_counter() - start, evaluation.runs,
                     command, request.workers, request.params.manifest())  # fmt: skip
    return evaluation


def evaluate(request: Request, hooks: Hooks = Hooks()) -> Evaluation:
    """Predict (PD for every block, every analyzer, scenes in parallel), simulate every trial
    and PD sequence, and collect the evaluation."""
    if hooks.say:
        hooks.say(
            f"predicting from {'the geometry' if request.geometry else 'the front camera'}..."
        )
    names = [a.name for a in request.analyzers]
    tasks = [PredictTask(s, None, tuple(names), request.pd_budget, request.planner,
                         request.params, perceived=not request.geometry,
                         access=request.mode == "arm", masses=request.masses)
             for s in request.scenes]  # fmt: skip
    if hooks.planning:
        hooks.planning(len(tasks), ", ".join(names))
    settings = RunSettings(request.mode, request.folder, request.params, request.seed,
                           request.images)  # fmt: skip
    items: list[PredictTask | Scene] = [*tasks, *request.scenes]
    with _pool(request) as pool:  # one set of worker processes for the plans and the runs
        # each pile is settled once, beside the planning, for all of its runs
        out = parallel_map(partial(_plan_or_settle, settings=settings), items, request.workers,
                           _planned(hooks), _weight, request.cluster, pool=pool)  # fmt: skip
        planned, starts = (
            out[: len(tasks)],
            dict(zip(request.scenes, out[len(tasks) :], strict=True)),
        )
        return _simulated(request, settings, tasks, planned, starts, hooks, pool)


def _plan_or_settle(item: PredictTask | Scene, settings: RunSettings) -> Any:
    return predict_task(item) if isinstance(item, PredictTask) else settle(item, settings)


def _weight(item: PredictTask | Scene) -> int:
    return item.weight if isinstance(item, PredictTask) else 0


def _planned(hooks: Hooks) -> Callable[[PredictTask | Scene], None] | None:
    def done(item: PredictTask | Scene) -> None:
        if isinstance(item, PredictTask) and hooks.planned:
            hooks.planned(item)

    return done


def _pool(request: Request) -> contextlib.AbstractContextManager[ProcessPoolExecutor | None]:
    local = request.cluster is None and min(request.workers, usable_cores()) > 1
    return worker_pool(request.workers) if local else contextlib.nullcontext()


def _simulated(
    request: Request, settings: RunSettings, tasks: list[PredictTask], planned: list[Predicted],
    starts: dict[Scene, Any], hooks: Hooks, pool: ProcessPoolExecutor | None,
) -> Evaluation:  # fmt: skip
    """Simulate every trial and PD sequence of the plans, and collect the evaluation."""
    names = [a.name for a in request.analyzers]
    plans_by = {n: {t.scene.name: p.plans[n] for t, p in zip(tasks, planned, strict=True)}
                for n in names}  # fmt: skip
    relations = {t.scene.name: p.relations for t, p in zip(tasks, planned, strict=True)}
    matches = {t.scene.name: p.relations_match for t, p in zip(tasks, planned, strict=True)}
    us = {n: 1e6 * sum(p.seconds[n] for p in planned) / max(sum(p.calls[n] for p in planned), 1)
          for n in names}  # fmt: skip
    runs = Runs.of(request.scenes, names, plans_by)
    if hooks.jobs:
        hooks.jobs(len(runs.jobs))
    done = run_all(runs.jobs, settings, request.workers, hooks.done, request.cluster, pool,
                   starts)  # fmt: skip
    configs, pd_runs = runs.collect(done, relations, matches)
    return Evaluation(
        suite=request.suite, mode=request.mode, analyzer=names[0],
        prediction="geometry" if request.geometry else "perceived", seed=request.seed,
        moved_cm=100 * request.params.moved_m, configs=configs, pd=pd_runs,
        analyzers=tuple(names), us_per_call=us, planner=request.planner,
        masses=request.masses.to_json(),
    )  # fmt: skip


@dataclass(frozen=True)
class Runs:
    """The simulated runs that answer the plans: a trial per block, and each analyzer's PD
    sequences (analyzers that planned the same sequence share its run)."""

    scenes: tuple[Scene, ...]
    plans_by: dict[str, dict[str, dict[str, Plan]]]  # analyzer -> scene -> block -> plan
    trials: list[Job]
    pd: dict[str, list[Job]]  # per analyzer, its PD jobs (one without a sequence is not run)
    jobs: list[Job]  # each distinct run once
    alias: dict[str, str]  # a PD job's run_dir -> the run that answers it

    @staticmethod
    def of(scenes: Sequence[Scene], names: Sequence[str],
           plans_by: dict[str, dict[str, dict[str, Plan]]]) -> Runs:  # fmt: skip
        trials = trial_jobs(scenes)
        pd = {n: pd_jobs(scenes, plans_by[n], "pd" if k == 0 else f"pd/{n}")
              for k, n in enumerate(names)}  # fmt: skip
        jobs, alias = runs_to_make(trials, pd)
        return Runs(tuple(scenes), plans_by, trials, pd, jobs, alias)

    def collect(
        self, done: Sequence[dict[str, Any]], relations: dict[str, Relations | Contacts],
        matches: dict[str, bool],
    ) -> tuple[dict[str, Config], tuple[PdRun, ...]]:  # fmt: skip
        """The configurations' trials and the PD runs, from the results of `jobs`."""
        results = {j.run_dir: r for j, r in zip(self.jobs, done, strict=True)}
        names = list(self.plans_by)

        def trial(j: Job) -> Trial:
            falls = {n: self.plans_by[n][j.scene.name][j.target].falls for n in names}
            return _with_cascades(_trial(j, falls, results[j.run_dir]), relations[j.scene.name])

        configs = {s.name: Config(s, tuple(trial(j) for j in self.trials if j.scene is s),
                                  matches[s.name]) for s in self.scenes}  # fmt: skip
        pd_runs = tuple(
            _pd_run(j, self.plans_by[n][j.scene.name][j.target], n,
                    results.get(self.alias.get(j.run_dir, "")), self.alias.get(j.run_dir, ""))
            for n in names for j in self.pd[n]
        )  # fmt: skip
        return configs, pd_runs


def _with_cascades(trial: Trial, rel: Relations | Contacts) -> Trial:
    """Mark, per analyzer that predicted a collapse but fewer blocks than fell, whether every
    block it missed is one the exact statics keeps standing (lp-nominal's collapse
    mechanism leaves it at rest): then it was knocked down by the falling ones, a cascade no
    statics can predict. A missed block that the mechanism moves is the analyzer's own error."""
    short = {name: set(trial.observed) - set(p) for name, p in trial.predicted_by.items()
             if p and set(trial.observed) - set(p)}  # fmt: skip
    if trial.error or not short:
        return trial
    from ..reasoning import ANALYZERS

    moves = ANALYZERS["lp-nominal"].falls(Pile.of(rel), trial.block)  # once per trial
    cascade = {name: not (moves & missed) for name, missed in short.items()}
    own = cascade.get(next(iter(trial.predicted_by)), False)
    return replace(trial, cascade_by=cascade, cascade=own)


def _trial(job: Job, predicted_by: dict[str, tuple[str, ...]], result: dict[str, Any]) -> Trial:
    config, block = job.scene.name, job.target
    predicted = next(iter(predicted_by.values()))
    if result["error"] or not result["steps"]:
        error = result["error"] or "no step ran"
        return Trial(config=config, block=block, predicted=predicted, observed=(),
                     run_dir=job.run_dir, error=error, predicted_by=predicted_by)  # fmt: skip
    step = result["steps"][0]
    return Trial(
        config=config, block=block, predicted=predicted, observed=tuple(step["moved"]),
        displacement_cm=dict(step["displacement_cm"]), arm_contacts=tuple(step["arm_contacts"]),
        run_dir=job.run_dir, predicted_by=predicted_by,
    )  # fmt: skip


def _pd_run(
    job: Job, plan: Plan, analyzer: str, result: dict[str, Any] | None, run_dir: str
) -> PdRun:
    config, target = job.scene.name, job.target
    case = (config, target) in PD_TARGETS
    if result is None:  # PD found no safe sequence (or ran out of calls before one)
        return PdRun(config=config, target=target, sequence=None, collapsed=None,
                     paper_case=case, analyzer=analyzer, exhausted=plan.exhausted)  # fmt: skip
    moved = tuple(tuple(s["moved"]) for s in result["steps"])
    named = paper_pd(config, target, job.sequence) is not None
    return PdRun(
        config=config, target=target, sequence=job.sequence, collapsed=any(moved),
        moved_at_step=moved, paper_case=case, paper_sequence=named, run_dir=run_dir,
        error=result["error"], analyzer=analyzer, exhausted=plan.exhausted,
    )  # fmt: skip
