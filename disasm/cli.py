"""The `disasm` command line: parse, call one library function, print (a table or --json).

Domain errors are caught only here and become one line per problem plus an exit code
(errors.py). MuJoCo, OpenCV and the renderer are imported inside the commands that need them,
so `disasm plan` starts fast.
"""

from __future__ import annotations

import json
import sys
from pathlib import Path
from typing import Annotated

import typer

from .errors import EXIT_INTERRUPTED, EXIT_NO, DisasmError, InputError, Problem

app = typer.Typer(
    help="Which blocks of a pile can a robot pull out without a collapse? "
    "QS and PD as published (Walega et al.), plus simulation.",
    no_args_is_help=True,
    add_completion=False,
    pretty_exceptions_enable=False,
)

SCHEMA_VERSION = 1

SceneArg = Annotated[
    str,
    typer.Argument(help="A scene file (.yaml) or a bundled scene: c1, c2, c3.", show_default=False),
]


def _fail(exc: DisasmError) -> typer.Exit:
    for line in exc.lines():
        typer.echo(line, err=True)
    return typer.Exit(exc.exit_code)


@app.callback()
def _root() -> None:
    """disasm: plan safe disassembly of block piles."""


@app.command()
def plan(
    scene: SceneArg,
    target: Annotated[
        str | None,
        typer.Option(
            "--target", "-t", help="The block to pull out; without it, a table of every block."
        ),
    ] = None,
    analyzer: Annotated[
        str, typer.Option(help="Stability analyzer: qs (the paper) or qs-literal.")
    ] = "qs",
    as_json: Annotated[
        bool, typer.Option("--json", help="Print one JSON object on stdout.")
    ] = False,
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
) -> None:
    """What falls if each block is pulled; with --target, PD's shortest safe sequence."""
    from .planning import pile_dec, survey
    from .reasoning import get_analyzer
    from .relations import Pile, relations_of
    from .scene import check_block_names, load_scene

    try:
        spec = load_scene(scene)
        if target is not None:
            check_block_names(spec, "--target", [target])
        chosen = get_analyzer(analyzer)
        rel = relations_of(spec)
        pile = Pile.of(rel)
        if png is not None:
            _check_writable(png, "--png")
        if target is None:
            table = survey(pile, chosen)
            _print_survey(spec.name, chosen.name, table, as_json)
            falls = ()
        else:
            result = pile_dec(target, pile, chosen, all_solutions=all_solutions)
            if explain:
                _explain(target, pile, analyzer)
            _print_plan(spec.name, chosen.name, result, as_json, all_solutions)
            falls = result.falls
        if png is not None:
            from .figures import draw_pile

            draw_pile(spec, png, target=target, falls=falls)
            typer.echo(f"wrote {png}", err=True)
    except DisasmError as exc:
        raise _fail(exc) from None
    if target is not None and result.sequence is None:
        raise typer.Exit(EXIT_NO)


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
    from .reasoning import ANALYZERS
    from .reasoning.qs import qual_stab

    reading = getattr(ANALYZERS[analyzer], "reading", None)
    if reading is None:
        typer.echo(f"(--explain traces QS only; analyzer {analyzer} has no trace)", err=True)
        return
    trace: list[str] = []
    qual_stab(target, pile, reading, trace=trace)  # type: ignore[arg-type]
    typer.echo(f"QS for {target} (paper line numbers):", err=True)
    for line in trace:
        typer.echo("  " + line, err=True)


def _print_survey(
    scene: str, analyzer: str, table: dict[str, tuple[str, ...]], as_json: bool
) -> None:
    if as_json:
        blocks = {b: {"safe": not f, "falls": list(f)} for b, f in table.items()}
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
        typer.echo(
            f"{b:<{max(width, 5)}}  {'yes' if not f else 'no ':<4}  {', '.join(f) if f else '-'}"
        )
    safe = sum(1 for f in table.values() if not f)
    typer.echo(f"{safe} of {len(table)} blocks can be pulled out at once.")


def _print_plan(
    scene: str, analyzer: str, result: object, as_json: bool, all_solutions: bool
) -> None:
    from .planning import Plan

    assert isinstance(result, Plan)
    if as_json:
        doc = {
            "schema_version": SCHEMA_VERSION,
            "scene": scene,
            "analyzer": analyzer,
            "planner": "pd",
            "target": result.target,
            "safe": result.safe,
            "falls": list(result.falls),
            "sequence": list(result.sequence) if result.sequence is not None else None,
            "failed": [list(s) for s in result.failed],
            "analyzer_calls": result.analyzer_calls,
        }
        if all_solutions:
            doc["solutions"] = [list(s) for s in result.solutions]
        typer.echo(json.dumps(doc))
        return
    typer.echo(f"{scene}: pull out {result.target} ({analyzer}, planner pd)")
    if result.safe:
        typer.echo(f"{result.target} can be pulled out at once: nothing falls.")
    else:
        typer.echo(f"pulled now, it would drop: {', '.join(result.falls)}")
        if result.sequence is None:
            typer.echo(
                "no safe sequence: every order of taking off those blocks collapses something."
            )
        else:
            typer.echo(f"sequence: {' -> '.join(result.sequence)}")
        if all_solutions and len(result.solutions) > 1:
            typer.echo("all shortest sequences:")
            for s in result.solutions:
                typer.echo(f"  {' -> '.join(s)}")
    typer.echo(f"failed sequences: {len(result.failed)}; {analyzer} calls: {result.analyzer_calls}")


def main() -> None:
    """Console entry point: `disasm`."""
    try:
        app()
    except KeyboardInterrupt:
        typer.echo("interrupted", err=True)
        sys.exit(EXIT_INTERRUPTED)
