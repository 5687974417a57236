"""`disasm generate`: random piles that stay at rest in simulation, as scene files."""

from __future__ import annotations

import sys
from pathlib import Path
from typing import Annotated

import typer

from . import options as o
from .output import LateBar, command, say


@command()
def generate(
    out: Annotated[
        Path,
        typer.Option(help="Folder for the scene files (created if missing).", parser=o.out_path),
    ],
    n: Annotated[
        int,
        typer.Option(
            "--n", help="How many piles (at most 100,000).", callback=o.counted(1, 100_000, "piles")
        ),
    ] = 10,
    seed: Annotated[int, o.seed_option("Pile k of a seed is always the same pile")] = 0,
    blocks: o.BlocksOpt = "8..30",
    style: o.StyleOpt = "mixed",
    workers: o.WorkersOpt = None,
    max_attempts: o.MaxAttemptsOpt = 200,
) -> None:
    """Random piles that stay at rest in simulation (others are redrawn), as scene files."""
    from ..experiment import default_workers
    from ..experiment import generate as gen

    draw = o.draw_of(blocks, style)
    workers = workers or default_workers()
    made_by = "disasm generate " + " ".join(sys.argv[2:])
    with LateBar(n, f"drawing {n} piles at rest ({workers} workers)") as bar:
        written = gen.generate_piles(out, n, seed, draw, max_attempts, workers,
                                     on_start=bar.start, on_done=lambda _: bar.update(1),
                                     command=made_by)  # fmt: skip
    if written.others:
        say(f"note: {out} also holds {len(written.others)} other scene files "
            f"({written.others[0]}, ...); '{out}/*.yaml' would take them too")  # fmt: skip
    piles = written.piles
    styles = ", ".join(f"{v} {k}" for k, v in written.styles().items())
    typer.echo(f"wrote {len(piles)} piles to {out}/ ({styles}; "
               f"{sum(p['blocks'] for p in piles)} blocks; "
               f"{sum(p['attempts'] for p in piles)} draws)")  # fmt: skip
    typer.echo("piles with: " + ", ".join(f"{f} {c}" for f, c in written.having().items()))
