"""`disasm perceive`: render the front camera, segment it, compare what it sees with the scene;
or read a picture alone into a scene file."""

from __future__ import annotations

import json
import re
from pathlib import Path
from typing import TYPE_CHECKING, Annotated, Any

import typer

from ..errors import EXIT_NO, InputError, Problem
from ..model.scene import DEFAULT_DENSITY, DEFAULT_DEPTH_M
from ..provenance import SCHEMA_VERSION
from . import options as o
from .output import command, say
from .plan import camera

if TYPE_CHECKING:
    from ..model.scene import Scene


@command()
def perceive(
    ctx: typer.Context,
    scenes: Annotated[
        list[str],
        typer.Argument(
            help="A scene file or bundled scene (several with --sweep), or a "
            "front picture of a pile (.png, .jpg) to read into a scene file."
        ),
    ],
    out: Annotated[
        Path | None,
        typer.Option(
            parser=o.out_path,
            help="Output folder (default runs/<time>_<scene>/); for a picture, the "
            "scene file to write (default: print it).",
            show_default=False,
        ),
    ] = None,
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
    seed: Annotated[int, o.seed_option("Seed of the noise")] = 0,
    sweep: Annotated[
        bool, typer.Option("--sweep", help="Measure relation accuracy over noise, blur and c.")
    ] = False,
    resolution: o.ResolutionOpt = None,
    px_per_m: Annotated[
        float | None,
        typer.Option(
            help="A picture's scale: pixels per metre (required for a picture).",
            callback=o.within(1.0, 1e6, "pixels per metre"),
            show_default=False,
        ),
    ] = None,
    origin: Annotated[
        str | None,
        typer.Option(
            help="World X,Z (metres) of the picture's top-left corner (default: its "
            "left edge is x = 0, the lowest block stands on z = 0).",
            show_default=False,
        ),
    ] = None,
    camera_file: Annotated[
        Path | None,
        typer.Option(
            "--camera",
            help="A picture's camera (YAML: OpenCV pinhole intrinsics, distortion and the "
            "pose of the pile's front plane, see docs/perception.md): the picture is rectified "
            "onto the front plane first. Instead of --px-per-m and --origin.",
            show_default=False,
        ),
    ] = None,
    look: Annotated[
        str,
        o.look_option(
            "How the scene looks to the camera: default (the orthographic front camera, each "
            "block in its colour on black) or cardboard (the perspective front camera, 10 "
            "degrees off-axis, on cartons before a wall: writes its render and camera file, "
            "and reads them as anyone's picture)."
        ),
    ] = "default",
    density: o.DensityOpt = DEFAULT_DENSITY,
    depth: Annotated[
        float,
        typer.Option(
            help="The pile's depth, which a front picture cannot show (metres).",
            callback=o.within(1e-3, 100.0, "m"),
        ),
    ] = DEFAULT_DEPTH_M,
) -> None:
    """Render the front camera, segment it, and compare what it sees with the scene; or read a
    front picture of a pile into a scene file every command accepts."""
    from ..perception import is_picture

    if any(is_picture(s) for s in scenes):
        if len(scenes) > 1 or sweep:
            why = "one picture at a time, without scenes or --sweep"
            raise InputError([Problem("SCENE", "", why)])
        o.not_for(ctx, ("noise", "blur", "seed", "resolution", "look"), "a picture, only to a "
                  "scene's render")  # fmt: skip
        if camera_file is not None:
            o.not_for(ctx, ("px_per_m", "origin"), "a picture with --camera, whose pose places "
                      "it")  # fmt: skip
        read_picture(Path(scenes[0]), out, as_json, px_per_m, origin, density, depth,
                     camera_file)  # fmt: skip
        return
    o.not_for(ctx, ("px_per_m", "origin", "density", "depth", "camera_file"), "a scene, only "
              "to a picture (a scene's geometry is known)")  # fmt: skip
    from ..model.scene_file import load_scene

    specs = [load_scene(s) for s in scenes]
    if len(specs) > 1 and not sweep:
        raise InputError([Problem("SCENES", "", "several scenes only with --sweep")])
    from ..sim.runner import default_out_dir

    params = camera(resolution, *specs)
    folder = out or default_out_dir(specs[0])
    if look != "default":
        if sweep:
            raise InputError([Problem("--sweep", "", f"measures the default look; leave out "
                                      f"--look {look}")])  # fmt: skip
        from ..perception.angled import angled_into
        from ..sim.params import with_look

        summary = angled_into(specs[0], folder, with_look(params, look), noise, blur, seed)
        typer.echo(json.dumps(summary) if as_json else "\n".join(angled_lines(summary, folder)))
        if not summary["relations_match"]:
            raise typer.Exit(EXIT_NO)
        return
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


