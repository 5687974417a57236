"""How the commands speak: one decorator for errors and interrupts, tables, progress bars.

Library errors name parameters ("analyzer", "out_dir"); here each becomes the option a user
typed ("--analyzer", "--out").
"""

from __future__ import annotations

import contextlib
import functools
import sys
from collections.abc import Callable, Iterator, Sequence
from typing import Any, TypeVar

import typer

from ..errors import EXIT_INTERRUPTED, DisasmError, InputError, Problem

F = TypeVar("F", bound=Callable[..., Any])

# a library parameter -> the option that sets it, where the two are not spelt alike
OPTION_OF = {"out_dir": "--out", "from_render": "--from-render", "mass_range": "--mass-range"}
PARAMETERS = ("analyzer", "planner", "target", "mode", "resolution", "cluster", "nudge", "origin",
              "masses", "blocks")  # fmt: skip


def option_of(where: str) -> str:
    if where in OPTION_OF:
        return OPTION_OF[where]
    return f"--{where}" if where in PARAMETERS else where


def say(text: str) -> None:
    """A line of news, on stderr (stdout carries the result)."""
    typer.echo(text, err=True)


def lines_of(exc: DisasmError) -> list[str]:
    if isinstance(exc, InputError):
        named = [Problem(option_of(p.where), p.field, p.message) for p in exc.problems]
        return InputError(named).lines()
    return exc.lines()


def command(interrupted: str = "interrupted") -> Callable[[F], F]:
    """A command's body, with every `DisasmError` as its lines and exit code, and Ctrl-C (or
    SIGTERM) as `interrupted` and exit 130."""

    def wrap(fn: F) -> F:
        @functools.wraps(fn)
        def run(*args: Any, **kwargs: Any) -> Any:
            try:
                return fn(*args, **kwargs)
            except DisasmError as exc:
                for line in lines_of(exc):
                    say(line)
                raise typer.Exit(exc.exit_code) from None
            except KeyboardInterrupt:
                say(interrupted)
                raise typer.Exit(EXIT_INTERRUPTED) from None

        return run  # type: ignore[return-value]

    return wrap


def table(
    header: Sequence[str] | None, rows: Sequence[Sequence[Any]], align: str, *,
    min_width: Sequence[int] = (), sep: str = "  ", indent: str = "",
) -> list[str]:  # fmt: skip
    """Columns padded to their widest cell (at least `min_width`), `align` "l" or "r" per
    column; the last column is never padded, so no line ends in spaces."""
    cells = [[str(c) for c in r] for r in ([header] if header else []) + list(rows)]
    n = len(align)
    widths = [max([len(r[i]) for r in cells] + [min_width[i] if i < len(min_width) else 0])
              for i in range(n)]  # fmt: skip
    out = []
    for r in cells:
        padded = [c.rjust(w) if a == "r" else c.ljust(w)
                  for c, w, a in zip(r[:-1], widths, align, strict=False)]  # fmt: skip
        last = r[-1].rjust(widths[-1]) if align[-1] == "r" else r[-1]
        out.append(indent + sep.join([*padded, last]))
    return out


def echo_lines(lines: Sequence[str]) -> None:
    for line in lines:
        typer.echo(line)


@contextlib.contextmanager
def progress(length: int, label: str, eta: bool = False) -> Iterator[Any]:
    """A progress bar on stderr."""
    with typer.progressbar(length=length, label=label, file=sys.stderr, show_pos=True,
                           show_eta=eta) as bar:  # fmt: skip
        yield bar


class LateBar:
    """A progress bar that appears only when the work starts (`start`, or the first `update`):
    a command refused by its checks prints its one line and no bar."""

    def __init__(self, length: int, label: str):
        self._stack = contextlib.ExitStack()
        self._bar: Any = None
        self.length, self.label = length, label

    def start(self, *_: Any) -> None:
        if self._bar is None:
            self._bar = self._stack.enter_context(progress(self.length, self.label))

    def update(self, n: int = 1) -> None:
        self.start()
        self._bar.update(n)

    def __enter__(self) -> LateBar:
        return self

    def __exit__(self, *exc: object) -> None:
        self._stack.close()
