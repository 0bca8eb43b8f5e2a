"""What every ``hri`` command shares: exit codes, error reporting, progress, safe writes.

Domain exceptions become one clear line on stderr and an exit code, here and nowhere else;
no traceback reaches the user for an input error.

The exit codes are those of :func:`hri_formal.errors.exit_code`.
"""

from __future__ import annotations

import contextlib
import math
import re
import signal
import threading
from collections.abc import Callable, Iterator
from enum import Enum
from pathlib import Path
from types import FrameType
from typing import Annotated, Any

import typer
from typer.core import TyperCommand

from hri_formal.core.files import (
    check_output_dir,
    dumps_json,
    make_output_dir,
    write_json_atomic,
    write_text_atomic,
)
from hri_formal.core.messages import clip, excerpt
from hri_formal.errors import (
    EXIT_FAILURE,
    EXIT_INPUT,
    EXIT_NEGATIVE,
    EXIT_OK,
    EXIT_OUTPUT,
    EXIT_UNKNOWN,
    CommandTimeout,
    HriFormalError,
    NoPlanError,
    exit_code,
)
from hri_formal.planning.engines import ENGINES

__all__ = [
    "EXIT_OK",
    "EXIT_NEGATIVE",
    "EXIT_INPUT",
    "EXIT_UNKNOWN",
    "EXIT_FAILURE",
    "EXIT_OUTPUT",
    "reported_errors",
    "fail",
    "Progress",
    "write_text_atomic",
    "write_json_atomic",
    "dumps_json",
    "prepare_out_dir",
    "check_out_dir",
    "CommandTimeout",
    "time_limit",
    "finite_float",
    "whole_number",
    "HriCommand",
    "Engine",
    "Format",
    "OUT_HELP",
    "ScenarioArg",
    "OutOpt",
    "EngineOpt",
    "TimeoutOpt",
    "CommandTimeoutOpt",
    "COMMAND_TIMEOUT",
    "QuietOpt",
    "FiguresOpt",
    "FormatOpt",
]


def fail(message: str, code: int = EXIT_INPUT) -> typer.Exit:
    """Print ``error: message`` (at most about 1 kB) on stderr and return the Exit to raise."""
    typer.echo(f"error: {clip(message)}", err=True)
    return typer.Exit(code)


@contextlib.contextmanager
def time_limit(seconds: float | None, what: str) -> Iterator[None]:
    """Stop the work inside the block after ``seconds`` with :class:`CommandTimeout`.

    The limit covers everything in the block (reading the scenario, building models and
    labels, the NuSMV checks). It uses ``SIGALRM``, so it applies in the main thread only;
    elsewhere (or with ``seconds=None``) the block runs without it.
    """
    if (
        seconds is None
        or not hasattr(signal, "setitimer")
        or threading.current_thread() is not threading.main_thread()
    ):
        yield
        return

    def on_alarm(signum: int, frame: FrameType | None) -> None:
        raise CommandTimeout(f"{what} did not finish within {seconds:g} s (--timeout)")

    previous = signal.signal(signal.SIGALRM, on_alarm)
    # Re-armed every half second: an alarm caught by accident is raised again.
    signal.setitimer(signal.ITIMER_REAL, seconds, 0.5)
    try:
        yield
    finally:
        signal.setitimer(signal.ITIMER_REAL, 0)
        signal.signal(signal.SIGALRM, previous)


@contextlib.contextmanager
def reported_errors() -> Iterator[None]:
    """Turn hri-formal exceptions into a message on stderr and the matching exit code."""
    try:
        yield
    except NoPlanError as exc:
        raise fail(f"no plan: {exc.reason}", exit_code(exc)) from None
    except (HriFormalError, CommandTimeout) as exc:
        raise fail(str(exc), exit_code(exc)) from None
    except KeyboardInterrupt as exc:  # Ctrl-C: the NuSMV worker is already stopped
        raise fail("interrupted (Ctrl-C)", exit_code(exc)) from None
    except OSError as exc:
        if exit_code(exc) != EXIT_OUTPUT:  # not a full disk: a bug, shown as such
            raise
        where = f"{exc.filename}: " if exc.filename else ""  # a write outside our writers
        raise fail(f"{where}no space left on the device", EXIT_OUTPUT) from None


