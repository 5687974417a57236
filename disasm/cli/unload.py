"""`disasm unload`: take a pile apart from the camera in MuJoCo (look, decide, pull, look again)."""

from __future__ import annotations

import json
import re
import sys
from pathlib import Path
from typing import TYPE_CHECKING, Annotated

import typer

from ..errors import EXIT_NO, EXIT_TRIALS_FAILED, InputError, Problem
from ..model.scene import DEFAULT_DENSITY
from ..provenance import SCHEMA_VERSION
from . import options as o
from .output import LateBar, command, echo_lines, say

if TYPE_CHECKING:
    from ..model.scene import Scene
    from ..unload import Episode, Nudge

NUDGE = r"\s*([A-Za-z][\w\-]*)\s*:\s*([-+]?[\d.]+(?:[eE][-+]?\d+)?)\s*(?:@\s*(\d+))?\s*"


@command(interrupted="interrupted; nothing was written as finished")
def unload(
    scenes: Annotated[
        list[str],
        typer.Argument(
            help="A scene file or bundled scene; several (files, globs, all-configs) "
            "with several analyzers make a benchmark table.",
            show_default=False,
        ),
    ],
    target: Annotated[
        str | None,
        typer.Option(
            "--target",
            "-t",
            help="Get this block out (default: unload everything).",
            show_default=False,
        ),
    ] = None,
    analyzer: o.AnalyzerOpt = "lp",
    planner: o.PlannerOpt = "pd",
    mode: o.ModeOpt = "vanish",
    max_pulls: Annotated[
        int | None,
        typer.Option(
            help="Stop after this many pulls.",
            show_default=False,
            callback=o.counted(1, 100_000, "pulls"),
        ),
    ] = None,
    accept_risk: Annotated[
        bool,
        typer.Option(
            "--accept-risk",
            help="When no block is safe, pull the one whose predicted "
            "fall set is smallest instead of stopping.",
        ),
    ] = False,
    nudge: Annotated[
        list[str] | None,
        typer.Option(
            help="Test hook: B:DX or B:DX@K shifts block B by DX metres along x after "
            "pull K (default 1), to see the episode notice and replan.",
            show_default=False,
        ),
    ] = None,
    density: o.DensityOpt = DEFAULT_DENSITY,
    masses: o.MassesOpt = "scene",
    mass_range: o.MassRangeOpt = None,
    out: Annotated[
        Path | None,
        typer.Option(
            parser=o.out_path,
            help="The episode's folder: episode.json, report.md, strip.png "
            "(default runs/<time>_<scene>_unload/).",
            show_default=False,
        ),
    ] = None,
    as_json: o.JsonOpt = False,
    workers: o.WorkersOpt = None,
    max_calls: Annotated[
        int,
        typer.Option(
            help="Analyzer calls each search may make.",
            callback=o.counted(1, 10**12, "analyzer calls"),
        ),
    ] = 200_000,
    log: Annotated[
        bool, typer.Option(help="Write episode.mcap (Foxglove); --no-log is faster.")
    ] = True,
    look: o.LookOpt = "default",
) -> None:
    """Take a pile apart from the camera: look, decide, pull, let it settle, look again (exit
    code 1 unless the goal was met with nothing unexpected moving)."""
    from ..experiment.suite import resolve_suite

    _, specs = resolve_suite(scenes)
    if len(specs) > 1 or "," in analyzer:
        if target or nudge:
            why = "a benchmark (several scenes or analyzers) unloads every pile whole, undisturbed"
            raise InputError([Problem("--target/--nudge", "", why)])
        benchmark(specs, analyzer, mode, out, as_json, workers, max_calls, look, masses,
                  mass_range)  # fmt: skip
        return
    episode(specs[0], target, analyzer, planner, mode, max_pulls, accept_risk, nudge, density,
            out, as_json, max_calls, log, look, masses, mass_range)  # fmt: skip


