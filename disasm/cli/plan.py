"""`disasm plan`: what falls if each block is pulled; with --target, a shortest safe sequence."""

from __future__ import annotations

import json
from pathlib import Path
from typing import TYPE_CHECKING, Annotated

import typer

from ..errors import EXIT_NO, InputError, Problem
from . import options as o
from .output import command, say

if TYPE_CHECKING:
    from ..model.masses import MassKnowledge
    from ..model.scene import Scene
    from ..planning import Plan, Survey
    from ..sim.params import SimParams


@command()
def plan(
    scene: o.SceneArg,
    target: Annotated[
        str | None,
        typer.Option(
            "--target", "-t", help="The block to pull out; without it, a table of every block."
        ),
    ] = None,
    analyzer: o.AnalyzerOpt = "qs",
    masses: o.MassesOpt = "scene",
    mass_range: o.MassRangeOpt = None,
    as_json: o.JsonOpt = False,
    all_solutions: Annotated[
        bool,
        typer.Option(
            "--all-solutions", help="List every shortest safe sequence, not only the first."
        ),
    ] = False,
    png: Annotated[
        Path | None,
        typer.Option(
            help="Also draw the pile (from its bitmap) with the target and its fall set; "
            "a pile in depth in three views: front, side and top."
        ),
    ] = None,
    render: Annotated[
        Path | None,
        typer.Option(
            help="Also write MuJoCo's oblique render of the pile, the target red and "
            "what falls orange (PNG; needs MUJOCO_GL=egl without a screen)."
        ),
    ] = None,
    explain: Annotated[
        bool,
        typer.Option(
            "--explain", help="Print QS's reasoning for the target, line by line, on stderr."
        ),
    ] = False,
    from_render: Annotated[
        bool,
        typer.Option(
            "--from-render", help="Reason on what the front camera sees (rendered, segmented)."
        ),
    ] = False,
    resolution: o.ResolutionOpt = None,
    planner: o.PlannerOpt = "pd",
    max_calls: o.MaxCallsOpt = None,
    max_seconds: Annotated[
        float | None,
        typer.Option(
            help="Stop planning after this many seconds (no answer, exit 1).",
            callback=o.within(0.0, 86_400.0, "seconds"),
        ),
    ] = None,
) -> None:
    """What falls if each block is pulled; with --target, a shortest safe sequence (PD's)."""
    from .. import api
    from ..model.masses import parse_masses
    from ..model.scene import check_block_names
    from ..model.scene_file import load_scene
    from ..planning import Survey, get_planner
    from ..reasoning import get_analyzer

    spec = load_scene(scene)
    knowledge = parse_masses(masses, mass_range)
    if target is not None:
        check_block_names(spec, "target", [target])
    chosen = get_analyzer(analyzer)
    get_planner(planner)
    if resolution is not None and not from_render:
        raise InputError([Problem("--resolution", "", "only with --from-render")])
    params = camera(resolution, spec) if from_render else None
    pile = api.pile_of(spec, from_render, params, knowledge)
    inputs = [Path(spec.source)] if spec.source else []
    if png is not None:
        o.png_path(png, "--png", inputs)
    if render is not None:
        o.png_path(render, "--render", inputs)
        if png is not None and png.resolve() == render.resolve():
            why = f"'{render}' is --png's file too; give each picture a file of its own"
            raise InputError([Problem("--render", "", why)])
    if target is None:
        found = Survey.of(pile, chosen)
        typer.echo(json.dumps(told_json(found.to_json(spec.name, chosen.name), knowledge))
                   if as_json else "\n".join(told_lines(survey_lines(spec.name, chosen.name, found),
                                                         knowledge)))  # fmt: skip
        falls: tuple[str, ...] = ()
    else:
        result = api.plan(pile, target, chosen, planner, all_solutions=all_solutions,
                          max_calls=max_calls, max_seconds=max_seconds)  # fmt: skip
        if explain:
            for line in explanation(target, analyzer, chosen.explain(pile, target)):
                say(line)
        doc = told_json(result.to_json(spec.name, chosen.name, planner, all_solutions), knowledge)
        typer.echo(json.dumps(doc) if as_json
                   else "\n".join(told_lines(plan_lines(spec.name, chosen.name, planner, result,
                                                         all_solutions), knowledge)))  # fmt: skip
        falls = result.falls
    if png is not None:
        from ..figures.mechanism import draw_verdict

        draw_verdict(spec, pile, chosen, png, target, falls)
        say(f"wrote {png}")
    if render is not None:
        from ..figures.views import draw_render

        draw_render(spec, render, target, falls)
        say(f"wrote {render}")
    if target is not None and result.sequence is None:
        if result.exhausted:
            say(gave_up(planner, result))
        raise typer.Exit(EXIT_NO)