class Progress:
    """Progress on stderr: messages and rich progress bars, both silenced by ``--quiet``.

    Parameters
    ----------
    quiet : bool
        Print nothing.
    """

    def __init__(self, quiet: bool):
        self.quiet = quiet

    def __call__(self, message: str) -> None:
        """Print ``message`` unless quiet."""
        if not self.quiet:
            typer.echo(message, err=True)

    @contextlib.contextmanager
    def bar(self, description: str, total: float) -> Iterator[Callable[..., None]]:
        """Show a progress bar with the elapsed time and an estimate of the time left.

        Yields a function ``update(completed, total=None, description=None)``; it does
        nothing when quiet.
        """
        if self.quiet:
            yield lambda *args, **kwargs: None
            return
        with rich_progress() as bars:
            task = bars.add_task(description, total=total)

            def update(
                completed: float, total: float | None = None, description: str | None = None
            ) -> None:
                bars.update(task, completed=completed, total=total, description=description)

            yield update


def rich_progress(transient: bool = False) -> Any:
    """Return a rich progress display on stderr: description, bar, n of m, elapsed, time left.

    The one layout of progress bars, for the commands and the benchmark scripts.
    """
    from rich.console import Console
    from rich.progress import (
        BarColumn,
        MofNCompleteColumn,
        TextColumn,
        TimeElapsedColumn,
        TimeRemainingColumn,
    )
    from rich.progress import Progress as RichProgress

    columns = (
        TextColumn("{task.description}"),
        BarColumn(),
        MofNCompleteColumn(),
        TimeElapsedColumn(),
        TextColumn("eta"),
        TimeRemainingColumn(),
    )
    return RichProgress(*columns, console=Console(stderr=True), transient=transient)


def prepare_out_dir(path: Path) -> Path:
    """Create the output folder (and parents); raise a clear error if it cannot be.

    Commands call :func:`check_out_dir` before their work and this just before writing,
    so a failed command creates no folder.
    """
    return make_output_dir(path)


def check_out_dir(path: Path) -> Path:
    """Check that the output folder can be created, creating nothing (before the work)."""
    return check_output_dir(path)


def finite_float(
    minimum: float | None = None, strictly_above: bool = False
) -> Callable[[Any], float]:
    """Return an option parser that accepts finite numbers of at least ``minimum`` only.

    NaN and infinities are refused (``--timeout inf``, ``--comm-range nan``); the message
    repeats the value given. Use as ``typer.Option(..., parser=finite_float(0.1))``.
    """

    def parse(value: Any) -> float:
        try:
            number = float(value)
        except (TypeError, ValueError):
            raise ValueError(f"{excerpt(value, 40)} is not a number") from None
        if not math.isfinite(number):
            raise ValueError(f"{excerpt(value, 40)} is not a finite number")
        if minimum is not None and (number <= minimum if strictly_above else number < minimum):
            bound = "above" if strictly_above else "at least"
            shown = excerpt(value, 40)
            raise ValueError(f"{shown} is out of range: it must be {bound} {minimum:g}")
        return number

    return parse


def whole_number(minimum: int | None = None) -> Callable[[Any], int]:
    """Return an option parser of integers of at least ``minimum`` that repeats bad values.

    Use as ``typer.Option(..., parser=whole_number(1))``.
    """

    def parse(value: Any) -> int:
        if isinstance(value, int) and not isinstance(value, bool):
            number = value
        else:
            try:
                number = int(str(value).strip())
            except ValueError:
                raise ValueError(f"{excerpt(value, 40)} is not a whole number") from None
        if minimum is not None and number < minimum:
            raise ValueError(f"{excerpt(value, 40)} is out of range: it must be at least {minimum}")
        return number

    return parse


# -- help text ---------------------------------------------------------------------------------


