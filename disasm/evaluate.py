"""The paper's experiment: for every block of every configuration, QS's prediction against what
the simulation shows, and PD's sequences executed.

`evaluate` predicts in this process (perception renders here), then runs one simulation per
trial, in parallel worker processes when asked. Every trial writes its own run folder (MCAP
included). The result is an `Evaluation`; `report.py` turns it into files. Nothing here depends
on how many workers ran: the same scenes and seed give the same summary.
"""

from __future__ import annotations

import glob
import time
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from functools import partial
from operator import attrgetter
from pathlib import Path
from typing import TYPE_CHECKING, Any

from .errors import InputError, Problem, SceneError
from .paper import PD_TARGETS, Comparison, compare_all, paper_pd
from .parallel import parallel_map, usable_cores
from .planners import get_planner
from .planning import Plan, pile_dec
from .provenance import SCHEMA_VERSION, versions
from .reasoning import Analyzer
from .relations import Pile, Relations, relations_of
from .scene import Scene, bundled_scene_names, load_scene

if TYPE_CHECKING:  # the simulation loads only where runs happen
    from .sim.params import SimParams

SUITES = {"all-configs": ("c1", "c2", "c3")}


@dataclass(frozen=True)
class Trial:
    """One block pulled out of the intact pile: predicted against observed falls."""

    config: str
    block: str
    predicted: tuple[str, ...]  # the analyzer's fall set, the pulled block excluded
    observed: tuple[str, ...]  # blocks the simulation moved beyond the thresholds
    displacement_cm: dict[str, float] = field(default_factory=dict)  # every other block
    arm_contacts: tuple[str, ...] = ()
    run_dir: str = ""  # relative to the evaluation's folder
    error: str | None = None  # the run could not be completed (block out of reach, ...)
    predicted_by: Mapping[str, tuple[str, ...]] = field(default_factory=dict)  # every analyzer's


@dataclass(frozen=True)
class PdRun:
    """PD's sequence for a target that cannot be pulled at once, executed."""

    config: str
    target: str
    sequence: tuple[str, ...] | None  # None: PD found no safe sequence (nothing to execute)
    collapsed: bool | None
    moved_at_step: tuple[tuple[str, ...], ...] = ()  # per executed step; stops at a collapse
    paper_case: bool = False
    paper_sequence: bool = False  # the sequence is one the paper names for this case
    run_dir: str = ""
    error: str | None = None
    analyzer: str = ""  # whose plan this is
    exhausted: bool = False  # PD ran out of its call budget (then sequence is None)


@dataclass(frozen=True)
class Counts:
    trials: int
    safe_predicted: int
    safe_observed: int
    correct_safe: int  # predicted safe, nothing fell
    dangerous: int  # predicted safe, something fell
    over_cautious: int  # predicted a fall, nothing fell
    exact: int  # the predicted fall set is the observed one
    errors: int = 0  # trials that did not complete (left out of the other counts)

    @classmethod
    def of(cls, trials: Sequence[Trial], analyzer: str | None = None) -> Counts:
        """Counts of the trials' own predictions, or of `analyzer`'s."""
        done = [t for t in trials if t.error is None]
        predicted = [t.predicted_by[analyzer] if analyzer else t.predicted for t in done]
        p = [not x for x in predicted]
        o = [not t.observed for t in done]
        return cls(
            trials=len(done),
            safe_predicted=sum(p),
            safe_observed=sum(o),
            correct_safe=sum(a and b for a, b in zip(p, o, strict=True)),
            dangerous=sum(a and not b for a, b in zip(p, o, strict=True)),
            over_cautious=sum(b and not a for a, b in zip(p, o, strict=True)),
            exact=sum(set(x) == set(t.observed) for x, t in zip(predicted, done, strict=True)),
            errors=len(trials) - len(done),
        )

    def to_json(self) -> dict[str, int]:
        return dict(self.__dict__)


@dataclass(frozen=True)
class Config:
    scene: Scene
    trials: tuple[Trial, ...]
    relations_match: bool  # the relations the predictions used equal the geometric ones

    @property
    def counts(self) -> Counts:
        return Counts.of(self.trials)


