"""One exception root carrying a source location, and the exit codes of the CLI.

Errors are raised deep inside the toolchain with the file, line and column of
the offending text; they become a message and an exit code only at the CLI edge.
"""

from __future__ import annotations

import enum
from dataclasses import dataclass
from pathlib import Path


class ExitCode(enum.IntEnum):
    """Exit codes in bands, as the Fast Downward driver does."""

    SUCCESS = 0
    NOT_ACHIEVED = 1  # goal or mission not achieved, property violated, lint warnings with --strict
    BAD_INPUT = 2  # bad input or usage
    PLANNER_FAILURE = 3  # planner timeout, crash, unsupported problem, internal failure


@dataclass(frozen=True)
class Loc:
    """A position in a source file (1-based line and column)."""

    file: str
    line: int = 0
    col: int = 0

    def __str__(self) -> str:
        if self.line:
            return f"{self.file}:{self.line}:{self.col}"
        return self.file


class AfplanError(Exception):
    """Root of every error afplan reports to a user."""

    exit_code = ExitCode.PLANNER_FAILURE

    def __init__(self, message: str, loc: Loc | None = None):
        super().__init__(message)
        self.message = message
        self.loc = loc

    def __str__(self) -> str:
        return f"{self.loc}: {self.message}" if self.loc else self.message


class InputError(AfplanError):
    """Bad PDDL, declaration, plan, scenario or experiment file, or bad usage."""

    exit_code = ExitCode.BAD_INPUT


class PlannerFailure(AfplanError):
    """The planner timed out, crashed, ran out of memory or refused the task."""

    exit_code = ExitCode.PLANNER_FAILURE


class InternalError(AfplanError):
    """afplan itself went wrong (a plan its own validator refuses, say): a bug to report."""

    exit_code = ExitCode.PLANNER_FAILURE


def read_input_bytes(path: str | Path, kind: str, expected: str) -> bytes:
    """The bytes of an input file, or an InputError naming it (``kind``: "scenario " or "")."""
    try:
        return Path(path).read_bytes()
    except FileNotFoundError:
        raise InputError(f"no such {kind}file", Loc(str(path))) from None
    except IsADirectoryError:
        raise InputError(f"is a directory, expected {expected}", Loc(str(path))) from None
    except OSError as e:
        raise InputError(f"cannot read{' ' + kind.strip() if kind else ''}: {e.strerror}", Loc(str(path))) from None
