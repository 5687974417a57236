"""The `disasm` command line: parse, call one library function, print (a table or --json).

Domain errors are caught only here and become one line per problem plus an exit code
(errors.py). MuJoCo, OpenCV and the renderer are imported inside the commands that need them,
so `disasm plan` starts fast.
"""

from __future__ import annotations

import contextlib
import json
import re
import sys
from pathlib import Path
from typing import TYPE_CHECKING, Annotated, Any

import typer

from ..errors import (
    EXIT_INTERRUPTED,
    EXIT_NO,
    EXIT_TRIALS_FAILED,
    DisasmError,
    InputError,
    Problem,
)
from ..provenance import SCHEMA_VERSION, version_text

if TYPE_CHECKING:  # annotations only: the modules load lazily, where they are needed
    from ..relations import Relations
    from ..scene import Scene
    from ..sim.params import SimParams

MIN_IMAGE_PX, MAX_IMAGE_PX = 64, 4096  # the upper bound keeps one frame under 50 MB
# what `evaluate` writes into its folder, cleared before a new evaluation there
EVALUATION_FILES = ("summary.json", "report.md", "manifest.json", "matrix_*.png", "analyzers.png",
                    "trials", "pd")  # fmt: skip

app = typer.Typer(
    help="Which blocks of a pile can a robot pull out without a collapse? "
    "QS and PD as published (Walega et al.), plus simulation.",
    no_args_is_help=True,
    pretty_exceptions_enable=False,
)


def _print_version(value: bool) -> None:
    if value:
        typer.echo(version_text())
        raise typer.Exit()


@app.callback()
def _main(
    version: Annotated[
        bool,
        typer.Option("--version", callback=_print_version, is_eager=True,
                     help="Print the versions of disasm, Python and its libraries, and exit."),
    ] = False,
) -> None:  # fmt: skip
    # the app's help is Typer(help=...) above; this callback only carries --version
    pass


def _within(low: float, high: float, unit: str) -> Any:
    """An option callback: the value must be a finite number from `low` to `high` (NaN and the
    infinities pass click's own range checks, and each of them hung or silenced a run)."""

    def check(value: float | None) -> float | None:
        if value is not None and not (low <= value <= high):  # NaN fails this too
            raise typer.BadParameter(f"{value:g} is not a number from {low:g} to {high:g} ({unit})")
        return value

    return check


def _cluster_address(value: str | None) -> str | None:
    """Checked before anything is written: `bogus` used to leave an empty --out and a
    traceback."""
    if value is not None and not re.fullmatch(r"[a-z][a-z0-9+]*://[^\s/:]+:\d{1,5}", value):
        raise typer.BadParameter(f"'{value}' is not a scheduler address like tcp://HOST:8786")
    return value


SceneArg = Annotated[
    str,
    typer.Argument(help="A scene file (.yaml) or a bundled scene: c1, c2, c3.", show_default=False),
]
AnalyzerOpt = Annotated[
    str,
    typer.Option(
        help="Stability analyzer: qs (the paper), qs-literal, qs+ (QS with more rules), "
        "lp (exact statics with a margin) or lp-nominal (exact statics, no margin)."
    ),
]
JsonOpt = Annotated[bool, typer.Option("--json", help="Print one JSON object on stdout.")]
SceneOutOpt = Annotated[
    Path | None, typer.Option(help="Output folder (default runs/<time>_<scene>/).")
]
WorkersOpt = Annotated[
    int | None,
    typer.Option(help="Parallel processes (default and at most: the number of cores).", min=1),
]
PlannerOpt = Annotated[
    str,
    typer.Option(
        help="pd (the paper's brute force over orderings) or optimal (a search over sets: the "
        "same answer, far fewer calls)."
    ),
]
MaxCallsOpt = Annotated[
    int | None, typer.Option(help="Stop planning after this many analyzer calls.", min=1)
]
ModeOpt = Annotated[
    str,
    typer.Option(help="arm: the arm pulls each block out; vanish: it leaves the world at once."),
]
MovedCmOpt = Annotated[
    float | None,
    typer.Option(help="A block moved if displaced more than this (default 1 cm; 0.01-100).",
                 callback=_within(0.01, 100.0, "cm")),
]  # fmt: skip
MovedDegOpt = Annotated[
    float | None,
    typer.Option(help="... or turned more than this (default 5 degrees; 0.01-180).",
                 callback=_within(0.01, 180.0, "degrees")),
]  # fmt: skip
ResolutionOpt = Annotated[
    str | None,
    typer.Option(
        help="Front camera image size, WIDTHxHEIGHT pixels (default 1280x960).",
        show_default=False,
    ),
]


def _check_mode(mode: str) -> None:
    if mode not in ("arm", "vanish"):
        raise InputError([Problem("--mode", "", f"unknown mode '{mode}'; use arm or vanish")])


