"""Ground truth at scale: draw N piles, predict and simulate every one, in one command.

A pile is one task, from its draw to its last simulated run: the draw that stays at rest (as
`generate` picks it), the scene as its file reads back, every analyzer's plans from the exact
geometry, then every trial and PD sequence from the pile settled once (`sim.settled`). Tasks
run in local worker processes or on a Dask cluster, and each finished pile is streamed into
`piles.jsonl` at once, so an interrupted benchmark keeps what it finished and `--resume` runs
only the rest. The summary is built from the stream alone, in pile order: the same however the
run was cut up, however many workers ran it. It holds no measured time (those go into the
manifest), so two runs of one benchmark give the same summary.json.
"""

from __future__ import annotations

import json
import time
from collections.abc import Callable
from dataclasses import asdict, dataclass, field, replace
from functools import partial
from pathlib import Path
from typing import TYPE_CHECKING, Any

from ..errors import InputError, Problem
from ..model.geometry import geometric_relations
from ..model.masses import SCENE, MassKnowledge
from ..model.relations import Relations
from ..model.scene_file import parse_scene
from ..model.scene_write import scene_yaml
from ..provenance import versions
from .generate import Draw, Generated, features, pile_name, settled_pile, write_piles
from .jobs import RunSettings, run_batch
from .parallel import parallel_map
from .predict import PredictTask, predict_task
from .results import Config, Evaluation
from .run import Runs
from .stream import STREAM_FILE, PileResult, Stream, StreamWriter, read_stream

if TYPE_CHECKING:
    from ..sim.params import SimParams

# what a benchmark writes into its folder, cleared before a new (not resumed) one there
BENCHMARK_FILES = (STREAM_FILE, "summary.json", "report.md", "manifest.json", "analyzers.png",
                   "matrix_*.png", "piles")  # fmt: skip


@dataclass(frozen=True, kw_only=True)
class Spec:
    """Which piles and how they are judged: everything a pile's result depends on."""

    seed: int
    draw: Draw
    analyzers: tuple[str, ...]
    pd_budget: int | None
    planner: str
    mode: str
    params: SimParams
    max_attempts: int = 200
    masses: MassKnowledge = SCENE  # what the analyzers are told (the world weighs the scene's)

    def header(self) -> dict[str, Any]:
        """The stream's first line: a resumed run must match it (the pile count may grow)."""
        return _as_json({
            "seed": self.seed, "blocks": list(self.draw.blocks), "style": self.draw.style,
            "analyzers": list(self.analyzers), "pd_budget": self.pd_budget,
            "planner": self.planner, "mode": self.mode, "max_attempts": self.max_attempts,
            "params": self.params.manifest(), "versions": _repeatable_versions(),
            **({} if self.masses.exact else {"masses": self.masses.to_json()}),
        })  # fmt: skip


def _as_json(value: dict[str, Any]) -> dict[str, Any]:
    """As it reads back from the stream (tuples become lists)."""
    return json.loads(json.dumps(value))


def _repeatable_versions() -> dict[str, Any]:
    return {k: v for k, v in versions().items() if k != "platform"}


@dataclass(frozen=True)
class Hooks:
    say: Callable[[str], None] | None = None
    start: Callable[[int, int], None] | None = None  # piles to run, piles already done
    done: Callable[[PileResult], None] | None = None


@dataclass(frozen=True)
class Benchmark:
    """What a benchmark found: the evaluation of all its piles, and what it took."""

    evaluation: Evaluation
    piles: tuple[PileResult, ...]
    resumed: int  # piles taken from an earlier, interrupted run
    wall_s: float = field(compare=False)


def pile_task(index: int, spec: Spec) -> PileResult:
    """One pile from its draw to its last simulated run (in a worker process)."""
    drawn, settled = settled_pile(spec.seed, index, spec.draw, spec.max_attempts)
    text = scene_yaml(drawn.scene)
    # the scene as its file reads back (the file rounds to the millimetre), as `evaluate`
    # on `generate`'s files sees it; the accepting check's world serves it where nothing was
    # rounded
    scene = parse_scene(text, f"piles/{drawn.scene.name}.yaml")
    same = scene == drawn.scene and spec.params == settled.params and spec.mode == "vanish"
    start = replace(settled, scene=scene) if same else None
    rel = geometric_relations(scene)
    flat = rel if isinstance(rel, Relations) and scene == drawn.scene else None
    counted = features(drawn.scene, flat)
    task = PredictTask(scene, rel, spec.analyzers, spec.pd_budget, spec.planner,
                       access=spec.mode == "arm", masses=spec.masses)  # fmt: skip
    predicted = predict_task(task)
    plans_by = {n: {scene.name: predicted.plans[n]} for n in spec.analyzers}
    runs = Runs.of((scene,), spec.analyzers, plans_by)
    settings = RunSettings(spec.mode, None, spec.params, spec.seed, images=False)
    done = run_batch(runs.jobs, settings, start) if runs.jobs else []
    configs, pd = runs.collect(done, {scene.name: rel}, {scene.name: True})
    trials = configs[scene.name].trials
    return PileResult(index, scene.name, drawn.style, drawn.attempts, text, trials, pd,
                      predicted.seconds, predicted.calls, counted)  # fmt: skip


