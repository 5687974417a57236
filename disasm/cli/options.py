"""The options the commands share, their checks and completions, and the parsing of their texts.

Choices (analyzers, planners, modes, styles, bundled scenes) complete in the shell and are listed
in `--help`; they stay plain strings so that a wrong one gets the library's own message, with
its "did you mean" (and `--analyzer` takes a comma list).
"""

from __future__ import annotations

import re
from collections.abc import Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Annotated, Any

import typer

from ..errors import InputError, Problem

if TYPE_CHECKING:
    from ..experiment.generate import Draw

ANALYZERS = (
    "qs",
    "qs-literal",
    "qs-front",
    "qs+",
    "lp",
    "lp-nominal",
    "lp-robust",
    "lp-robust-nominal",
    "lp-sampled",
    "lp-maxset",
    "lp-maxset-nominal",
    "sim",
    "none",
)  # as reasoning.ANALYZERS (tested)
PLANNERS = ("pd", "optimal")
# as experiment.generate.STYLES, "mixed" and its WALL_STYLE (tested)
STYLES = ("packed", "shifted", "irregular", "mixed", "wall3d")
MODES = ("arm", "vanish")


def _completing(*choices: str) -> Any:
    return lambda incomplete: [c for c in choices if c.startswith(incomplete)]


def _scene_names(incomplete: str) -> list[str]:
    from ..model.scene_file import bundled_scene_names

    return [n for n in ("all-configs", *bundled_scene_names()) if n.startswith(incomplete)]


def within(low: float, high: float, unit: str) -> Any:
    """An option callback: the value must be a finite number from `low` to `high` (NaN and the
    infinities pass click's own range checks, and each of them hung or silenced a run)."""

    def check(value: float | None) -> float | None:
        if value is not None and not (low <= value <= high):  # NaN fails this too
            raise typer.BadParameter(f"{value:g} is not a number from {low:g} to {high:g} ({unit})")
        return value

    return check


def counted(low: int, high: int, what: str) -> Any:
    """An option callback: a whole number from `low` to `high` (the limit is quoted, so a
    billion piles is one line at once instead of memory filling up before the first pile)."""

    def check(value: int | None) -> int | None:
        if value is not None and not (low <= value <= high):
            raise typer.BadParameter(f"{value} is not a whole number from {low:,} to {high:,} "
                                     f"({what})")  # fmt: skip
        return value

    return check


MAX_SEED = 2**32 - 1  # as model.scene.MAX_SEED (tested): one rule for every seed


def seed_option(help: str) -> Any:
    """A `--seed`: every command takes the same whole numbers, 0 to 2^32 - 1."""
    return typer.Option(
        help=f"{help} (0 to {MAX_SEED:,}).", callback=counted(0, MAX_SEED, "a seed")
    )


def cluster_address(value: str | None) -> str | None:
    """Checked before anything is written: `bogus` used to leave an empty --out and a
    traceback."""
    if value is not None and not re.fullmatch(r"[a-z][a-z0-9+]*://[^\s/:]+:\d{1,5}", value):
        raise typer.BadParameter(f"'{value}' is not a scheduler address like tcp://HOST:8786")
    return value


SceneArg = Annotated[
    str,
    typer.Argument(help="A scene file (.yaml) or a bundled scene: c1, c2, c3. A block's "
                   "optional y and d (its front face behind the front plane, its depth) make a "
                   "pile several rows deep (docs/scene-format.md).", show_default=False,
                   autocompletion=_scene_names),
]  # fmt: skip
AnalyzerOpt = Annotated[
    str,
    typer.Option(
        help="Stability analyzer: qs (the paper), qs-literal, qs-front (QS on what the front "
        "view shows of a pile in depth), qs+ (QS with more rules), "
        "lp (rigid-block statics with a margin; what falls is the collapse mechanism), "
        "lp-nominal (the same, no margin), lp-robust and lp-robust-nominal (lp with and "
        "without its margin, for every mass in the ranges: see --mass-range), lp-sampled (lp "
        "for the told masses and 5 random draws in the ranges), "
        "lp-maxset and lp-maxset-nominal (the same "
        "statics; what falls is all but the largest set that can stand), sim (the pile as "
        "told, simulated in MuJoCo without the block: slow), none (no reasoning: "
        "every block is safe; the baseline).",
        autocompletion=_completing(*ANALYZERS),
    ),
]
DensityOpt = Annotated[
    float,
    typer.Option(help="The goods' density (kg/m^3), for masses the scene cannot give: a "
                 "picture's blocks, or blocks the camera finds that the scene does not name.",
                 callback=within(1e-3, 1e5, "kg/m^3")),
]  # fmt: skip
MassesOpt = Annotated[
    str,
    typer.Option(help="What the analyzers are told each block weighs: scene (its own mass, "
                 "as the paper has it), density[:KG_PER_M3] (density x volume; 100 kg/m^3 when "
                 "not given) or jitter:PCT[:SEED] (the scene's masses off by up to PCT % either "
                 "way). The simulation always weighs the scene's masses (docs/scene-format.md)."),
]  # fmt: skip
MassRangeOpt = Annotated[
    str | None,
    typer.Option(help="LO,HI: every block may weigh LO to HI times the mass it is told (e.g. "
                 "0.5,2); lp-robust calls a pull safe only if the pile stands for all of them. "
                 "A block's own mass_range in the scene file (kg) wins over it."),
]  # fmt: skip
JsonOpt = Annotated[bool, typer.Option("--json", help="Print one JSON object on stdout.")]