def _fail(exc: DisasmError) -> typer.Exit:
    for line in exc.lines():
        typer.echo(line, err=True)
    return typer.Exit(exc.exit_code)


@app.command()
def plan(
    scene: SceneArg,
    target: Annotated[
        str | None,
        typer.Option(
            "--target", "-t", help="The block to pull out; without it, a table of every block."
        ),
    ] = None,
    analyzer: AnalyzerOpt = "qs",
    as_json: JsonOpt = False,
    all_solutions: Annotated[
        bool,
        typer.Option(
            "--all-solutions", help="List every shortest safe sequence, not only the first."
        ),
    ] = False,
    png: Annotated[
        Path | None,
        typer.Option(help="Also draw the pile (from its bitmap) with the target and its fall set."),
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
    resolution: ResolutionOpt = None,
    planner: PlannerOpt = "pd",
    max_calls: MaxCallsOpt = None,
    max_seconds: Annotated[
        float | None,
        typer.Option(
            help="Stop planning after this many seconds (no answer, exit 1).",
            callback=_within(0.0, 86_400.0, "seconds"),
        ),
    ] = None,
) -> None:
    """What falls if each block is pulled; with --target, a shortest safe sequence (PD's)."""
    from ..planning import get_planner, survey
    from ..reasoning import get_analyzer
    from ..relations import Pile, relations_of
    from ..scene import check_block_names, load_scene

    try:
        spec = load_scene(scene)
        if target is not None:
            check_block_names(spec, "--target", [target])
        chosen = get_analyzer(analyzer)
        search = get_planner(planner)
        if resolution is not None and not from_render:
            raise InputError([Problem("--resolution", "", "only with --from-render")])
        rel = _perceived(spec, _camera(resolution, spec)) if from_render else relations_of(spec)
        pile = Pile.of(rel)
        if png is not None:
            _check_writable(png, "--png")
        if target is None:
            table = survey(pile, chosen)
            analyze = getattr(chosen, "analyze", None)  # statics flags its knife edges
            marginal = {b for b in table if analyze(pile, b).marginal} if analyze else None
            _print_survey(spec.name, chosen.name, table, as_json, marginal)
            falls = ()
        else:
            result = search(target, pile, chosen, all_solutions, max_calls=max_calls,
                            max_seconds=max_seconds)  # fmt: skip
            if explain:
                _explain(target, pile, analyzer)
            _print_plan(spec.name, chosen.name, planner, result, as_json, all_solutions)
            falls = result.falls
        if png is not None:
            from ..figures.pile import draw_pile

            draw_pile(spec, png, target=target, falls=falls)
            typer.echo(f"wrote {png}", err=True)
    except DisasmError as exc:
        raise _fail(exc) from None
    if target is not None and result.sequence is None:
        if result.exhausted:
            used = result.note.removeprefix("budget: ")
            hint = (
                "PD keeps every failed sequence in memory, so it stops at a million; "
                "--planner optimal gives the same answer with far fewer"
                if used.endswith(" sequences")
                else "raise --max-calls or --max-seconds"
            )
            typer.echo(f"{planner} gave up: {used} used, no answer ({hint})", err=True)
        raise typer.Exit(EXIT_NO)


def _perceived(spec: Scene, params: SimParams) -> Relations:
    """Relations from the front camera's render; every block must have been found."""
    from ..perception.segment import perceive, perceived_relations

    perception, _ = perceive(spec, params=params)
    if perception.missing or perception.extra:
        found = ", ".join(perception.missing) or "none"
        raise InputError([Problem(
            "--from-render", "",
            f"perception did not see the pile as the scene has it (missing: {found}; "
            f"{len(perception.extra)} unmatched segments); see disasm perceive "
            f"{spec.name} --out DIR",
        )])  # fmt: skip
    return perceived_relations(spec, perception)


def _camera(resolution: str | None, *specs: Scene) -> SimParams:
    """The simulation parameters with the front camera at `resolution` (WIDTHxHEIGHT); warns on
    stderr for each scene whose seams that is too coarse for."""
    from dataclasses import replace

    from ..perception.segment import coarse_view_warning
    from ..sim.params import DEFAULT

    params = DEFAULT
    if resolution is not None:
        w, h = _parse_resolution(resolution)
        params = replace(DEFAULT, image_width_px=w, image_height_px=h)
    for spec in specs:
        warning = coarse_view_warning(spec, params)
        if warning:
            typer.echo(f"warning: {warning}", err=True)
    return params


def _parse_resolution(text: str) -> tuple[int, int]:
    match = re.fullmatch(r"\s*(\d+)\s*[xX×]\s*(\d+)\s*", text)
    if not match:
        raise InputError(
            [Problem("--resolution", "", f"expected WIDTHxHEIGHT such as 1280x960, got {text!r}")]
        )
    w, h = int(match[1]), int(match[2])
    if min(w, h) < MIN_IMAGE_PX or max(w, h) > MAX_IMAGE_PX:
        raise InputError([Problem(
            "--resolution", "",
            f"{w}x{h} is outside {MIN_IMAGE_PX}-{MAX_IMAGE_PX} pixels per side",
        )])  # fmt: skip
    return w, h


def _check_writable(path: Path, option: str) -> None:
    parent = path.parent if str(path.parent) else Path(".")
    if not parent.is_dir():
        raise InputError(
            [
                Problem(
                    option,
                    "",
                    f"folder '{parent}' does not exist; create it or choose another path",
                )
            ]
        )
    if path.suffix.lower() != ".png":
        raise InputError([Problem(option, "", f"'{path}' should end in .png")])


def _explain(target: str, pile: object, analyzer: str) -> None:
    from ..reasoning import ANALYZERS

    trace = ANALYZERS[analyzer].explain(pile, target)  # type: ignore[arg-type]
    if analyzer in ("qs", "qs-literal"):
        typer.echo(f"QS for {target} (paper line numbers):", err=True)
    else:
        typer.echo(f"{analyzer} for {target}:", err=True)
    for line in trace:
        typer.echo("  " + line, err=True)


def _print_survey(
    scene: str, analyzer: str, table: dict[str, tuple[str, ...]], as_json: bool,
    marginal: set[str] | None = None,
) -> None:  # fmt: skip
    marginal = marginal or set()
    if as_json:
        blocks = {b: {"safe": not f, "falls": list(f), **({"marginal": True} if b in marginal
                  else {})} for b, f in table.items()}  # fmt: skip
        doc = {
            "schema_version": SCHEMA_VERSION,
            "scene": scene,
            "analyzer": analyzer,
            "blocks": blocks,
        }
        typer.echo(json.dumps(doc))
        return
    width = max(len(b) for b in table)
    typer.echo(f"{scene}: what falls if a block is pulled out now ({analyzer})")
    typer.echo(f"{'block':<{max(width, 5)}}  safe  falls")
    for b, f in table.items():
        note = "  (marginal)" if b in marginal else ""
        typer.echo(
            f"{b:<{max(width, 5)}}  {'yes' if not f else 'no ':<4}  {', '.join(f) if f else '-'}"
            + note
        )
    safe = sum(1 for f in table.values() if not f)
    typer.echo(f"{safe} of {len(table)} blocks can be pulled out at once.")
    if marginal:
        typer.echo("marginal: the exact reading, or contacts a pixel longer, would say otherwise.")


def _print_plan(
    scene: str, analyzer: str, planner: str, result: object, as_json: bool, all_solutions: bool
) -> None:
    from ..planning import Plan

    assert isinstance(result, Plan)
    if as_json:
        doc = {
            "schema_version": SCHEMA_VERSION,
            "scene": scene,
            "analyzer": analyzer,
            "planner": planner,
            "target": result.target,
            "safe": result.safe,
            "falls": list(result.falls),
            "sequence": list(result.sequence) if result.sequence is not None else None,
            "failed": [list(s) for s in result.failed],
            "analyzer_calls": result.analyzer_calls,
            "exhausted": result.exhausted,
        }
        if all_solutions:
            doc["solutions"] = [list(s) for s in result.solutions]
        typer.echo(json.dumps(doc))
        return
    typer.echo(f"{scene}: pull out {result.target} ({analyzer}, planner {planner})")
    if result.safe:
        typer.echo(f"{result.target} can be pulled out at once: nothing falls.")
    else:
        typer.echo(f"pulled now, it would drop: {', '.join(result.falls)}")
        if result.sequence is None and not result.exhausted:
            typer.echo(
                "no safe sequence: every order of taking off those blocks collapses something."
            )
        elif result.sequence is None:
            typer.echo("no answer within the budget.")
        else:
            typer.echo(f"sequence: {' -> '.join(result.sequence)}")
        if all_solutions and len(result.solutions) > 1:
            typer.echo("all shortest sequences:")
            for s in result.solutions:
                typer.echo(f"  {' -> '.join(s)}")
    failed = f"failed sequences: {len(result.failed)}; " if planner == "pd" else ""
    typer.echo(f"{failed}{analyzer} calls: {result.analyzer_calls}")


@app.command()
def simulate(
    scene: Annotated[
        str, typer.Argument(help="A scene file or a bundled scene (c1, c2, c3).", show_default=True)
    ] = "c2",
    block: Annotated[
        str | None, typer.Option("--block", "-b", help="The block to take off.")
    ] = None,
    sequence: Annotated[
        str | None, typer.Option(help="Blocks to take off in order, comma-separated: b6,b7,b5,b2.")
    ] = None,
    mode: ModeOpt = "arm",
    out: SceneOutOpt = None,
    as_json: JsonOpt = False,
    seed: Annotated[
        int, typer.Option(help="Recorded in the manifest; the simulation is deterministic.")
    ] = 0,
    keep_going: Annotated[
        bool, typer.Option("--keep-going", help="Go on after a step that made blocks move.")
    ] = False,
    pull_friction: Annotated[
        float,
        typer.Option(
            help="Friction of the pulled block against its neighbours (paper: 0; 0-10).",
            callback=_within(0.0, 10.0, "Coulomb coefficient"),
        ),
    ] = 0.0,
    moved_cm: MovedCmOpt = None,
    moved_deg: MovedDegOpt = None,
    log: Annotated[
        bool, typer.Option(help="Write run.mcap (Foxglove); --no-log is faster.")
    ] = True,
    images: Annotated[bool, typer.Option(help="Put front-camera frames into the log.")] = True,
) -> None:
    """Take blocks off a pile in MuJoCo and report which others moved (exit code 1 if any did)."""
    from ..scene import check_block_names, load_scene

    try:
        spec = load_scene(scene)
        blocks = _sequence_arg(block, sequence)
        check_block_names(spec, "--sequence" if sequence else "--block", blocks)
        _check_mode(mode)
        from ..sim.params import DEFAULT
        from ..sim.runner import simulate as run_sim
        from ..sim.runner import with_thresholds

        params = with_thresholds(DEFAULT, moved_cm, moved_deg)
        result = run_sim(
            spec, blocks, mode, out_dir=out, params=params, keep_going=keep_going,  # type: ignore[arg-type]
            pull_friction=pull_friction, log=log, images=images, seed=seed,
            command="disasm simulate " + " ".join(sys.argv[2:]),
            progress=lambda text: typer.echo(text, err=True),
        )  # fmt: skip
    except DisasmError as exc:
        raise _fail(exc) from None
    except KeyboardInterrupt:
        typer.echo("interrupted; the log was closed", err=True)
        raise typer.Exit(EXIT_INTERRUPTED) from None
    if as_json:
        typer.echo(json.dumps(result.to_json()))
    else:
        _print_run(result)
    if result.collapsed:
        raise typer.Exit(EXIT_NO)


def _sequence_arg(block: str | None, sequence: str | None) -> list[str]:
    if (block is None) == (sequence is None):
        raise InputError(
            [
                Problem(
                    "--block/--sequence", "", "give exactly one: --block B or --sequence B1,B2,..."
                )
            ]
        )
    blocks = [block] if block is not None else [b.strip() for b in sequence.split(",") if b.strip()]  # type: ignore[union-attr]
    doubles = sorted({b for b in blocks if blocks.count(b) > 1})
    if doubles:
        raise InputError(
            [
                Problem(
                    "--sequence",
                    "",
                    f"{', '.join(doubles)} appears twice; a block can be taken off once",
                )
            ]
        )
    if not blocks:
        raise InputError([Problem("--sequence", "", "no blocks given")])
    return blocks


def _print_run(result: object) -> None:
    from ..sim.runner import RunOutcome

    assert isinstance(result, RunOutcome)
    typer.echo(f"{result.scene}: {result.mode} removal of {', '.join(result.sequence)}")
    for s in result.steps:
        worst = max(s.displacement_m.values(), default=0.0)
        typer.echo(
            f"  {s.block}: moved {', '.join(s.moved) or 'nothing'} "
            f"(largest displacement {worst * 100:.1f} cm)"
        )
        if s.arm_contacts:
            typer.echo(f"    warning: the arm touched {', '.join(s.arm_contacts)}")
    if result.collapsed and len(result.steps) < len(result.sequence):
        typer.echo(f"stopped after {result.steps[-1].block}: blocks moved (--keep-going goes on)")
    typer.echo(
        f"{result.sim_seconds:.1f} s simulated in {result.wall_seconds:.1f} s; "
        f"folder {result.out_dir}"
    )
    if result.mcap:
        typer.echo(f"log: {result.mcap} (open in Foxglove, or: disasm log {result.mcap})")
    xml = result.out_dir / "scene.xml"
    typer.echo(f"scene: {xml} (at its start state: python -m mujoco.viewer --mjcf={xml})")


@app.command()
def perceive(
    scenes: Annotated[
        list[str], typer.Argument(help="A scene file or bundled scene; several with --sweep.")
    ],
    out: SceneOutOpt = None,
    as_json: JsonOpt = False,
    noise: Annotated[
        float,
        typer.Option(
            help="Gaussian pixel noise (sigma, 0-255) added to the render.",
            callback=_within(0.0, 255.0, "grey levels"),
        ),
    ] = 0.0,
    blur: Annotated[
        int,
        typer.Option(
            help="Gaussian blur kernel (pixels, 0-99) applied first.",
            callback=_within(0, 99, "pixels"),
        ),
    ] = 0,
    seed: Annotated[int, typer.Option(help="Seed of the noise.")] = 0,
    sweep: Annotated[
        bool, typer.Option("--sweep", help="Measure relation accuracy over noise, blur and c.")
    ] = False,
    resolution: ResolutionOpt = None,
) -> None:
    """Render the front camera, segment it, and compare what it sees with the scene."""
    from ..scene import load_scene

    try:
        specs = [load_scene(s) for s in scenes]
        if len(specs) > 1 and not sweep:
            raise InputError([Problem("SCENES", "", "several scenes only with --sweep")])
        from ..sim.runner import default_out_dir

        params = _camera(resolution, *specs)
        folder = out or default_out_dir(specs[0])
        if sweep:
            _sweep(specs, folder, params)
            return
        from ..perception.report import perception_report, write_perception

        doc = perception_report(specs[0], noise, blur, seed, params)
        write_perception(folder, doc)
    except DisasmError as exc:
        raise _fail(exc) from None
    summary = doc.summary
    if as_json:
        typer.echo(json.dumps(summary))
    else:
        _print_perception(specs[0], summary, folder)
    if not summary["relations_match"] or summary["missing"]:
        raise typer.Exit(EXIT_NO)


def _sweep(specs: list[Scene], folder: Path, params: SimParams) -> None:
    from ..perception import sweep as perception_sweep

    cells = perception_sweep.sweep(
        specs, progress=lambda text: typer.echo(text, err=True), params=params
    )
    perception_sweep.write(cells, folder, specs)
    typer.echo((folder / "sweep.md").read_text())
    typer.echo(f"wrote {folder}/sweep.png, sweep.md, sweep.json", err=True)


def _print_perception(spec: Scene, summary: dict, folder: Path) -> None:
    worst = min(summary["blocks"].items(), key=lambda kv: kv[1]["iou"], default=None)
    lowest = f", lowest IoU {worst[1]['iou']:.3f} ({worst[0]})" if worst else ""
    typer.echo(f"{spec.name}: {len(summary['blocks'])} of {len(spec.blocks)} blocks found{lowest}")
    if summary["missing"] or summary["extra"]:
        missing = ", ".join(summary["missing"]) or "-"
        typer.echo(f"  missing: {missing}; unmatched segments: {len(summary['extra'])}")
    verdict = "equal the scene's" if summary["relations_match"] else "DIFFER from the scene's"
    typer.echo(f"  perceived lies_on relations {verdict}")
    typer.echo(f"  wrote {folder}/render.png, labels.png, relations.json")


@app.command()
def evaluate(
    scenes: Annotated[
        list[str],
        typer.Argument(
            help="all-configs (C1, C2, C3), bundled scene names, scene files or globs.",
            show_default=False,
        ),
    ],
    mode: ModeOpt = "arm",
    analyzer: Annotated[
        str,
        typer.Option(
            help="Analyzer, or a comma list compared on the same simulated trials (the first "
            "one's predictions fill the matrices): qs, qs-literal, qs+, lp, lp-nominal."
        ),
    ] = "qs",
    pd_budget: Annotated[
        int,
        typer.Option(
            help="Analyzer calls the planner may make per target before giving up.", min=1
        ),
    ] = 10_000,
    planner: PlannerOpt = "pd",
    cluster: Annotated[
        str | None,
        typer.Option(
            help="Run on an existing Dask distributed cluster (its scheduler's address, e.g. "
            "tcp://host:8786) instead of local processes; needs disasm's cluster extra. Tasks "
            "and results travel as pickles: connect only to a scheduler you trust.",
            callback=_cluster_address,
        ),
    ] = None,
    geometry: Annotated[
        bool,
        typer.Option(
            "--geometry", help="Predict from the exact geometry, not from the camera's render."
        ),
    ] = False,
    out: Annotated[
        Path | None, typer.Option(help="Output folder (default runs/<time>_evaluate/).")
    ] = None,
    workers: WorkersOpt = None,
    seed: Annotated[
        int, typer.Option(help="Recorded with every run; the simulation is deterministic.")
    ] = 0,
    moved_cm: MovedCmOpt = None,
    moved_deg: MovedDegOpt = None,
    images: Annotated[
        bool, typer.Option(help="Put front-camera frames into each run's log (about 2x slower).")
    ] = False,
    as_json: Annotated[bool, typer.Option("--json", help="Print summary.json on stdout.")] = False,
) -> None:
    """The paper's experiment, on its configurations or any scenes: predictions (of one
    analyzer or several) against simulation for every block, PD's sequences executed,
    classification matrices and a report beside the paper's results."""
    import time

    from .. import experiment as ev

    try:
        _check_mode(mode)
        suite, specs = ev.resolve_suite(scenes)
        chosen = _analyzer_list(analyzer)
        from ..planning import get_planner

        get_planner(planner)
        from ..sim.params import DEFAULT
        from ..sim.runner import prepare_out_dir, with_thresholds

        params = with_thresholds(DEFAULT, moved_cm, moved_deg)
        folder = out or Path("runs") / f"{time.strftime('%Y%m%d-%H%M%S')}_evaluate"
        stale = prepare_out_dir(folder, EVALUATION_FILES)
        if stale:
            typer.echo(f"removed what an earlier evaluation left in {folder}: "
                       f"{', '.join(stale)}", err=True)  # fmt: skip
        request = ev.Request(
            suite, tuple(specs), mode, chosen, geometry, folder, workers or ev.default_workers(),
            seed, params, images, pd_budget, planner, cluster,
        )  # fmt: skip
        start = time.perf_counter()
        evaluation, runs = _run_evaluation(request)
        from ..experiment.report import write_report

        write_report(
            evaluation, folder, time.perf_counter() - start, runs,
            "disasm evaluate " + " ".join(sys.argv[2:]), request.workers, params.manifest(),
        )  # fmt: skip
    except DisasmError as exc:
        raise _fail(exc) from None
    except KeyboardInterrupt:
        typer.echo("interrupted: no report written (finished runs keep their folders)", err=True)
        raise typer.Exit(EXIT_INTERRUPTED) from None
    if as_json:
        typer.echo(json.dumps(evaluation.summary()))
    else:
        _print_evaluation(evaluation, folder)
    not_run = _trials_not_run(evaluation)
    for line in not_run:
        typer.echo(line, err=True)
    if not_run:
        typer.echo(f"{len(not_run)} trials could not be run (summary.json lists them with the "
                   "reason; the counts leave them out)", err=True)  # fmt: skip
        raise typer.Exit(EXIT_TRIALS_FAILED)


def _trials_not_run(evaluation: Any) -> list[str]:
    """One line per trial or PD sequence that could not be run: which, and why."""
    lines = [f"{name}/{t.block}: not run: {t.error}" for name, c in evaluation.configs.items()
             for t in c.trials if t.error]  # fmt: skip
    lines += [f"{r.config}/{r.target} (PD {' -> '.join(r.sequence or ())}): not run: {r.error}"
              for r in evaluation.pd_of(evaluation.analyzer) if r.error]  # fmt: skip
    return lines


def _analyzer_list(text: str) -> tuple[Any, ...]:
    """'qs,lp' -> the analyzers, each known and named once."""
    from ..reasoning import get_analyzer

    names = [n.strip() for n in text.split(",")]
    for n in names:
        if names.count(n) > 1 or not n:
            raise InputError([Problem("--analyzer", "", f"'{text}': name each analyzer once")])
    return tuple(get_analyzer(n) for n in names)


def _run_evaluation(request: Any) -> tuple[Any, int]:
    from .. import experiment as ev

    typer.echo(
        f"predicting from {'the geometry' if request.geometry else 'the front camera'}...",
        err=True,
    )
    state: dict[str, Any] = {"runs": 0}
    with contextlib.ExitStack() as stack, contextlib.ExitStack() as planning_stack:
        n = len(request.scenes)
        names = ", ".join(a.name for a in request.analyzers)
        planning = planning_stack.enter_context(typer.progressbar(
            length=n, label=f"planning {n} scenes ({names})", file=sys.stderr, show_pos=True,
        ))  # fmt: skip

        def start(n: int) -> None:
            planning_stack.close()  # planning is over: its bar ends before the next one starts
            state["runs"] = n
            where = (
                f"cluster {request.cluster}" if request.cluster else f"{request.workers} workers"
            )
            state["bar"] = stack.enter_context(typer.progressbar(
                length=n, label=f"simulating {n} runs ({request.mode}, {where})",
                file=sys.stderr, show_pos=True, show_eta=True,
            ))  # fmt: skip

        evaluation = ev.evaluate(
            request, on_done=lambda _: state["bar"].update(1), on_jobs=start,
            on_planned=lambda _: planning.update(1),
        )  # fmt: skip
    return evaluation, state["runs"]


def _print_evaluation(evaluation: Any, folder: Path) -> None:
    typer.echo(f"{evaluation.suite}: {evaluation.analyzer} ({evaluation.prediction}) vs MuJoCo "
               f"({evaluation.mode})")  # fmt: skip
    typer.echo("config  trials  correct safe  dangerous  over-cautious  exact")
    for name, config in evaluation.configs.items():
        c = config.counts
        typer.echo(
            f"{name:<7} {c.trials:>6}  {c.correct_safe:>12}  {c.dangerous:>9}  "
            f"{c.over_cautious:>13}  {c.exact:>5}"
        )
    rows = evaluation.paper
    if rows:
        typer.echo(f"beside the paper: {sum(r.match for r in rows)} of {len(rows)} verdicts match")
    own = evaluation.pd_of(evaluation.analyzer)
    clean = sum(1 for r in own if r.sequence and not r.collapsed and not r.error)
    ran = sum(1 for r in own if r.sequence)
    if ran:
        typer.echo(f"PD sequences executed: {clean} of {ran} clean")
    if len(evaluation.analyzers) > 1:
        _print_comparison(evaluation.comparison())
    typer.echo(f"wrote {folder}/report.md, summary.json, matrix_*.png", err=True)


def _parse_blocks(text: str) -> tuple[int, int]:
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


@app.command()
def generate(
    out: Annotated[Path, typer.Option(help="Folder for the scene files (created if missing).")],
    n: Annotated[int, typer.Option("--n", help="How many piles.", min=1)] = 10,
    seed: Annotated[int, typer.Option(help="Pile k of a seed is always the same pile.")] = 0,
    blocks: Annotated[str, typer.Option(help="Blocks per pile, N..M.")] = "8..30",
    style: Annotated[
        str,
        typer.Option(
            help="packed (walls, towers), shifted (overhangs, bridges, counterweights), "
            "irregular, or mixed (the three in turn)."
        ),
    ] = "mixed",
    workers: WorkersOpt = None,
    max_attempts: Annotated[
        int, typer.Option(help="Draws per pile before giving up.", min=1)
    ] = 200,
) -> None:
    """Random piles that stay at rest in simulation (others are redrawn), as scene files."""
    from ..experiment import default_workers
    from ..experiment import generate as gen

    try:
        if style not in (*gen.STYLES, "mixed"):
            raise InputError([Problem("--style", "", f"unknown style '{style}'; use "
                                      f"{', '.join(gen.STYLES)} or mixed")])  # fmt: skip
        draw = gen.Draw(_parse_blocks(blocks), style)
        if out.exists() and not out.is_dir():
            raise InputError([Problem(str(out), "", "exists and is not a folder")])
        out.mkdir(parents=True, exist_ok=True)
        piles = _generate_piles(seed, n, draw, max_attempts, workers or default_workers())
    except DisasmError as exc:
        raise _fail(exc) from None
    except gen.NoPileAtRest as exc:
        typer.echo(f"disasm generate: {exc}; try other --blocks or --style", err=True)
        raise typer.Exit(1) from None
    except OSError as exc:
        typer.echo(f"{out}: cannot write: {exc.strerror or exc}", err=True)
        raise typer.Exit(2) from None
    _write_piles(out, piles, seed, draw)


def _generate_piles(seed: int, n: int, draw: Any, max_attempts: int, workers: int) -> list[Any]:
    from concurrent.futures import ProcessPoolExecutor

    from ..experiment import generate as gen

    label = f"drawing {n} piles at rest ({workers} workers)"
    with typer.progressbar(length=n, label=label, file=sys.stderr, show_pos=True) as bar:
        if workers <= 1:
            piles = []
            for k in range(n):
                piles.append(gen.pile_at_rest(seed, k, draw, max_attempts))
                bar.update(1)
            return piles
        import multiprocessing

        ctx = multiprocessing.get_context("spawn")
        with ProcessPoolExecutor(max_workers=workers, mp_context=ctx) as pool:
            futures = [pool.submit(gen.pile_at_rest, seed, k, draw, max_attempts) for k in range(n)]
            piles = []
            for f in futures:  # in order: the files come out the same whatever the workers
                piles.append(f.result())
                bar.update(1)
            return piles


def _write_piles(out: Path, piles: list[Any], seed: int, draw: Any) -> None:
    from collections import Counter

    from ..experiment import generate as gen

    index = []
    for g in piles:
        path = out / f"{g.scene.name}.yaml"
        tmp = path.with_suffix(".yaml.tmp")
        tmp.write_text(gen.scene_yaml(g.scene))
        tmp.replace(path)
        index.append({"file": path.name, "name": g.scene.name, "style": g.style,
                      "blocks": len(g.scene.blocks), "attempts": g.attempts,
                      "features": gen.features(g.scene)})  # fmt: skip
    meta = {"schema_version": SCHEMA_VERSION, "seed": seed, "blocks": list(draw.blocks),
            "style": draw.style, "piles": index}  # fmt: skip
    (out / "index.json").write_text(json.dumps(meta, indent=2) + "\n")
    others = sorted({p.name for p in out.glob("*.yaml")} - {p["file"] for p in index})
    if others:
        typer.echo(f"note: {out} also holds {len(others)} other scene files ({others[0]}, ...); "
                   f"'{out}/*.yaml' would take them too", err=True)  # fmt: skip
    styles = Counter(p["style"] for p in index)
    having = {f: sum(p["features"][f] > 0 for p in index) for f in gen.FEATURES}
    typer.echo(
        f"wrote {len(index)} piles to {out}/ ({', '.join(f'{v} {k}' for k, v in styles.items())}; "
        f"{sum(p['blocks'] for p in index)} blocks; {sum(p['attempts'] for p in index)} draws)"
    )
    typer.echo("piles with: " + ", ".join(f"{f} {c}" for f, c in having.items()))


def _print_comparison(comparison: dict[str, dict[str, Any]]) -> None:
    typer.echo("analyzer     trials  exact  dangerous  over-cautious  us/call  PD clean/run")
    for name, c in comparison.items():
        pd = c["pd"]
        typer.echo(
            f"{name:<12} {c['trials']:>6}  {c['exact']:>5}  {c['dangerous']:>9}  "
            f"{c['over_cautious']:>13}  {c['us_per_call']:>7.0f}  {pd['clean']:>5}/{pd['executed']}"
        )


@app.command("log")
def log_command(
    path: Annotated[Path, typer.Argument(help="An .mcap file written by disasm simulate.")],
    as_json: JsonOpt = False,
) -> None:
    """Channels, message counts, events and the outcome of a run's MCAP log."""
    from ..sim.log_reader import read_log

    try:
        summary = read_log(path)
    except DisasmError as exc:
        raise _fail(exc) from None
    for line in summary.unreadable:
        typer.echo(f"{path}: cannot decode {line}", err=True)
    if as_json:
        typer.echo(json.dumps({
            "schema_version": SCHEMA_VERSION, "path": str(summary.path),
            "channels": [vars(c) for c in summary.channels], "start_s": summary.start_s,
            "end_s": summary.end_s, "outcome": summary.outcome,
            "unreadable": list(summary.unreadable),
        }))  # fmt: skip
        return
    typer.echo(f"{summary.path}: {summary.end_s - summary.start_s:.1f} s of simulation")
    for c in summary.channels:
        typer.echo(f"  {c.topic:<16} {c.schema:<26} {c.messages:>6} messages")
    for t, message in summary.events:
        typer.echo(f"  {t:8.2f} s  {message}")
    if summary.outcome is not None:
        o = summary.outcome
        if o.get("interrupted"):
            verdict = "interrupted before its end"
        elif o.get("error"):
            verdict = f"stopped: {o['error']}"
        else:
            verdict = "collapsed" if o.get("collapsed") else "nothing else moved"
        typer.echo(f"outcome: {verdict}; moved: {', '.join(o.get('moved', [])) or 'none'}")


@app.command()
def view(scene: SceneArg) -> None:
    """Open the scene in MuJoCo's viewer (needs a display; otherwise says what to open instead)."""
    import os

    from ..errors import EXIT_ENVIRONMENT
    from ..scene import load_scene

    try:
        spec = load_scene(scene)
    except DisasmError as exc:
        raise _fail(exc) from None
    try:
        from ..sim.runner import default_out_dir, start_world

        world, xml = start_world(spec)
    except DisasmError as exc:
        raise _fail(exc) from None

    folder = default_out_dir(spec)
    folder.mkdir(parents=True, exist_ok=True)
    xml_path = folder / "scene.xml"
    xml_path.write_text(xml)
    if not (os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY")):
        typer.echo(
            f"no display here, so no viewer. The scene is in {xml_path}: on a machine with a "
            f"screen run `python -m mujoco.viewer --mjcf={xml_path}`, or open a run's run.mcap "
            "in Foxglove "
            f"(disasm simulate {spec.name} --block B writes one).",
            err=True,
        )
        raise typer.Exit(EXIT_ENVIRONMENT)
    import mujoco.viewer

    # the run's start state (the arm stowed on its platform), as `disasm simulate` begins
    mujoco.viewer.launch(world.model, world.data)


def _terminate_like_interrupt() -> None:
    """SIGTERM (what `kill` and schedulers send) ends a command as Ctrl-C does: logs closed,
    outcome written as interrupted, exit 130."""
    import signal

    def interrupt(signum: int, frame: object) -> None:
        raise KeyboardInterrupt

    signal.signal(signal.SIGTERM, interrupt)


def main() -> None:
    """Console entry point: `disasm`. A usage error is one line, like every other error."""
    # typer raises click's exceptions, or those of its own copy of click (typer 0.29)
    usage_error = next(c for c in typer.BadParameter.__mro__ if c.__name__ == "ClickException")
    _terminate_like_interrupt()
    try:
        code = app(standalone_mode=False)
    except usage_error as exc:  # a bad or missing option or argument
        ctx = getattr(exc, "ctx", None)
        where = ctx.command_path if ctx is not None else "disasm"
        typer.echo(f"{where}: {exc.format_message()} (see {where} --help)", err=True)
        sys.exit(exc.exit_code)
    except (KeyboardInterrupt, typer.Abort):
        typer.echo("interrupted", err=True)
        sys.exit(EXIT_INTERRUPTED)
    sys.exit(code if isinstance(code, int) else 0)
