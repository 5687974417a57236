"""`disasm unload`: take a pile apart from the camera in MuJoCo (look, decide, pull, look again)."""

from __future__ import annotations

import json
import re
import sys
from pathlib import Path
from typing import TYPE_CHECKING, Annotated

import typer

from ..errors import EXIT_NO, InputError, Problem
from ..scene import DEFAULT_DENSITY
from . import options as o
from .output import command, say

if TYPE_CHECKING:
    from ..unload import Episode, Nudge

NUDGE = r"\s*([A-Za-z][\w\-]*)\s*:\s*([-+]?[\d.]+(?:[eE][-+]?\d+)?)\s*(?:@\s*(\d+))?\s*"


@command(interrupted="interrupted; nothing was written as finished")
def unload(
    scene: o.SceneArg,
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
        int | None, typer.Option(help="Stop after this many pulls.", min=1, show_default=False)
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
            help="Test hook: B:DX[@K] shifts block B by DX metres after pull K "
            "(default 1), to see the episode notice and replan.",
            show_default=False,
        ),
    ] = None,
    density: Annotated[
        float,
        typer.Option(
            help="kg/m^3 for blocks the camera finds that the scene does not name.",
            callback=o.within(1e-3, 1e5, "kg/m^3"),
        ),
    ] = DEFAULT_DENSITY,
    out: Annotated[
        Path | None,
        typer.Option(
            help="The episode's folder: episode.json, report.md, strip.png "
            "(default runs/<time>_<scene>_unload/).",
            show_default=False,
        ),
    ] = None,
    as_json: o.JsonOpt = False,
    log: Annotated[
        bool, typer.Option(help="Write episode.mcap (Foxglove); --no-log is faster.")
    ] = True,
) -> None:
    """Take a pile apart from the camera: look, decide, pull, let it settle, look again (exit
    code 1 unless the goal was met with nothing unexpected moving)."""
    from .. import api
    from ..scene_file import load_scene
    from ..sim.runner import default_out_dir

    spec = load_scene(scene)
    folder = out or default_out_dir(spec).with_name(default_out_dir(spec).name + "_unload")
    episode = api.unload(
        spec, target, analyzer, planner, mode, max_pulls=max_pulls, accept_risk=accept_risk,
        nudges=[nudge_of(n) for n in nudge or ()], density=density, out_dir=folder, log=log,
        command="disasm unload " + " ".join(sys.argv[2:]), progress=say,
    )  # fmt: skip
    typer.echo(json.dumps(episode.to_json()) if as_json else "\n".join(lines(episode, folder)))
    if not episode.clean:
        raise typer.Exit(EXIT_NO)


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
