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
    path: Annotated[
        Path, typer.Argument(help="An .mcap file written by disasm simulate or unload.")
    ],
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
    if summary.episode:
        e = summary.outcome or {}
        for k, s in enumerate(e["steps"], 1):
            moved = ", ".join(s["moved"]) or "nothing"
            predicted = ", ".join(s["predicted"]) or "nothing"
            again = "; replanned" if s["replanned"] else ""
            if s.get("failed"):
                typer.echo(f"  {k:>2}. could not pull {s['block']}: {s['failed']}")
                continue
            typer.echo(f"  {k:>2}. pulled {s['block']}: predicted {predicted} to fall, "
                       f"moved {moved}{again}")  # fmt: skip
        typer.echo(f"episode: {summary.verdict}; left: {', '.join(e['remaining']) or 'nothing'}")
    elif summary.outcome is not None:
        moved = ", ".join(summary.outcome.get("moved", [])) or "none"
        typer.echo(f"outcome: {summary.verdict}; moved: {moved}")