def told_json(doc: dict, knowledge: MassKnowledge) -> dict:
    """The JSON answer, with what the analyzer was told of the masses where that is not the
    scene's (a plain run's JSON is what it always was)."""
    return doc if knowledge.exact else {**doc, **knowledge.to_json()}


def told_lines(lines: list[str], knowledge: MassKnowledge) -> list[str]:
    """The answer's lines, with what the analyzer was told after the first where that is not
    the scene's masses."""
    if knowledge.exact:
        return lines
    return [lines[0], f"masses told: {knowledge.label()} (the simulation weighs the scene's)",
            *lines[1:]]  # fmt: skip


def camera(resolution: str | None, *specs: Scene) -> SimParams:
    """The simulation settings with the front camera at `resolution`; a warning on stderr for
    each scene whose seams that is too coarse for."""
    from ..perception.segment import coarse_view_warning
    from ..sim.params import DEFAULT, with_camera

    params = DEFAULT if resolution is None else with_camera(DEFAULT, *o.resolution(resolution))
    for spec in specs:
        warning = coarse_view_warning(spec, params)
        if warning:
            say(f"warning: {warning}")
    return params


def explanation(target: str, analyzer: str, trace: list[str]) -> list[str]:
    head = (f"QS for {target} (paper line numbers):" if analyzer in ("qs", "qs-literal")
            else f"{analyzer} for {target}:")  # fmt: skip
    return [head, *("  " + line for line in trace)]


def survey_lines(scene: str, analyzer: str, found: Survey) -> list[str]:
    from .output import table

    rows = [[b, "yes" if not f else "no", (", ".join(f) if f else "-")
             + ("  (marginal)" if b in found.marginal else "")]
            for b, f in found.falls.items()]  # fmt: skip
    lines = [f"{scene}: what falls if a block is pulled out now ({analyzer})"]
    lines += table(["block", "safe", "falls"], rows, "lll", min_width=(5, 4))
    lines.append(f"{len(found.safe)} of {len(found.falls)} blocks can be pulled out at once.")
    if found.marginal:
        lines.append(
            "marginal: the exact reading, or contacts a pixel longer, would say otherwise."
        )
    return lines


def plan_lines(scene: str, analyzer: str, planner: str, result: Plan, all_solutions: bool
               ) -> list[str]:  # fmt: skip
    lines = [f"{scene}: pull out {result.target} ({analyzer}, planner {planner})"]
    if result.safe and not result.in_front:
        lines.append(f"{result.target} can be pulled out at once: nothing falls.")
    else:
        if not result.safe:
            lines.append(f"pulled now, it would drop: {', '.join(result.falls)}")
        if result.in_front:
            lines.append(f"in front of it: {', '.join(result.in_front)} (the arm takes "
                         f"{'it' if len(result.in_front) == 1 else 'them'} out first)")  # fmt: skip
        if result.sequence is None and not result.exhausted:
            lines.append("no safe sequence: every order of taking off those blocks collapses "
                         "something.")  # fmt: skip
        elif result.sequence is None:
            lines.append("no answer within the budget.")
        else:
            lines.append(f"sequence: {' -> '.join(result.sequence)}")
        if all_solutions and len(result.solutions) > 1:
            lines.append("all shortest sequences:")
            lines += [f"  {' -> '.join(s)}" for s in result.solutions]
    failed = f"failed sequences: {len(result.failed)}; " if planner == "pd" else ""
    lines.append(f"{failed}{analyzer} calls: {result.analyzer_calls}")
    return lines


def gave_up(planner: str, result: Plan) -> str:
    used = result.note.removeprefix("budget: ")
    hint = (
        "PD keeps every failed sequence in memory, so it stops at a million; "
        "--planner optimal gives the same answer with far fewer"
        if used.endswith(" sequences")
        else "raise --max-calls or --max-seconds"
    )
    return f"{planner} gave up: {used} used, no answer ({hint})"