def run_benchmark(
    spec: Spec, piles: int, folder: Path, *, resume: bool = False, workers: int = 1,
    cluster: str | None = None, command: str = "", hooks: Hooks = Hooks(),
) -> Benchmark:  # fmt: skip
    """Run (or, with `resume`, finish) a benchmark of `piles` piles into `folder`: piles.jsonl
    as piles finish, then piles/ (the scene files), report.md, manifest.json and summary.json
    (last)."""
    from ..outputs import claim

    # read before the folder is claimed: a refused --resume writes nothing
    kept = _resumable(folder, spec) if resume else None
    keep = (STREAM_FILE, "piles") if resume else ()
    with claim(folder, BENCHMARK_FILES, command=command, keep=keep) as taken:
        if taken.removed and hooks.say:
            hooks.say(f"removed what an earlier benchmark left in {folder}: "
                      f"{', '.join(taken.removed)}")  # fmt: skip
        return _run(spec, piles, folder, kept, workers, cluster, command, hooks)


def _run(spec: Spec, piles: int, folder: Path, kept: Stream | None, workers: int,
         cluster: str | None, command: str, hooks: Hooks) -> Benchmark:  # fmt: skip
    path = folder / STREAM_FILE
    done = {i: p for i, p in (kept.piles.items() if kept else ()) if i < piles}
    todo = [i for i in range(piles) if i not in done]
    if hooks.start:
        hooks.start(len(todo), len(done))
    start = time.perf_counter()
    writer = StreamWriter(path, spec.header(), kept)
    try:

        def finished(_: int, pile: PileResult) -> None:
            writer.write(pile)
            done[pile.index] = pile
            if hooks.done:
                hooks.done(pile)

        parallel_map(partial(pile_task, spec=spec), todo, workers, cluster=cluster,
                     on_result=finished)  # fmt: skip
    finally:
        writer.close()
    ordered = tuple(done[i] for i in range(piles))
    result = Benchmark(evaluation_of(ordered, spec), ordered, piles - len(todo),
                       time.perf_counter() - start)  # fmt: skip
    _write(result, spec, folder, command, workers)
    return result


def _resumable(folder: Path, spec: Spec) -> Stream:
    """The stream to continue; none, or a stream of another benchmark, is an error naming what
    differs."""
    path = folder / STREAM_FILE
    if not path.exists() and not path.is_symlink():
        why = f"'{folder}' holds no benchmark to resume (no {STREAM_FILE}); run without --resume"
        raise InputError([Problem("--resume", "", why + " to start one")])
    stream = read_stream(path)
    want = spec.header()
    differs = [k for k in want if stream.header.get(k) != want[k]]
    if differs:
        raise InputError([Problem(str(path), "", (
            f"--resume: this folder holds another benchmark (its {', '.join(differs)} "
            "differ); use another --out, or run without --resume to start over"))])  # fmt: skip
    strays = [p.name for p in stream.piles.values() if p.name != pile_name(spec.seed, p.index)]
    if strays:
        raise InputError([Problem(str(path), "", (
            f"--resume: {', '.join(strays[:3])} {'is' if len(strays) == 1 else 'are'} not a "
            f"pile of seed {spec.seed}; this stream was edited or mixed with another "
            "benchmark's: run without --resume to start over"))])  # fmt: skip
    return stream


def evaluation_of(piles: tuple[PileResult, ...], spec: Spec) -> Evaluation:
    """The evaluation of the piles, as `evaluate` would make it of their scene files."""
    configs = {}
    for p in piles:
        scene = parse_scene(p.scene_yaml, f"piles/{p.name}.yaml")
        configs[scene.name] = Config(scene, p.trials, relations_match=True)
    runs = tuple(r for n in spec.analyzers for p in piles for r in p.pd if r.analyzer == n)
    calls = {n: sum(p.calls[n] for p in piles) for n in spec.analyzers}
    us = {n: 1e6 * sum(p.seconds[n] for p in piles) / max(calls[n], 1) for n in spec.analyzers}
    return Evaluation(
        suite=f"benchmark: {len(piles)} piles of seed {spec.seed}", mode=spec.mode,
        analyzer=spec.analyzers[0], prediction="geometry", seed=spec.seed,
        moved_cm=100 * spec.params.moved_m, configs=configs, pd=runs, analyzers=spec.analyzers,
        us_per_call=us, planner=spec.planner, masses=spec.masses.to_json(),
    )  # fmt: skip


def _write(result: Benchmark, spec: Spec, folder: Path, command: str, workers: int) -> None:
    from .report import write_report

    configs = result.evaluation.configs.values()
    generated = [Generated(c.scene, p.index, p.style, p.attempts, p.features)
                 for p, c in zip(result.piles, configs, strict=True)]  # fmt: skip
    write_piles(folder / "piles", generated, spec.seed, spec.draw)
    write_report(result.evaluation, folder, result.wall_s, result.evaluation.runs, command,
                 workers, spec.params.manifest(), measured=False,
                 extra={"piles": len(result.piles), "resumed": result.resumed,
                        "spec": asdict(spec.draw)})  # fmt: skip
