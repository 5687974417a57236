"""`disasm perceive`: render the front camera, segment it, compare what it sees with the scene."""

from __future__ import annotations

import json
from typing import TYPE_CHECKING, Annotated, Any

import typer

from ..errors import EXIT_NO, InputError, Problem
from . import options as o
from .output import command, say
from .plan import camera

if TYPE_CHECKING:
    from pathlib import Path

    from ..scene import Scene


@command()
def perceive(
    scenes: Annotated[
        list[str], typer.Argument(help="A scene file or bundled scene; several with --sweep.")
    ],
    out: o.SceneOutOpt = None,
    as_json: o.JsonOpt = False,
    noise: Annotated[
        float,
        typer.Option(
            help="Gaussian pixel noise (sigma, 0-255) added to the render.",
            callback=o.within(0.0, 255.0, "grey levels"),
        ),
    ] = 0.0,
    blur: Annotated[
        int,
        typer.Option(
            help="Gaussian blur kernel (pixels, 0-99) applied first.",
            callback=o.within(0, 99, "pixels"),
        ),
    ] = 0,
    seed: Annotated[int, typer.Option(help="Seed of the noise.")] = 0,
    sweep: Annotated[
        bool, typer.Option("--sweep", help="Measure relation accuracy over noise, blur and c.")
    ] = False,
    resolution: o.ResolutionOpt = None,
) -> None:
    """Render the front camera, segment it, and compare what it sees with the scene."""
    from ..scene_file import load_scene

    specs = [load_scene(s) for s in scenes]
    if len(specs) > 1 and not sweep:
        raise InputError([Problem("SCENES", "", "several scenes only with --sweep")])
    from ..sim.runner import default_out_dir

    params = camera(resolution, *specs)
    folder = out or default_out_dir(specs[0])
    if sweep:
        from ..perception.sweep import sweep_into

        typer.echo(sweep_into(specs, folder, params, progress=say))
        say(f"wrote {folder}/sweep.png, sweep.md, sweep.json")
        return
    from ..perception.report import perceive_into

    summary = perceive_into(specs[0], folder, noise, blur, seed, params)
    typer.echo(json.dumps(summary) if as_json else "\n".join(lines(specs[0], summary, folder)))
    if not summary["relations_match"] or summary["missing"]:
        raise typer.Exit(EXIT_NO)


def lines(spec: Scene, summary: dict[str, Any], folder: Path) -> list[str]:
    worst = min(summary["blocks"].items(), key=lambda kv: kv[1]["iou"], default=None)
    lowest = f", lowest IoU {worst[1]['iou']:.3f} ({worst[0]})" if worst else ""
    out = [f"{spec.name}: {len(summary['blocks'])} of {len(spec.blocks)} blocks found{lowest}"]
    if summary["missing"] or summary["extra"]:
        missing = ", ".join(summary["missing"]) or "-"
        out.append(f"  missing: {missing}; unmatched segments: {len(summary['extra'])}")
    verdict = "equal the scene's" if summary["relations_match"] else "DIFFER from the scene's"
    out.append(f"  perceived lies_on relations {verdict}")
    out.append(f"  wrote {folder}/render.png, labels.png, relations.json")
    return out