class HriCommand(TyperCommand):
    """A command whose help names its arguments plainly.

    Typer writes a required argument as ``{SCENARIO}`` in the usage line and adds its type
    (``SCENARIO <path>``) in the list of arguments; both read like placeholders, so they are
    written ``SCENARIO`` here. Option choices are listed as ``--format [png|svg|pdf]``.
    """

    def collect_usage_pieces(self, ctx: Any) -> list[str]:
        """Return the usage line's pieces with plain argument names."""
        pieces = super().collect_usage_pieces(ctx)
        return [p[1:-1] if p.startswith("{") and p.endswith("}") else p for p in pieces]

    def format_options(self, ctx: Any, formatter: Any) -> None:
        """Write the Arguments and Options sections, arguments without their type."""
        args, opts = [], []
        for param in self.get_params(ctx):
            record = param.get_help_record(ctx)
            if record is None:
                continue
            if param.param_type_name == "argument":
                args.append((re.sub(r" <[^<>]*>$", "", record[0]), record[1]))
            else:
                opts.append((re.sub(r"<([^<>]*\|[^<>]*)>", r"[\1]", record[0]), record[1]))
        for title, rows in (("Arguments", args), ("Options", opts)):
            if rows:
                with formatter.section(title):
                    formatter.write_dl(rows)


# -- options shared by the commands ---------------------------------------------------------

#: The planning engines as a choice (follows :data:`hri_formal.planning.engines.ENGINES`).
Engine = Enum("Engine", {name: name for name in ENGINES}, type=str)  # type: ignore[misc]


def _engine(value: Any) -> Any:
    """Parse ``--engine``: one of :data:`ENGINES`, the bad value repeated in short."""
    if isinstance(value, Engine):
        return value
    if str(value) not in ENGINES:
        raise ValueError(f"{excerpt(value, 40)} is not one of {', '.join(ENGINES)}")
    return Engine(str(value))


class Format(str, Enum):
    """File formats of the figures."""

    png = "png"
    svg = "svg"
    pdf = "pdf"


OUT_HELP = "Output folder (created if missing; files already in it are replaced)."

ScenarioArg = Annotated[
    Path, typer.Argument(help="Scenario YAML file.", metavar="SCENARIO", show_default=False)
]
OutOpt = Annotated[
    Path, typer.Option("--out", "-o", help=OUT_HELP, metavar="DIR", show_default=False)
]
EngineOpt = Annotated[
    Engine,
    typer.Option(
        "--engine",
        parser=_engine,
        metavar=f"[{'|'.join(ENGINES)}]",
        help="Encoding: 'shortest' (fewest moves, reach/avoid/final-goal specifications), "
        "'optimal' (any LTL, cheapest lasso: prefix + weight * loop moves), 'ltl' (any LTL, "
        "NuSMV's LTLSPEC counterexample), or 'auto' (shortest when it fits and the loop "
        "weight is at least 1, else optimal).",
    ),
]
WeightOpt = Annotated[
    float,
    typer.Option(
        "--loop-weight",
        parser=finite_float(0.0, strictly_above=True),
        metavar="W",
        help="Weight of a loop move against a prefix move in a plan's cost (positive).",
    ),
]
TimeoutOpt = Annotated[
    float,
    typer.Option(
        "--timeout",
        parser=finite_float(0.1),
        metavar="SECONDS",
        help="Time limit of each NuSMV check, seconds.",
    ),
]
COMMAND_TIMEOUT = 300.0
"""Default ``--timeout`` of ``plan`` and ``verify`` (seconds): the checker's
``DEFAULT_TIMEOUT``, kept here so that ``--help`` does not import the checker."""

CommandTimeoutOpt = Annotated[
    float,
    typer.Option(
        "--timeout",
        parser=finite_float(0.1),
        metavar="SECONDS",
        help="Time limit of the whole command, seconds: reading the scenario, building the "
        "models and labels, and every NuSMV check (exit 3 when reached, nothing written).",
    ),
]
QuietOpt = Annotated[bool, typer.Option("--quiet", "-q", help="No progress messages or bars.")]
FiguresOpt = Annotated[bool, typer.Option("--figures/--no-figures", help="Draw the figures.")]
FormatOpt = Annotated[Format, typer.Option("--format", help="File format of the figures.")]
