"""The `disasm` command line: each command parses its options, calls the library, prints.

Domain errors become one line per problem plus an exit code (output.command, errors.py). MuJoCo,
OpenCV and the renderer are imported inside the commands that need them, so `disasm plan`
starts fast.
"""

from __future__ import annotations

import sys
from collections.abc import Callable
from typing import Annotated, Any

import typer

from ..errors import EXIT_INTERRUPTED
from ..provenance import version_text
from .benchmark import benchmark
from .evaluate import evaluate
from .generate import generate
from .help import Command
from .log import log
from .perceive import perceive
from .plan import plan
from .simulate import simulate
from .unload import unload
from .view import view


def _typer() -> typer.Typer:
    return typer.Typer(
        help="Which blocks of a pile can a robot pull out without a collapse? "
        "QS and PD as published (Walega et al.), plus simulation.",
        no_args_is_help=True,
        pretty_exceptions_enable=False,
        rich_markup_mode=None,  # plain help: prose that wraps, as click writes it
    )


app = _typer()
# the command list's one line each (a docstring's first sentence is cut off there)
SUMMARIES: dict[Callable[..., None], str] = {
    plan: "What falls if each block is pulled; with --target, PD's shortest safe sequence.",
    simulate: "Take blocks off a pile in MuJoCo and report which others moved.",
    unload: "Take a pile apart from the camera: look, decide, pull, look again.",
    perceive: "Read the front camera (or any front picture) into blocks and relations.",
    evaluate: "The paper's experiment: every block's prediction against simulation.",
    benchmark: "Random piles at rest, every analyzer against simulation (--resume goes on).",
    generate: "Random piles that stay at rest in simulation, as scene files.",
    log: "Summarise a run's or an unload episode's MCAP log.",
    view: "Open a scene in MuJoCo's viewer.",
}
for _command, _summary in SUMMARIES.items():
    app.command(cls=Command, short_help=_summary)(_command)


def _print_version(value: bool) -> None:
    if value:
        typer.echo(version_text())
        raise typer.Exit()


def _main(
    version: Annotated[
        bool,
        typer.Option("--version", callback=_print_version, is_eager=True,
                     help="Print the versions of disasm, Python and its libraries, and exit."),
    ] = False,
) -> None:  # fmt: skip
    # the app's help is Typer(help=...) above; this callback only carries --version
    pass


app.callback()(_main)


def app_for(argv: list[str]) -> typer.Typer:
    """The app to run `disasm ARGV` with: when ARGV names a command, one holding that command
    alone (typer builds every registered command's parameters each time the app runs: with
    typer 0.28, 34 ms for all nine against 8 ms for `plan` alone); otherwise (no command,
    --help, --version, a mistyped name) the whole app. Tested: the same output."""
    chosen = next((c for c in SUMMARIES if argv and c.__name__ == argv[0]), None)
    if chosen is None:
        return app
    one = _typer()
    one.command(cls=Command, short_help=SUMMARIES[chosen])(chosen)
    one.callback()(_main)
    return one


def _terminate_like_interrupt() -> None:
    """SIGTERM (what `kill` and schedulers send) ends a command as Ctrl-C does: logs closed,
    outcome written as interrupted, exit 130; inside a solver too (`disasm.interrupts`)."""
    import signal

    from .. import interrupts

    signal.signal(signal.SIGTERM, interrupts.handler)
    signal.signal(signal.SIGINT, interrupts.handler)


def _warnings_as_lines() -> None:
    """A library warning (an old name, `errors.Deprecated`) is one line on stderr, not
    Python's two with a file and a line of source."""
    import warnings

    def show(message: Warning | str, category: type[Warning], *args: object, **kw: object
             ) -> None:  # fmt: skip
        typer.echo(f"disasm: warning: {message}", err=True)

    warnings.showwarning = show


def main() -> None:
    """Console entry point: `disasm`. A usage error is one line, like every other error."""
    # typer raises click's exceptions, or those of its own copy of click (typer 0.29)
    usage_error: Any = next(c for c in typer.BadParameter.__mro__ if c.__name__ == "ClickException")
    _terminate_like_interrupt()
    _warnings_as_lines()
    try:
        code = app_for(sys.argv[1:])(standalone_mode=False)
    except usage_error as exc:  # a bad or missing option or argument
        ctx = getattr(exc, "ctx", None)
        where = ctx.command_path if ctx is not None else "disasm"
        typer.echo(f"{where}: {exc.format_message()} (see {where} --help)", err=True)
        sys.exit(exc.exit_code)
    except (KeyboardInterrupt, typer.Abort):
        typer.echo("interrupted", err=True)
        sys.exit(EXIT_INTERRUPTED)
    sys.exit(code if isinstance(code, int) else 0)
