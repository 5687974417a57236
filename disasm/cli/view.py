"""`disasm view`: the scene in MuJoCo's viewer, at a run's start state."""

from __future__ import annotations

import os

import typer

from ..errors import EXIT_ENVIRONMENT
from . import options as o
from .output import command, say


@command()
def view(scene: o.SceneArg) -> None:
    """Open the scene in MuJoCo's viewer (needs a display; otherwise says what to open instead)."""
    from ..model.scene_file import load_scene

    spec = load_scene(scene)
    from ..sim.runner import default_out_dir, write_start_scene

    world, xml_path = write_start_scene(spec, default_out_dir(spec))
    if not (os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY")):
        say(f"no display here, so no viewer. The scene is in {xml_path}: on a machine with a "
            f"screen run `python -m mujoco.viewer --mjcf={xml_path}`, or open a run's run.mcap "
            f"in Foxglove (disasm simulate {spec.name} --block B writes one).")  # fmt: skip
        raise typer.Exit(EXIT_ENVIRONMENT)
    import mujoco.viewer

    # the run's start state (the arm stowed on its platform), as `disasm simulate` begins
    mujoco.viewer.launch(world.model, world.data)
