"""One error hierarchy; the CLI turns each into one line per problem and an exit code.

Exit codes: 0 success, 1 the experiment ran and said no (a collapse, no safe sequence),
2 bad input, 3 environment (no GL backend, ...), 4 an evaluation whose report is complete but
some of whose trials could not be run, 130 interrupted.
"""

from __future__ import annotations

import difflib
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass
from typing import TypeVar

T = TypeVar("T")

EXIT_OK = 0
EXIT_NO = 1
EXIT_BAD_INPUT = 2
EXIT_ENVIRONMENT = 3
EXIT_TRIALS_FAILED = 4  # an evaluation finished, but some of its trials could not be run
EXIT_INTERRUPTED = 130
MAX_PROBLEM_LINES = 20  # a file with a million mistakes prints 20 of them and the count


@dataclass(frozen=True)
class Problem:
    """One thing wrong with an input, located as precisely as the input allows."""

    where: str  # "scenes/x.yaml:12", or a parameter ("target"; the CLI shows its option)
    field: str  # "blocks[3].mass"; "" when the problem concerns the whole input
    message: str  # what is wrong, what is expected

    def __str__(self) -> str:
        head = f"{self.where} {self.field}".rstrip()
        return f"{head}: {self.message}"


class DisasmError(Exception):
    """Base of every error the CLI reports as plain lines instead of a traceback."""

    exit_code = EXIT_BAD_INPUT

    def lines(self) -> list[str]:
        return [str(self)]


class InputError(DisasmError):
    """Bad input: carries every problem found, so the user can fix them all at once."""

    exit_code = EXIT_BAD_INPUT

    def __init__(self, problems: Sequence[Problem]):
        self.problems = tuple(problems)
        super().__init__("\n".join(str(p) for p in self.problems))

    def lines(self) -> list[str]:
        shown = [str(p) for p in self.problems[:MAX_PROBLEM_LINES]]
        more = len(self.problems) - len(shown)
        return shown + ([f"… and {more:,} more problems"] if more else [])


class SceneError(InputError):
    """A scene file that cannot be loaded or that describes an impossible pile."""


class PlanningError(DisasmError):
    """A planner that cannot answer (budget exceeded, unknown analyzer, ...)."""


class SimulationError(DisasmError):
    """The simulated world does not behave as the scene promises (pile not at rest, ...)."""


class EnvironmentProblem(DisasmError):
    """This machine lacks something the command needs (no GL backend, ...)."""

    exit_code = EXIT_ENVIRONMENT


class Deprecated(UserWarning):
    """An old name still understood (`lp-robust-margin`): the CLI prints the warning's one
    line on stderr, `disasm: warning: ...`."""


def did_you_mean(word: str, choices: Iterable[str]) -> str:
    """' (did you mean 'x'?)' for the closest choice, or '' when nothing is close."""
    close = difflib.get_close_matches(word, list(choices), n=1, cutoff=0.5)  # 0.5: 'qz' -> 'qs'
    return f" (did you mean '{close[0]}'?)" if close else ""


def pick(registry: Mapping[str, T], name: str, kind: str, parameter: str) -> T:
    """registry[name], or the one-line error naming the parameter and the known names."""
    if name in registry:
        return registry[name]
    known = ", ".join(registry)
    message = f"unknown {kind} '{name}'{did_you_mean(name, registry)}; known: {known}"
    raise InputError([Problem(parameter, "", message)])


def unknown_block(parameter: str, name: str, valid: Sequence[str], scene: str) -> InputError:
    """The error for a block name (given as `parameter`) that the scene does not have."""
    listing = ", ".join(valid)
    return InputError(
        [
            Problem(
                parameter,
                "",
                f"unknown block '{name}'{did_you_mean(name, valid)}; "
                f"blocks of {scene} are {listing}",
            )
        ]
    )