def out_path(text: str) -> Path:
    """An --out value: an empty one (an unset $OUT) is refused instead of meaning the current
    folder."""
    if not text.strip():
        raise typer.BadParameter("is empty (an unset variable?); name where to write")
    return Path(text)


def in_path(text: str) -> Path:
    """A folder to read (`--from`): an empty one is refused instead of meaning the current
    folder."""
    if not text.strip():
        raise typer.BadParameter("is empty (an unset variable?); name the folder to read")
    return Path(text)


SceneOutOpt = Annotated[
    Path | None,
    typer.Option(help="Output folder (default runs/<time>_<scene>/).", parser=out_path),
]
BlocksOpt = Annotated[str, typer.Option(help="Blocks per pile, N..M.")]
StyleOpt = Annotated[
    str,
    typer.Option(
        help="packed (walls, towers), shifted (overhangs, bridges, counterweights), "
        "irregular, mixed (the three in turn), or wall3d (cartons in rows 2-3 deep, like a "
        "truck's wall: scene files with y and d).",
        autocompletion=_completing(*STYLES),
    ),
]
MaxAttemptsOpt = Annotated[
    int,
    typer.Option(help="Draws per pile before giving up.", callback=counted(1, 100_000, "draws")),
]
ClusterOpt = Annotated[
    str | None,
    typer.Option(
        help="Run on an existing Dask distributed cluster (its scheduler's address, e.g. "
        "tcp://host:8786) instead of local processes; needs disasm's cluster extra. Tasks "
        "and results travel as pickles: connect only to a scheduler you trust.",
        callback=cluster_address,
    ),
]
WorkersOpt = Annotated[
    int | None,
    typer.Option(
        help="Parallel processes (default and at most: the number of cores).",
        callback=counted(1, 4096, "processes"),
    ),
]
PlannerOpt = Annotated[
    str,
    typer.Option(
        help="pd (the paper's brute force over orderings) or optimal (a search over sets: the "
        "same answer, far fewer calls).",
        autocompletion=_completing(*PLANNERS),
    ),
]
MaxCallsOpt = Annotated[
    int | None,
    typer.Option(
        help="Stop planning after this many analyzer calls.",
        callback=counted(1, 10**12, "analyzer calls"),
    ),
]
ModeOpt = Annotated[
    str,
    typer.Option(help="arm: the arm pulls each block out; vanish: it leaves the world at once.",
                 autocompletion=_completing(*MODES)),
]  # fmt: skip
LOOKS = ("default", "cardboard")  # sim.params.LOOKS, without importing the simulation here


def _look(value: str) -> str:
    if value not in LOOKS:
        raise typer.BadParameter(f"unknown look {value!r}; use one of {', '.join(LOOKS)}")
    return value


def look_option(help: str) -> Any:
    return typer.Option(help=help, callback=_look, autocompletion=_completing(*LOOKS))


LookOpt = Annotated[
    str,
    look_option("How the world looks to its cameras: default (each block in its colour on "
                "black) or cardboard (one textured brown with tape and labels, before a grey "
                "wall, under a lamp; read as anyone's picture)."),
]  # fmt: skip
MovedCmOpt = Annotated[
    float | None,
    typer.Option(help="A block moved if displaced more than this (default 1 cm; 0.01-100).",
                 callback=within(0.01, 100.0, "cm")),
]  # fmt: skip
MovedDegOpt = Annotated[
    float | None,
    typer.Option(help="... or turned more than this (default 5 degrees; 0.01-180).",
                 callback=within(0.01, 180.0, "degrees")),
]  # fmt: skip
ResolutionOpt = Annotated[
    str | None,
    typer.Option(
        help="Front camera image size, WIDTHxHEIGHT pixels (default 1280x960).",
        show_default=False,
    ),
]


