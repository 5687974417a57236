"""`disasm benchmark`: draw N random piles and judge the analyzers on all of them, in one go."""

from __future__ import annotations

import contextlib
import json
import sys
import time
from pathlib import Path
from typing import Annotated, Any

import typer

from . import options as o
from .evaluate import evaluation_lines
from .output import LateBar, command, echo_lines, progress, say


@command(interrupted="interrupted: the piles finished so far are kept (continue with --resume)")
def benchmark(
    ctx: typer.Context,
    piles: Annotated[
        int,
        typer.Option(
            help="How many random piles (at most 100,000).", callback=o.counted(1, 100_000, "piles")
        ),
    ] = 200,
    seed: Annotated[int, o.seed_option("Pile k of a seed is always the same pile")] = 0,
    blocks: o.BlocksOpt = "8..20",
    style: o.StyleOpt = "mixed",
    analyzer: Annotated[
        str, typer.Option(help="Analyzers compared on the same trials, a comma list.")
    ] = "qs,qs+,lp,lp-nominal,lp-maxset,lp-maxset-nominal",
    mode: o.ModeOpt = "vanish",
    masses: o.MassesOpt = "scene",
    mass_range: o.MassRangeOpt = None,
    pd_budget: Annotated[
        int,
        typer.Option(
            help="Analyzer calls the planner may make per target.",
            callback=o.counted(1, 10**12, "analyzer calls"),
        ),
    ] = 2000,
    planner: o.PlannerOpt = "pd",
    out: Annotated[
        Path | None,
        typer.Option(help="Output folder (default runs/<time>_benchmark/).", parser=o.out_path),
    ] = None,
    resume: Annotated[
        bool,
        typer.Option(
            "--resume",
            help="Continue the benchmark in --out where it stopped: only "
            "the piles not yet in its piles.jsonl are run.",
        ),
    ] = False,
    source: Annotated[
        Path | None,
        typer.Option(
            "--from",
            help="Judge the piles of the benchmark in this folder again (its piles.jsonl), with "
            "--analyzer told --masses: the same simulated trials, no new ones; its piles, seed, "
            "blocks and style are the earlier run's.",
            show_default=False,
            parser=o.in_path,
        ),
    ] = None,
    cluster: o.ClusterOpt = None,
    workers: o.WorkersOpt = None,
    max_attempts: o.MaxAttemptsOpt = 200,
    moved_cm: o.MovedCmOpt = None,
    moved_deg: o.MovedDegOpt = None,
    as_json: Annotated[bool, typer.Option("--json", help="Print summary.json on stdout.")] = False,
) -> None:
    """Random piles at rest, every analyzer's prediction from the exact geometry, and every
    block pulled in simulation: `generate` and `evaluate` in one command, each pile streamed to
    piles.jsonl as it finishes (an interrupted run keeps them; --resume continues it)."""
    from .. import api

    if source is not None:
        if resume:
            raise typer.BadParameter("--resume continues a benchmark; --from judges one again")
        drawn = ("piles", "seed", "blocks", "style", "mode", "pd_budget", "planner", "cluster",
                 "max_attempts", "moved_cm", "moved_deg")  # fmt: skip
        why = "--from: the piles, their draw and their trials are the earlier benchmark's"
        o.not_for(ctx, drawn, why)
        rescored(source, analyzer, masses, mass_range, out, workers, as_json)
        return
    if resume and out is None:
        raise typer.BadParameter("--resume needs the --out of the benchmark to continue")
    draw = o.draw_of(blocks, style)
    folder = out or Path("runs") / f"{time.strftime('%Y%m%d-%H%M%S')}_benchmark"
    where = f"cluster {cluster}" if cluster else f"{api.workers_or_default(workers)} workers"
    with contextlib.ExitStack() as stack:
        bars: list[Any] = []

        def started(todo: int, done: int) -> None:  # the folder checked: the bar can start
            if done:
                say(f"resuming: {done} of {piles} piles already in {folder}/piles.jsonl")
            label = f"benchmark: {_piles(piles)} ({mode}, {where})"
            bars.append(stack.enter_context(progress(piles, label, eta=True)))
            bars[0].update(done)

        result = api.benchmark(
            piles, seed=seed, blocks=draw.blocks, style=draw.style, analyzers=analyzer,
            mode=mode, pd_budget=pd_budget, planner=planner, out_dir=folder, resume=resume,
            workers=workers, cluster=cluster, max_attempts=max_attempts, moved_cm=moved_cm,
            moved_deg=moved_deg, command="disasm benchmark " + " ".join(sys.argv[2:]),
            on_start=started, on_pile=lambda _: bars[0].update(1), masses=masses,
            mass_range=mass_range,
        )  # fmt: skip
    evaluation = result.evaluation
    if as_json:
        typer.echo(json.dumps(evaluation.summary(measured=False)))
        return
    echo_lines(evaluation_lines(evaluation))
    resumed = f" ({_piles(result.resumed)} from the earlier run)" if result.resumed else ""
    say(f"{evaluation.runs} simulated runs on {_piles(piles)} in {result.wall_s:.0f} s{resumed}")
    say(f"wrote {folder}/report.md, summary.json, piles.jsonl, piles/")


def rescored(source: Path, analyzer: str, masses: str, mass_range: str | None, out: Path | None,
             workers: int | None, as_json: bool) -> None:  # fmt: skip
    from .. import api

    folder = out or Path("runs") / f"{time.strftime('%Y%m%d-%H%M%S')}_benchmark"
    with LateBar(0, f"judging {source}'s piles again") as bar:

        def started(piles: int) -> None:
            bar.length = piles
            bar.start()

        result = api.rescore(source, analyzer, masses=masses, mass_range=mass_range,
                             out_dir=folder, workers=workers,
                             command="disasm benchmark " + " ".join(sys.argv[2:]),
                             on_start=started, on_pile=lambda _: bar.update(1))  # fmt: skip
    if result.torn:
        say(f"warning: {source}'s last line was cut off (its run was killed while writing it); "
            "that pile is left out")  # fmt: skip
    differ = result.version_differences()
    if differ:
        say(f"warning: its trials were simulated with {', '.join(differ)}; the outcomes judged "
            "are theirs (manifest.json: trials_simulated_with)")  # fmt: skip
    evaluation = result.evaluation
    if as_json:
        typer.echo(json.dumps(evaluation.summary(measured=False)))
        return
    echo_lines(evaluation_lines(evaluation))
    for a, (cautious, fell) in result.witnessed.items():
        say(f"{a}: {fell} of its {cautious} over-cautious verdicts have a witness that drops "
            "something in MuJoCo")  # fmt: skip
    say(f"judged again in {result.wall_s:.0f} s; wrote {folder}/report.md, summary.json, "
        "witness.json")  # fmt: skip


def _piles(n: int) -> str:
    return f"{n} pile" if n == 1 else f"{n} piles"
