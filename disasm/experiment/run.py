"""The paper's experiment: for every block of every configuration, QS's prediction against what
the simulation shows, and PD's sequences executed.

`evaluate` predicts in this process (perception renders here), then runs one simulation per
trial, in parallel worker processes when asked. Every trial writes its own run folder (MCAP
included). The result is an `Evaluation`; `experiment/report.py` turns it into files. Nothing here depends
on how many workers ran: the same scenes and seed give the same summary.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from operator import attrgetter
from pathlib import Path
from typing import TYPE_CHECKING, Any

from ..planning import Plan
from ..reasoning import Analyzer
from ..relations import relations_of
from ..scene import Scene
from .jobs import Job, RunSettings, pd_jobs, run_all, runs_to_make, trial_jobs
from .paper import PD_TARGETS, paper_pd
from .parallel import parallel_map, usable_cores
from .predict import DEFAULT_PD_BUDGET, PredictTask, perceived_relations_of, predict_task
from .results import Config, Evaluation, PdRun, Trial

if TYPE_CHECKING:  # the simulation loads only where runs happen
    from ..sim.params import SimParams


def default_workers() -> int:
    """The cores this process may use."""
    return usable_cores()


@dataclass(frozen=True)
class Request:
    suite: str
    scenes: tuple[Scene, ...]
    mode: str
    analyzers: tuple[Analyzer, ...]  # the first one is the evaluation's own
    geometry: bool
    folder: Path
    workers: int
    seed: int
    params: SimParams
    images: bool = False
    pd_budget: int | None = DEFAULT_PD_BUDGET
    planner: str = "pd"
    cluster: str | None = None  # a Dask scheduler's address: run there, not in local processes

    @property
    def analyzer(self) -> Analyzer:
        return self.analyzers[0]


def evaluate(request: Request, on_done: Callable[[Job], None] | None = None,
             on_jobs: Callable[[int], None] | None = None,
             on_planned: Callable[[PredictTask], None] | None = None) -> Evaluation:  # fmt: skip
    """Predict (PD for every block, every analyzer, scenes in parallel), simulate every trial
    and PD sequence, and collect the evaluation."""
    relations = {}
    matches = {}
    for s in request.scenes:
        geometric = relations_of(s)
        rel = geometric if request.geometry else perceived_relations_of(s, request.params)
        relations[s.name] = rel
        matches[s.name] = set(rel.pairs()) == set(geometric.pairs())
    names = [a.name for a in request.analyzers]
    tasks = [PredictTask(s, relations[s.name], tuple(names), request.pd_budget, request.planner)
             for s in request.scenes]  # fmt: skip
    planned = parallel_map(predict_task, tasks, request.workers, on_planned,
                           attrgetter("weight"), request.cluster)  # fmt: skip
    plans_by = {n: {t.scene.name: p.plans[n] for t, p in zip(tasks, planned, strict=True)}
                for n in names}  # fmt: skip
    us = {n: 1e6 * sum(p.seconds[n] for p in planned) / max(sum(p.calls[n] for p in planned), 1)
          for n in names}  # fmt: skip
    trials = trial_jobs(request.scenes)
    pd = {
        n: pd_jobs(request.scenes, plans_by[n], "pd" if k == 0 else f"pd/{n}")
        for k, n in enumerate(names)
    }
    jobs, alias = runs_to_make(trials, pd)
    if on_jobs:
        on_jobs(len(jobs))
    settings = RunSettings(
        request.mode, request.folder, request.params, request.seed, request.images
    )
    done = run_all(jobs, settings, request.workers, on_done, request.cluster)
    results = {j.run_dir: r for j, r in zip(jobs, done, strict=True)}
    configs = {
        s.name: Config(
            s,
            tuple(
                _trial(
                    j, {n: plans_by[n][s.name][j.target].falls for n in names}, results[j.run_dir]
                )
                for j in trials
                if j.scene is s
            ),
            matches[s.name],
        )
        for s in request.scenes
    }
    pd_runs = tuple(
        _pd_run(
            j,
            plans_by[n][j.scene.name][j.target],
            n,
            results.get(alias.get(j.run_dir, "")),
            alias.get(j.run_dir, ""),
        )
        for n in names
        for j in pd[n]
    )
    return Evaluation(
        request.suite, request.mode, names[0],
        "geometry" if request.geometry else "perceived", request.seed,
        100 * request.params.moved_m, configs, pd_runs, tuple(names), us, request.planner,
    )  # fmt: skip


def _trial(job: Job, predicted_by: dict[str, tuple[str, ...]], result: dict[str, Any]) -> Trial:
    config, block = job.scene.name, job.target
    predicted = next(iter(predicted_by.values()))
    if result["error"] or not result["steps"]:
        error = result["error"] or "no step ran"
        return Trial(config, block, predicted, (), run_dir=job.run_dir, error=error,
                     predicted_by=predicted_by)  # fmt: skip
    step = result["steps"][0]
    return Trial(
        config, block, predicted, tuple(step["moved"]), dict(step["displacement_cm"]),
        tuple(step["arm_contacts"]), job.run_dir, predicted_by=predicted_by,
    )  # fmt: skip


def _pd_run(
    job: Job, plan: Plan, analyzer: str, result: dict[str, Any] | None, run_dir: str
) -> PdRun:
    config, target = job.scene.name, job.target
    case = (config, target) in PD_TARGETS
    if result is None:  # PD found no safe sequence (or ran out of calls before one)
        return PdRun(config, target, None, None, paper_case=case, analyzer=analyzer,
                     exhausted=plan.exhausted)  # fmt: skip
    moved = tuple(tuple(s["moved"]) for s in result["steps"])
    named = paper_pd(config, target, job.sequence) is not None
    return PdRun(
        config, target, job.sequence, any(moved), moved, case, named, run_dir,
        result["error"], analyzer, plan.exhausted,
    )  # fmt: skip
