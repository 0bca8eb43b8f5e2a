"""Exceptions of hri-formal.

One root exception, :class:`HriFormalError`, with subclasses named by meaning. Each also
subclasses the matching builtin where one fits, so ``except ValueError`` keeps working.

The exit code of every ``hri`` command follows from the exception by :func:`exit_code`, the
one map from exceptions to exit codes (the command line calls it in one place):

====  ==========================================================================
code  meaning
====  ==========================================================================
0     success
1     the answer is negative: no plan exists, an obligation or the mission fails
2     bad input: a scenario or data file, a specification, an option
3     unknown: a check ran out of time
4     a tool failed: the model checker (crash, rejected model), a solver, a
      broken invariant of a plan or a simulation
5     an output could not be written (no space left on the device, no permission);
      the files that were there before are left as they were
130   interrupted (Ctrl-C); nothing is written
====  ==========================================================================
"""

from __future__ import annotations

import errno

__all__ = [
    "HriFormalError",
    "ScenarioError",
    "SpecSyntaxError",
    "SpecError",
    "NoPlanError",
    "ModelCheckerError",
    "CheckTimeout",
    "PlanVerificationError",
    "SimulationError",
    "OutputError",
    "CommandTimeout",
    "SessionLogError",
    "EXIT_OK",
    "EXIT_NEGATIVE",
    "EXIT_INPUT",
    "EXIT_UNKNOWN",
    "EXIT_FAILURE",
    "EXIT_OUTPUT",
    "EXIT_INTERRUPTED",
    "exit_code",
]

EXIT_OK = 0
EXIT_NEGATIVE = 1
EXIT_INPUT = 2
EXIT_UNKNOWN = 3
EXIT_FAILURE = 4
EXIT_OUTPUT = 5
EXIT_INTERRUPTED = 130


class HriFormalError(Exception):
    """Root of every error raised by hri-formal."""


class ScenarioError(HriFormalError, ValueError):
    """A scenario file or value is invalid.

    Parameters
    ----------
    message : str
        What is wrong.
    source : str, optional
        The file (or other origin) of the scenario.
    key : str, optional
        The key path of the faulty value, e.g. ``robots[0].start``.
    """

    def __init__(self, message: str, source: str | None = None, key: str | None = None):
        self.message = message
        self.source = source
        self.key = key
        super().__init__(str(self))

    def __str__(self) -> str:
        where = ""
        if self.source:
            where += f"{self.source}: "
        if self.key:
            where += f"{self.key}: "
        return f"{where}{self.message}"


class SpecError(HriFormalError, ValueError):
    """A specification is not well formed for its use (e.g. an unknown proposition)."""


class SpecSyntaxError(SpecError):
    """An LTL text cannot be parsed.

    Parameters
    ----------
    message : str
        What was expected and what was found.
    text : str
        The whole text being parsed.
    position : int
        Offset of the fault in ``text``.
    """

    def __init__(self, message: str, text: str, position: int):
        self.message = message
        self.text = text
        self.position = position
        before = text[:position]
        self.line = before.count("\n") + 1
        self.column = position - (before.rfind("\n") + 1) + 1
        super().__init__(str(self))

    def __str__(self) -> str:
        lines = self.text.split("\n")
        src = lines[self.line - 1] if self.line - 1 < len(lines) else ""
        col = self.column - 1
        if len(src) > 100:  # a window of the line around the fault, never the whole line
            start = max(0, col - 50)
            src = ("..." if start else "") + src[start : start + 100] + "..."
            col = col - start + (3 if start else 0)
        caret = " " * col + "^"
        return (
            f"LTL syntax error at line {self.line}, column {self.column}: {self.message}\n"
            f"  {src}\n  {caret}"
        )


class NoPlanError(HriFormalError):
    """No plan satisfies the specification on this transition system.

    Parameters
    ----------
    reason : str
        Why, as far as it could be found cheaply.
    """

    def __init__(self, reason: str):
        self.reason = reason
        super().__init__(reason)


class ModelCheckerError(HriFormalError, RuntimeError):
    """NuSMV failed: it crashed, rejected the model, or returned something unusable."""


class CheckTimeout(ModelCheckerError, TimeoutError):
    """A model-checking run exceeded its time limit."""


class PlanVerificationError(HriFormalError, AssertionError):
    """A plan returned by the model checker does not satisfy its specification (a bug)."""


class SimulationError(HriFormalError, RuntimeError):
    """A simulation broke one of its invariants (e.g. a robot entered an unplanned cell)."""


class OutputError(HriFormalError, OSError):
    """An output file could not be written (e.g. no space left); the old file is intact.

    Parameters
    ----------
    message : str
        What went wrong.
    path : str
        The output file.
    """

    def __init__(self, message: str, path: str):
        self.message = message
        self.path = path
        super().__init__(f"{path}: {message}")

    def __str__(self) -> str:
        return f"{self.path}: {self.message}"


class CommandTimeout(BaseException):
    """A command ran past its ``--timeout`` (raised by the command line's time limit).

    A ``BaseException`` like ``KeyboardInterrupt``: library code that handles its own
    errors (a robot's failed check, say) does not swallow it, and every clean-up on the
    way out runs (the NuSMV worker is stopped, temporary files are removed).
    """


class SessionLogError(HriFormalError, ValueError):
    """A session log (JSON Lines) cannot be read or a record in it is malformed.

    Parameters
    ----------
    message : str
        What is wrong.
    path : str or path-like, optional
        The file.
    line : int, optional
        The line number (from 1).
    key : str, optional
        The field of the record at fault, e.g. ``robots.r1.p_human``.
    """

    def __init__(
        self, message: str, path: object = None, line: int | None = None, key: str | None = None
    ):
        self.message = message
        self.path = None if path is None else str(path)
        self.line = line
        self.key = key
        super().__init__(str(self))

    def __str__(self) -> str:
        where = self.path or "session log"
        if self.line is not None:
            where += f", line {self.line}"
        return f"{where}: {self.message}"


def exit_code(exc: BaseException) -> int:
    """Return the exit code of a command that stopped on ``exc`` (table above).

    Parameters
    ----------
    exc : BaseException
        An hri-formal exception; any other exception is a failure (4).

    Returns
    -------
    int
    """
    if isinstance(exc, (ScenarioError, SpecError, SessionLogError)):
        return EXIT_INPUT
    if isinstance(exc, NoPlanError):
        return EXIT_NEGATIVE
    if isinstance(exc, (CheckTimeout, CommandTimeout)):
        return EXIT_UNKNOWN
    if isinstance(exc, OutputError) or (
        isinstance(exc, OSError) and exc.errno in (errno.ENOSPC, errno.EDQUOT)
    ):
        return EXIT_OUTPUT
    if isinstance(exc, KeyboardInterrupt):
        return EXIT_INTERRUPTED
    return EXIT_FAILURE
