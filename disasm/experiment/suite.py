"""Which scenes an evaluation runs: suite names (`all-configs`), bundled scenes, files, globs."""

from __future__ import annotations

import glob
from collections.abc import Sequence
from pathlib import Path
from typing import TYPE_CHECKING

from ..errors import InputError, Problem, SceneError
from ..model.scene import Scene
from ..model.scene_file import bundled_scene_names, load_scene

if TYPE_CHECKING:  # the simulation loads only where runs happen
    pass


SUITES = {"all-configs": ("c1", "c2", "c3")}


def resolve_suite(args: Sequence[str]) -> tuple[str, list[Scene]]:
    """Suite names (`all-configs`), bundled scene names, files and globs, in order given."""
    names: list[str] = []
    for arg in args:
        if arg in SUITES:
            names += SUITES[arg]
        elif arg in bundled_scene_names() or Path(arg).is_file():
            names.append(arg)
        elif glob.has_magic(arg):
            found = sorted(glob.glob(arg))
            if not found:
                raise InputError([Problem(arg, "", "the pattern matches no file")])
            names += found
        else:
            names.append(arg)  # load_scene says what is wrong with it
    scenes: list[Scene] = []
    problems: list[Problem] = []
    for n in names:  # every bad file is reported at once, not only the first
        try:
            scenes.append(load_scene(n))
        except InputError as exc:
            problems += exc.problems
    if problems:
        raise SceneError(problems)
    seen: dict[str, str] = {}
    for name, scene in zip(names, scenes, strict=True):
        if scene.name in seen:
            raise InputError([Problem(
                name, "name", f"scene name '{scene.name}' is also that of {seen[scene.name]}; "
                "the report keys configurations by name",
            )])  # fmt: skip
        seen[scene.name] = name
    if len(args) == 1 and not glob.has_magic(args[0]):
        suite = args[0]
    elif len(scenes) <= 4:
        suite = "+".join(s.name for s in scenes)
    else:
        suite = f"{len(scenes)} scenes ({scenes[0].name} ... {scenes[-1].name})"

    return suite, scenes