def episode(spec: Scene, target: str | None, analyzer: str, planner: str, mode: str,
            max_pulls: int | None, accept_risk: bool, nudge: list[str] | None, density: float,
            out: Path | None, as_json: bool, max_calls: int, log: bool,
            look: str = "default", masses: str = "scene",
            mass_range: str | None = None) -> None:  # fmt: skip
    from .. import api
    from ..sim.params import DEFAULT, with_look
    from ..sim.runner import default_out_dir

    folder = out or default_out_dir(spec).with_name(default_out_dir(spec).name + "_unload")
    result = api.unload(
        spec, target, analyzer, planner, mode, max_pulls=max_pulls, max_calls=max_calls,
        accept_risk=accept_risk, nudges=[nudge_of(n) for n in nudge or ()], density=density,
        out_dir=folder, log=log, command="disasm unload " + " ".join(sys.argv[2:]), progress=say,
        params=with_look(DEFAULT, look), masses=masses, mass_range=mass_range,
    )  # fmt: skip
    typer.echo(json.dumps(result.to_json()) if as_json else "\n".join(lines(result, folder)))
    if not result.clean:
        raise typer.Exit(EXIT_NO)


def benchmark(specs: list[Scene], analyzers: str, mode: str, out: Path | None, as_json: bool,
              workers: int | None, max_calls: int, look: str = "default", masses: str = "scene",
              mass_range: str | None = None) -> None:  # fmt: skip
    from .. import api
    from ..experiment.unloading import table
    from ..sim.params import DEFAULT, with_look

    names = [a.strip() for a in analyzers.split(",")]
    with LateBar(len(specs) * len(names), "unloading") as bar:
        rows = api.unload_benchmark(
            specs, names, mode, workers=workers, max_calls=max_calls, out_dir=out,
            command="disasm unload " + " ".join(sys.argv[2:]), on_done=lambda _: bar.update(1),
            params=with_look(DEFAULT, look), masses=masses, mass_range=mass_range,
        )  # fmt: skip
    if as_json:
        typer.echo(json.dumps({"schema_version": SCHEMA_VERSION, "mode": mode,
                               "rows": [vars(r) for r in rows]}))  # fmt: skip
    else:
        echo_lines(table(rows))
        if out is not None:
            say(f"wrote {out}/summary.json, table.md, episodes/")
    failed = [f"{r.analyzer}: {f}" for r in rows for f in r.failed]
    for line in failed:
        say(f"pull failed: {line}")
    if failed:  # the table is whole, but some pulls it counts on could not be made
        raise typer.Exit(EXIT_TRIALS_FAILED)


def nudge_of(text: str) -> Nudge:
    from ..unload import Nudge

    m = re.fullmatch(NUDGE, text)
    dx = float(m[2]) if m else float("nan")
    if not m or not abs(dx) <= 1.0 or (m[3] is not None and int(m[3]) < 1):
        raise InputError([Problem("--nudge", "", f"expected B:DX[@K] such as b7:0.05 or "
                                  f"b7:-0.05@2 (|DX| <= 1 m, K >= 1), got {text!r}")])  # fmt: skip
    return Nudge(m[1], dx, int(m[3]) if m[3] else 1)


def lines(e: Episode, folder: Path) -> list[str]:
    goal = f"get {e.target} out" if e.target else "unload everything"
    out = [f"{e.scene}: {goal} with {e.analyzer} ({e.mode})"]
    for k, s in enumerate(e.steps, 1):
        flags = [f for f, on in (("replanned", s.replanned), ("risk", s.risk)) if on]
        extra = f" ({', '.join(flags)})" if flags else ""
        out.append(f"  {k:>2}. {s.block}{extra}: moved {', '.join(s.moved) or 'nothing'}")
        if s.nudged:
            out.append(f"      nudge: {s.nudged}")
        if s.failed:
            out.append(f"      the pull failed: {s.failed}")
        if s.seen:
            out.append(f"      the camera saw: {'; '.join(s.seen)}")
    out.append(f"stop: {e.stop}; left: {', '.join(e.remaining) or 'nothing'}")
    for b, f in e.blocked_by.items():
        out.append(f"  {b} would drop {', '.join(f)}")
    out.append(f"{e.sim_s:.1f} s simulated in {e.wall_s:.1f} s; folder {folder} (report.md, "
               "strip.png)")  # fmt: skip
    if (folder / "episode.mcap").exists():
        out.append(f"log: {folder / 'episode.mcap'} (open in Foxglove, or: disasm log "
                   f"{folder / 'episode.mcap'})")  # fmt: skip
    return out
