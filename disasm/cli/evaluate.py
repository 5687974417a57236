"""`disasm evaluate`: the paper's experiment, on its configurations or any scenes."""

from __future__ import annotations

import contextlib
import json
import sys
import time
from collections.abc import Iterator
from pathlib import Path
from typing import TYPE_CHECKING, Annotated, Any

import typer

from ..errors import EXIT_TRIALS_FAILED
from . import options as o
from .output import command, echo_lines, progress, say, table

if TYPE_CHECKING:
    from ..experiment import Evaluation, Hooks


@command(interrupted="interrupted: no report written (finished runs keep their folders)")
def evaluate(
    scenes: Annotated[
        list[str],
        typer.Argument(
            help="all-configs (C1, C2, C3), bundled scene names, scene files or globs.",
            show_default=False,
        ),
    ],
    mode: o.ModeOpt = "arm",
    analyzer: Annotated[
        str,
        typer.Option(
            help="Analyzer, or a comma list compared on the same simulated trials (the first "
            "one's predictions fill the matrices): qs, qs-literal, qs-front, qs+, lp, lp-nominal, "
            "lp-robust, lp-maxset, lp-maxset-nominal, none."
        ),
    ] = "qs",
    pd_budget: Annotated[
        int,
        typer.Option(
            help="Analyzer calls the planner may make per target before giving up.",
            callback=o.counted(1, 10**12, "analyzer calls"),
        ),
    ] = 10_000,
    planner: o.PlannerOpt = "pd",
    masses: o.MassesOpt = "scene",
    mass_range: o.MassRangeOpt = None,
    cluster: o.ClusterOpt = None,
    geometry: Annotated[
        bool,
        typer.Option(
            "--geometry", help="Predict from the exact geometry, not from the camera's render."
        ),
    ] = False,
    out: Annotated[
        Path | None,
        typer.Option(help="Output folder (default runs/<time>_evaluate/).", parser=o.out_path),
    ] = None,
    workers: o.WorkersOpt = None,
    seed: Annotated[
        int, o.seed_option("Recorded with every run; the simulation is deterministic")
    ] = 0,
    moved_cm: o.MovedCmOpt = None,
    moved_deg: o.MovedDegOpt = None,
    look: o.LookOpt = "default",
    images: Annotated[
        bool, typer.Option(help="Put front-camera frames into each run's log (about 2x slower).")
    ] = False,
    as_json: Annotated[bool, typer.Option("--json", help="Print summary.json on stdout.")] = False,
) -> None:
    """The paper's experiment, on its configurations or any scenes: predictions (of one
    analyzer or several) against simulation for every block, PD's sequences executed,
    classification matrices and a report beside the paper's results."""
    from .. import api
    from ..sim.params import DEFAULT, with_look
    from ..sim.runner import with_thresholds

    api.check_mode(mode)
    folder = out or Path("runs") / f"{time.strftime('%Y%m%d-%H%M%S')}_evaluate"
    params = with_look(with_thresholds(DEFAULT, moved_cm, moved_deg), look)
    with _bars(mode, cluster, workers) as hooks:
        evaluation = api.evaluate(
            scenes, analyzers=analyzer, mode=mode, geometry=geometry, out_dir=folder,
            workers=workers, seed=seed, params=params,
            images=images, pd_budget=pd_budget, planner=planner, cluster=cluster,
            command="disasm evaluate " + " ".join(sys.argv[2:]), hooks=hooks, masses=masses,
            mass_range=mass_range,
        )  # fmt: skip
    if as_json:
        typer.echo(json.dumps(evaluation.summary()))
    else:
        echo_lines(evaluation_lines(evaluation))
        say(f"wrote {folder}/report.md, summary.json, matrix_*.png")
    not_run = evaluation.not_run()
    for line in not_run:
        say(line)
    if not_run:
        say(f"{len(not_run)} trials could not be run (summary.json lists them with the reason; "
            "the counts leave them out)")  # fmt: skip
        raise typer.Exit(EXIT_TRIALS_FAILED)


@contextlib.contextmanager
def _bars(mode: str, cluster: str | None, workers: int | None) -> Iterator[Hooks]:
    """Hooks that draw a bar for the planning, then one for the simulated runs."""
    from ..experiment import Hooks, default_workers

    with contextlib.ExitStack() as runs, contextlib.ExitStack() as planning:
        bars: dict[str, Any] = {}

        def plan_start(n: int, analyzers: str) -> None:
            bars["plan"] = planning.enter_context(progress(n, f"planning {n} scenes ({analyzers})"))

        def runs_start(n: int) -> None:
            planning.close()  # planning is over: its bar ends before the next one starts
            where = f"cluster {cluster}" if cluster else f"{workers or default_workers()} workers"
            label = f"simulating {n} runs ({mode}, {where})"
            bars["runs"] = runs.enter_context(progress(n, label, eta=True))

        yield Hooks(say=say, planning=plan_start, planned=lambda _: bars["plan"].update(1),
                    jobs=runs_start, done=lambda _: bars["runs"].update(1))  # fmt: skip


def evaluation_lines(evaluation: Evaluation) -> list[str]:
    lines = [f"{evaluation.suite}: {evaluation.analyzer} ({evaluation.prediction}) vs MuJoCo "
             f"({evaluation.mode})"]  # fmt: skip
    from ..model.masses import MassKnowledge

    told = MassKnowledge.of_json(evaluation.told)
    if not told.exact:
        lines.append(f"masses told: {told.label()} (the simulation weighs the scene's)")
    rows = [
        [name, c.trials, c.correct_safe, c.dangerous, c.over_cautious, c.exact]
        for name, c in ((n, config.counts) for n, config in evaluation.configs.items())
    ]
    lines += table(["config", "trials", "correct safe", "dangerous", "over-cautious", "exact"],
                   rows, "lrrrrr")  # fmt: skip
    paper = evaluation.paper
    if paper:
        lines.append(f"beside the paper: {sum(r.match for r in paper)} of {len(paper)} verdicts "
                     "match")  # fmt: skip
    clean, ran = evaluation.pd_clean()
    if ran:
        lines.append(f"PD sequences executed: {clean} of {ran} clean")
    if len(evaluation.analyzers) > 1:
        lines += comparison_lines(evaluation.comparison())
    return lines


def comparison_lines(comparison: dict[str, dict[str, Any]]) -> list[str]:
    rows = [[name, c["trials"], c["exact"], c["dangerous"], c["over_cautious"],
             f"{c['us_per_call']:.0f}", f"{c['pd']['clean']:>5}/{c['pd']['executed']}"]
            for name, c in comparison.items()]  # fmt: skip
    header = ["analyzer", "trials", "exact", "dangerous", "over-cautious", "us/call",
              "PD clean/run"]  # fmt: skip
    return table(header, rows, "lrrrrrl", min_width=(11,))
