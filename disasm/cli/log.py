"""`disasm log`: what a run's MCAP log holds."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Annotated

import typer

from . import options as o
from .output import command, echo_lines, say, table


@command()
def log(
    path: Annotated[Path, typer.Argument(help="An .mcap file written by disasm simulate.")],
    as_json: o.JsonOpt = False,
) -> None:
    """Channels, message counts, events and the outcome of a run's MCAP log."""
    from ..sim.log_reader import read_log

    summary = read_log(path)
    for line in summary.unreadable:
        say(f"{path}: cannot decode {line}")
    if as_json:
        typer.echo(json.dumps(summary.to_json()))
        return
    typer.echo(f"{summary.path}: {summary.end_s - summary.start_s:.1f} s of simulation")
    rows = [[c.topic, c.schema, c.messages, "messages"] for c in summary.channels]
    echo_lines(table(None, rows, "llrl", min_width=(16, 26, 6), sep=" ", indent="  "))
    for t, message in summary.events:
        typer.echo(f"  {t:8.2f} s  {message}")
    if summary.outcome is not None:
        moved = ", ".join(summary.outcome.get("moved", [])) or "none"
        typer.echo(f"outcome: {summary.verdict}; moved: {moved}")
