"""Source positions and the error hierarchy. Imports nothing of ours, so every layer may use it.

Exit codes of the command line hang off the classes: ``InputError`` is bad input (2),
``BudgetExceeded`` an exploration that ran out of states or time (3). ``NotEnabledError`` and
``LivelockError`` are semantic faults of a net at run time.
"""

from __future__ import annotations

from dataclasses import dataclass

EXIT_OK = 0
EXIT_VIOLATED = 1
EXIT_BAD_INPUT = 2
EXIT_BUDGET = 3


@dataclass(frozen=True)
class Span:
    """Where something stands in a source text; lines and columns count from 1."""

    file: str | None
    line: int
    column: int
    end_line: int | None = None
    end_column: int | None = None

    def __str__(self) -> str:
        return f"{self.file or '<string>'}:{self.line}:{self.column}"


class PetrigraspError(Exception):
    """Base of every error this project raises on purpose."""

    exit_code = EXIT_BAD_INPUT

    def __init__(
        self, message: str, span: Span | None = None, *, source: str | None = None, hint: str | None = None
    ) -> None:
        super().__init__(message)
        self.message = message
        self.span = span
        self.source = source
        self.hint = hint

    def format(self) -> str:
        """``file:line:col: message``, then the source line and a caret under the spot."""
        head = f"{self.span}: {self.message}" if self.span else self.message
        lines = [head]
        if self.span is not None and self.source is not None:
            src_lines = self.source.splitlines()
            if 1 <= self.span.line <= len(src_lines):
                text = src_lines[self.span.line - 1].expandtabs(1)
                lines.append(f"  {text}")
                width = 1
                if self.span.end_line == self.span.line and self.span.end_column:
                    width = max(1, self.span.end_column - self.span.column)
                lines.append("  " + " " * (self.span.column - 1) + "^" * width)
        if self.hint:
            lines.append(f"  hint: {self.hint}")
        return "\n".join(lines)

    def __str__(self) -> str:
        return self.format()


class InputError(PetrigraspError):
    """The user's input is wrong: a file, an option, a scenario. Exit code 2."""


class DSLSyntaxError(InputError):
    """The text does not follow the grammar."""


class DSLSemanticError(InputError):
    """The text parses but means nothing valid: unknown or duplicate names, bad weights, and so on."""


class InterchangeError(InputError):
    """A PNML, Tina or other interchange file cannot be read as a P/T net."""


class ModelError(PetrigraspError):
    """A net or marking is inconsistent (built by hand through the API, not from text)."""


class NotEnabledError(PetrigraspError):
    """``fire`` was asked to fire a transition that is not enabled."""

    exit_code = EXIT_VIOLATED


class LivelockError(PetrigraspError):
    """Inside one sample the net never stabilises: a firing cycle, or unbounded firing."""

    exit_code = EXIT_VIOLATED


class BudgetExceeded(PetrigraspError):
    """An exploration hit its state or time budget. Exit code 3."""

    exit_code = EXIT_BUDGET


def did_you_mean(name: str, candidates: list[str] | tuple[str, ...] | set[str]) -> str | None:
    """A hint naming the closest candidate, or None when nothing is close."""
    import difflib

    close = difflib.get_close_matches(name, sorted(candidates), n=1, cutoff=0.6)
    return f"did you mean '{close[0]}'?" if close else None