def read_picture(path: Path, out: Path | None, as_json: bool, px_per_m: float | None,
                 origin: str | None, density: float, depth: float,
                 camera_file: Path | None = None) -> None:  # fmt: skip
    from ..atomic import write_text
    from ..model.scene_write import scene_yaml
    from ..outputs import file_target
    from ..perception.blocks import SceneSettings
    from ..perception.camera import load_camera
    from ..perception.picture import scene_from_picture, scene_through_camera

    if px_per_m is None and camera_file is None:
        raise InputError([Problem("--px-per-m", "", "a picture needs its scale: how many "
                                  "pixels one metre spans (or its --camera)")])  # fmt: skip
    inputs = [path] if camera_file is None else [path, camera_file]
    if out is not None:
        file_target(out, "--out", inputs)  # never the picture itself, nor a device
    how = f"at {px_per_m:g} px/m" if camera_file is None else f"through {camera_file.name}"
    settings = SceneSettings(name=_name(path.stem), density=density, depth=depth,
                             description=f"read from {path.name} {how}")  # fmt: skip
    if camera_file is not None:
        picture = scene_through_camera(path, load_camera(camera_file), settings)
    else:
        assert px_per_m is not None
        picture = scene_from_picture(path, px_per_m, o.point(origin, "--origin"), settings)
    text = scene_yaml(picture.scene, f"read by disasm perceive from {path.name}", digits=6)
    for w in picture.warnings:
        say(f"warning: {w}")
    if out is not None:
        write_text(out, text, inputs)
    if as_json:
        cal, n = picture.calibration, len(picture.scene.blocks)
        typer.echo(json.dumps({
            "schema_version": SCHEMA_VERSION, "image": str(path), "blocks": n,
            "px_per_m": cal.px_per_m, "origin": [cal.x_left, cal.z_top],
            "scene": str(out) if out else None, "warnings": list(picture.warnings),
        }))  # fmt: skip
    elif out is None:
        typer.echo(text, nl=False)
    else:
        say(f"{path}: {len(picture.scene.blocks)} blocks; wrote {out}")


def _name(stem: str) -> str:
    """A scene name from a file name: letters, digits, - and _, starting with a letter."""
    name = re.sub(r"[^A-Za-z0-9_\-]", "-", stem)[:64]
    return name if name[:1].isalpha() else f"p{name}"[:64]


def angled_lines(summary: dict[str, Any], folder: Path) -> list[str]:
    extra = f", {len(summary['extra'])} unmatched segments" if summary["extra"] else ""
    missing = f"; missing: {', '.join(summary['missing'])}" if summary["missing"] else ""
    out = [f"{summary['scene']}: {len(summary['blocks']) - len(summary['extra'])} blocks found "
           f"through the perspective camera{extra}{missing}"]  # fmt: skip
    verdict = "equal the scene's" if summary["relations_match"] else "DIFFER from the scene's"
    out.append(f"  perceived lies_on relations {verdict}")
    for key, what in (("lies_on_missed", "missed"), ("lies_on_extra", "extra")):
        if summary[key]:
            out.append(f"  {what}: " + ", ".join(f"{a} on {b}" for a, b in summary[key]))
    out.append(f"  wrote {folder}/angled.png, angled_camera.yaml, labels.png, relations.json")
    out.append(f"  read it as a picture: disasm perceive {folder}/angled.png --camera "
               f"{folder}/angled_camera.yaml")  # fmt: skip
    return out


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
