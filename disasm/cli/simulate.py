"""`disasm simulate`: take blocks off a pile in MuJoCo and report which others moved."""

from __future__ import annotations

import json
import sys
from typing import TYPE_CHECKING, Annotated

import typer

from ..errors import EXIT_NO
from . import options as o
from .output import command, say

if TYPE_CHECKING:
    from ..sim.runner import RunOutcome


@command(interrupted="interrupted; the log was closed")
def simulate(
    scene: Annotated[
        str,
        typer.Argument(
            help="A scene file or a bundled scene (c1, c2, c3); blocks with y and d make a pile "
            "several rows deep, simulated at their depths (docs/depth.md).",
            show_default=True,
        ),
    ] = "c2",
    block: Annotated[
        str | None, typer.Option("--block", "-b", help="The block to take off.")
    ] = None,
    sequence: Annotated[
        str | None, typer.Option(help="Blocks to take off in order, comma-separated: b6,b7,b5,b2.")
    ] = None,
    mode: o.ModeOpt = "arm",
    out: o.SceneOutOpt = None,
    as_json: o.JsonOpt = False,
    seed: Annotated[
        int, o.seed_option("Recorded in the manifest; the simulation is deterministic")
    ] = 0,
    keep_going: Annotated[
        bool, typer.Option("--keep-going", help="Go on after a step that made blocks move.")
    ] = False,
    pull_friction: Annotated[
        float,
        typer.Option(
            help="Friction of the pulled block against its neighbours (paper: 0; 0-10).",
            callback=o.within(0.0, 10.0, "Coulomb coefficient"),
        ),
    ] = 0.0,
    moved_cm: o.MovedCmOpt = None,
    moved_deg: o.MovedDegOpt = None,
    look: o.LookOpt = "default",
    log: Annotated[
        bool, typer.Option(help="Write run.mcap (Foxglove); --no-log is faster.")
    ] = True,
    images: Annotated[bool, typer.Option(help="Put front-camera frames into the log.")] = True,
) -> None:
    """Take blocks off a pile in MuJoCo and report which others moved (exit code 1 if any did,
    or if the arm dropped a block or could not pull one)."""
    from .. import api
    from ..model.scene import check_block_names
    from ..model.scene_file import load_scene

    spec = load_scene(scene)
    blocks = o.sequence(block, sequence)
    check_block_names(spec, "--sequence" if sequence else "--block", blocks)
    api.check_mode(mode)
    from ..sim.params import DEFAULT, with_look
    from ..sim.runner import default_out_dir, with_thresholds

    result = api.simulate(
        spec, blocks, mode, out_dir=out or default_out_dir(spec),
        params=with_look(with_thresholds(DEFAULT, moved_cm, moved_deg), look),
        keep_going=keep_going,
        pull_friction=pull_friction, log=log, images=images, seed=seed,
        command="disasm simulate " + " ".join(sys.argv[2:]), progress=say,
    )  # fmt: skip
    typer.echo(json.dumps(result.to_json()) if as_json else "\n".join(run_lines(result)))
    if result.collapsed or result.lost or result.failed:
        raise typer.Exit(EXIT_NO)


def run_lines(result: RunOutcome) -> list[str]:
    lines = [f"{result.scene}: {result.mode} removal of {', '.join(result.sequence)}"]
    for s in result.steps:
        if s.failed:
            lines.append(f"  {s.block}: NOT PULLED: {s.failed}")
            continue
        worst = max(s.displacement_m.values(), default=0.0)
        lines.append(f"  {s.block}: moved {', '.join(s.moved) or 'nothing'} "
                     f"(largest displacement {worst * 100:.1f} cm)")  # fmt: skip
        if s.lost and s.grip is not None:
            lines.append(f"    DROPPED: the pad let go during the {s.grip.phase} ({s.grip.why}); "
                         f"{s.block} is {s.ended}")  # fmt: skip
        if s.arm_contacts:
            lines.append(f"    warning: the arm touched {', '.join(s.arm_contacts)}")
    if len(result.steps) < len(result.sequence) and result.steps:
        last = result.steps[-1]
        why = "it was not pulled" if last.failed else "the pad dropped it" if last.lost else (
            "blocks moved")  # fmt: skip
        lines.append(f"stopped after {last.block}: {why} (--keep-going goes on)")
    if result.mode == "arm":
        lines.append(_tally(result))
    lines.append(f"{result.sim_seconds:.1f} s simulated in {result.wall_seconds:.1f} s; "
                 f"folder {result.out_dir}")  # fmt: skip
    if result.mcap:
        lines.append(f"log: {result.mcap} (open in Foxglove, or: disasm log {result.mcap})")
    if result.out_dir is not None:
        xml = result.out_dir / "scene.xml"
        lines.append(f"scene: {xml} (at its start state: python -m mujoco.viewer --mjcf={xml})")
    return lines


def _tally(result: RunOutcome) -> str:
    """The arm's run in one line: pulled, dropped, not pulled, what else moved."""
    pulled = [s for s in result.steps if not s.failed]
    whole = result.clean and len(result.steps) == len(result.sequence)
    return (f"pulled {len(pulled)} of {len(result.sequence)}: {len(result.lost)} dropped, "
            f"{len(result.failed)} not pulled, {len(result.moved)} others moved"
            + ("; clean" if whole else ""))  # fmt: skip