@dataclass(frozen=True)
class Evaluation:
    suite: str
    mode: str
    analyzer: str
    prediction: str  # "perceived" or "geometry"
    seed: int
    moved_cm: float
    configs: dict[str, Config]
    pd: tuple[PdRun, ...]  # the first analyzer's runs first, then each other's
    analyzers: tuple[str, ...] = ()  # all compared, the first is `analyzer`
    us_per_call: Mapping[str, float] = field(default_factory=dict)  # measured, not repeatable
    planner: str = "pd"

    def pd_of(self, analyzer: str) -> tuple[PdRun, ...]:
        return tuple(r for r in self.pd if r.analyzer == analyzer)

    def counts_of(self, analyzer: str) -> Counts:
        """One analyzer's counts over every trial of every configuration."""
        return Counts.of([t for c in self.configs.values() for t in c.trials], analyzer)

    def comparison(self) -> dict[str, dict[str, Any]]:
        """Per analyzer: trials, exact, dangerous, over_cautious, us_per_call and PD."""
        out = {}
        for name in self.analyzers:
            c = self.counts_of(name)
            out[name] = {
                "trials": c.trials, "exact": c.exact, "dangerous": c.dangerous,
                "over_cautious": c.over_cautious, "correct_safe": c.correct_safe,
                "us_per_call": round(self.us_per_call.get(name, 0.0), 1),
                "pd": pd_counts(self.pd_of(name)),
                "pd_collapses": [_collapse(r) for r in self.pd_of(name) if r.collapsed],
            }  # fmt: skip
        return out

    @property
    def paper(self) -> list[Comparison]:
        trials = {
            n: {t.block: t for t in c.trials if t.error is None} for n, c in self.configs.items()
        }
        source = " (perceived)" if self.prediction == "perceived" else ""
        return compare_all(trials, self.moved_cm, source)

    def summary(self) -> dict[str, Any]:
        """The summary.json object. A rerun gives the same one but for `us_per_call`, the only
        measured time in it."""
        return {
            "schema_version": SCHEMA_VERSION,
            "versions": versions(),
            "suite": self.suite,
            "mode": self.mode,
            "analyzer": self.analyzer,
            "planner": self.planner,
            "prediction": self.prediction,
            "seed": self.seed,
            "moved_cm": self.moved_cm,
            "configs": {name: _config_json(c) for name, c in self.configs.items()},
            "pd": [_pd_json(r) for r in self.pd_of(self.analyzer)],
            "analyzers": self.comparison(),
            "paper": [
                {
                    "config": c.verdict.config,
                    "block": c.verdict.block,
                    "paper": c.verdict.says,
                    "ours": c.ours,
                    "match": c.match,
                    "reason": c.reason,
                }
                for c in self.paper
            ],
        }


def pd_counts(runs: Sequence[PdRun]) -> dict[str, int]:
    """How one analyzer's PD fared: plans made, and their sequences executed."""
    executed = [r for r in runs if r.sequence and r.error is None and r.collapsed is not None]
    return {
        "targets": len({(r.config, r.target) for r in runs}),
        "no_sequence": sum(r.sequence is None and not r.exhausted for r in runs),
        "over_budget": sum(r.exhausted for r in runs),
        "executed": len(executed),
        "clean": sum(not r.collapsed for r in executed),
        "errors": sum(r.error is not None for r in runs),
    }


def _collapse(r: PdRun) -> dict[str, Any]:
    step = next(i for i, m in enumerate(r.moved_at_step) if m)
    return {"config": r.config, "target": r.target, "sequence": list(r.sequence or ()),
            "step": step + 1, "moved": list(r.moved_at_step[step]), "run": r.run_dir}  # fmt: skip


def _config_json(c: Config) -> dict[str, Any]:
    trials = {
        t.block: {
            "predicted": list(t.predicted),
            **(
                {"predicted_by": {k: list(v) for k, v in t.predicted_by.items()}}
                if len(t.predicted_by) > 1
                else {}
            ),
            "observed": list(t.observed),
            "run": t.run_dir,
            **({"error": t.error} if t.error else {}),
            **({"arm_contacts": list(t.arm_contacts)} if t.arm_contacts else {}),
        }
        for t in c.trials
    }
    return {"trials": trials, "counts": c.counts.to_json(), "relations_match": c.relations_match}


def _pd_json(r: PdRun) -> dict[str, Any]:
    return {
        "config": r.config,
        "target": r.target,
        "sequence": list(r.sequence) if r.sequence else None,
        "collapsed": r.collapsed,
        "moved_at_step": [list(m) for m in r.moved_at_step],
        "paper_case": r.paper_case,
        "paper_sequence": r.paper_sequence,
        "run": r.run_dir,
        **({"error": r.error} if r.error else {}),
        **({"over_budget": True} if r.exhausted else {}),
    }


# ----------------------------------------------------------------------------- scenes


def resolve_suite(args: Sequence[str]) -> tuple[str, list[Scene]]:
    """Suite names (`all-configs`), bundled scene names, files and globs, in order given."""
    names: list[str] = []
    for arg in args:
        if arg in SUITES:
            names += SUITES[arg]
        elif arg in bundled_scene_names() or Path(arg).is_file():
            names.append(arg)
        elif glob.has_magic(arg):
            found = sorted(glob.glob(arg))
            if not found:
                raise InputError([Problem(arg, "", "the pattern matches no file")])
            names += found
        else:
            names.append(arg)  # load_scene says what is wrong with it
    scenes, problems = [], []
    for n in names:  # every bad file is reported at once, not only the first
        try:
            scenes.append(load_scene(n))
        except InputError as exc:
            problems += exc.problems
    if problems:
        raise SceneError(problems)
    seen: dict[str, str] = {}
    for name, scene in zip(names, scenes, strict=True):
        if scene.name in seen:
            raise InputError([Problem(
                name, "name", f"scene name '{scene.name}' is also that of {seen[scene.name]}; "
                "the report keys configurations by name",
            )])  # fmt: skip
        seen[scene.name] = name
    if len(args) == 1 and not glob.has_magic(args[0]):
        suite = args[0]
    elif len(scenes) <= 4:
        suite = "+".join(s.name for s in scenes)
    else:
        suite = f"{len(scenes)} scenes ({scenes[0].name} ... {scenes[-1].name})"

    return suite, scenes