def not_for(ctx: typer.Context, names: tuple[str, ...], what: str) -> None:
    """Options typed on the command line that do nothing here are an error, not ignored."""
    given = [n for n in names if _typed(ctx, n)]
    if given:
        flags = {p.name: p.opts[0] for p in ctx.command.params if p.opts}
        shown = ", ".join(flags.get(n, "--" + n.replace("_", "-")) for n in given)
        verb = "does" if len(given) == 1 else "do"
        raise InputError([Problem(shown, "", f"{verb} not apply to {what}")])


def _typed(ctx: typer.Context, name: str) -> bool:
    source = ctx.get_parameter_source(name)
    return source is not None and source.name == "COMMANDLINE"


def resolution(text: str) -> tuple[int, int]:
    """'1280x960' -> (1280, 960); the library checks the sizes."""
    match = re.fullmatch(r"\s*(\d+)\s*[xX×]\s*(\d+)\s*", text)
    if not match:
        raise InputError(
            [Problem("--resolution", "", f"expected WIDTHxHEIGHT such as 1280x960, got {text!r}")]
        )
    return int(match[1]), int(match[2])


def point(text: str | None, option: str) -> tuple[float, float] | None:
    """'X,Z' in metres -> (x, z); None stays None."""
    if text is None:
        return None
    try:
        x, z = (float(v) for v in text.split(","))
    except ValueError:
        x = z = float("nan")
    if not (abs(x) <= 1000 and abs(z) <= 1000):  # NaN fails this too
        raise InputError([Problem(option, "", f"expected X,Z in metres (each -1000 to 1000), "
                                  f"such as 0,1.2; got {text!r}")])  # fmt: skip
    return x, z


def sequence(block: str | None, blocks: str | None) -> list[str]:
    """--block B or --sequence B1,B2,...: the blocks to take off, each once."""
    if (block is None) == (blocks is None):
        message = "give exactly one: --block B or --sequence B1,B2,..."
        raise InputError([Problem("--block/--sequence", "", message)])
    if block is not None:
        return [block]
    listed = [b.strip() for b in (blocks or "").split(",")]
    if any(not b for b in listed) and any(listed):
        why = f"an empty block name in {blocks!r} (two commas, or one at an end)"
        raise InputError([Problem("--sequence", "", why)])
    listed = [b for b in listed if b]
    doubles = sorted({b for b in listed if listed.count(b) > 1})
    if doubles:
        raise InputError([Problem("--sequence", "", f"{', '.join(doubles)} appears twice; a "
                                  "block can be taken off once")])  # fmt: skip
    if not listed:
        raise InputError([Problem("--sequence", "", "no blocks given")])
    return listed


def block_counts(text: str) -> tuple[int, int]:
    """'8..30' (or '12') -> (8, 30), with a one-line error for anything else."""
    lo, sep, hi = text.partition("..")
    try:
        span = (int(lo), int(hi) if sep else int(lo))
    except ValueError:
        span = (0, -1)
    if not 2 <= span[0] <= span[1] <= 200:
        raise InputError(
            [Problem("--blocks", "", f"expected N..M with 2 <= N <= M <= 200, got '{text}'")]
        )
    return span


def draw_of(blocks: str, style: str) -> Draw:
    """--blocks and --style as what to draw, with a one-line error for a bad one."""
    from ..experiment.generate import STYLES as DRAWN
    from ..experiment.generate import Draw

    if style not in STYLES:
        raise InputError([Problem("--style", "", f"unknown style '{style}'; use "
                                  f"{', '.join(DRAWN)}, mixed or wall3d")])  # fmt: skip
    return Draw(block_counts(blocks), style)


def png_path(path: Path, option: str, inputs: Sequence[Path] = ()) -> None:
    """A picture's path: in a folder that exists, ending in .png, and nothing there but a
    regular file that disasm may replace (outputs.file_target)."""
    from ..outputs import file_target

    if path.suffix.lower() != ".png":
        raise InputError([Problem(option, "", f"'{path}' should end in .png")])
    file_target(path, option, inputs)