# ----------------------------------------------------------------------------- predictions


DEFAULT_PD_BUDGET = 10_000  # analyzer calls per PD target


def predict(
    scene: Scene, analyzer: Analyzer, relations: Relations, budget: int | None = DEFAULT_PD_BUDGET,
    planner: str = "pd",
) -> dict[str, Plan]:  # fmt: skip
    """The planner's plan (with the analyzer's fall set) for every block; the paper's PD
    cases get every shortest solution, so both C3/b11 orders can be executed."""
    pile = Pile.of(relations)
    search = get_planner(planner)
    # PD also needs a bound on the orderings it enumerates, and its failed lists (up to
    # millions of sequences) are not kept: nothing here reads them
    extra = {"max_sequences": None if budget is None else 100 * budget, "keep_failed": False}
    options = {"max_calls": budget, **(extra if search is pile_dec else {})}
    return {b: search(b, pile, analyzer, (scene.name, b) in PD_TARGETS, **options)
            for b in pile.present}  # fmt: skip


def time_calls(analyzer: Analyzer, rel: Relations) -> tuple[float, int]:
    """Seconds for one call per block of an intact pile, and the calls made. Run before
    planning, so no cache answers for the analyzer (and planning then reuses the answers)."""
    pile = Pile.of(rel)
    start = time.perf_counter()
    for b in rel.names:
        analyzer.falls(pile, b)
    return time.perf_counter() - start, len(rel.names)


def perceived_relations_of(scene: Scene, params: SimParams) -> Relations:
    """What the front camera sees; every block must be found."""
    from .vision import perceive, perceived_relations

    perception, _ = perceive(scene, params=params)
    if perception.missing or perception.extra:
        raise InputError([Problem(
            scene.source or scene.name, "",
            f"perception did not see {scene.name} as the scene has it (missing: "
            f"{', '.join(perception.missing) or 'none'}; {len(perception.extra)} unmatched "
            f"segments); use --geometry, or see disasm perceive {scene.name}",
        )])  # fmt: skip
    return perceived_relations(scene, perception)


# ----------------------------------------------------------------------------- runs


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
    folder: Path
    params: SimParams
    seed: int
    images: bool


def run_job(job: Job, settings: RunSettings) -> dict[str, Any]:
    """Run one job (in a worker process or here) and return what the evaluation keeps."""
    from .errors import DisasmError
    from .sim.runner import simulate

    command = f"disasm evaluate: {job.kind} {job.scene.name}/{job.target}"
    try:
        out = simulate(
            job.scene, job.sequence, settings.mode,  # type: ignore[arg-type]
            out_dir=settings.folder / job.run_dir, params=settings.params, images=settings.images,
            seed=settings.seed, command=command,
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


def run_all(
    jobs: Sequence[Job],
    settings: RunSettings,
    workers: int,
    on_done: Callable[[Job], None] | None = None,
    cluster: str | None = None,
) -> list[dict[str, Any]]:
    """Every job's result, in the order of `jobs`, whatever order they finish in."""
    return parallel_map(partial(run_job, settings=settings), jobs, workers, on_done,
                        weight=attrgetter("weight"), cluster=cluster)  # fmt: skip


@dataclass(frozen=True)
class PredictTask:
    """Every analyzer's plans for one scene: a unit of work for a worker process."""

    scene: Scene
    relations: Relations
    analyzers: tuple[str, ...]
    budget: int | None
    planner: str = "pd"

    @property
    def weight(self) -> int:
        return len(self.scene.blocks)


@dataclass(frozen=True)
class Predicted:
    """One scene's plans per analyzer, and what the timed calls took."""

    plans: dict[str, dict[str, Plan]]
    seconds: dict[str, float]
    calls: dict[str, int]


def predict_task(task: PredictTask) -> Predicted:
    from .reasoning import ANALYZERS

    plans, seconds, calls = {}, {}, {}
    for a in task.analyzers:
        seconds[a], calls[a] = time_calls(ANALYZERS[a], task.relations)
        plans[a] = predict(task.scene, ANALYZERS[a], task.relations, task.budget, task.planner)
    return Predicted(plans, seconds, calls)


def default_workers() -> int:
    """The cores this process may use."""
    return usable_cores()


# ----------------------------------------------------------------------------- the experiment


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


def _runs_to_make(trials: list[Job], pd: dict[str, list[Job]]) -> tuple[list[Job], dict[str, str]]:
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
    jobs, alias = _runs_to_make(trials, pd)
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
