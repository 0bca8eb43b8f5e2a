"""What every ``hri`` command shares: exit codes, error reporting, progress, safe writes.

Domain exceptions become one clear line on stderr and an exit code, here and nowhere else;
no traceback reaches the user for an input error.

The exit codes are those of :func:`hri_formal.errors.exit_code`.
"""

from __future__ import annotations

import contextlib
import json
import os
import re
import tempfile
from collections.abc import Iterator
from pathlib import Path
from typing import Annotated, Any

import typer

from hri_formal.errors import (
    EXIT_FAILURE,
    EXIT_INPUT,
    EXIT_NEGATIVE,
    EXIT_OK,
    EXIT_UNKNOWN,
    HriFormalError,
    NoPlanError,
    ScenarioError,
    exit_code,
)

__all__ = [
    "EXIT_OK",
    "EXIT_NEGATIVE",
    "EXIT_INPUT",
    "EXIT_UNKNOWN",
    "EXIT_FAILURE",
    "reported_errors",
    "fail",
    "Progress",
    "write_text_atomic",
    "write_json_atomic",
    "dumps_json",
    "prepare_out_dir",
]


def fail(message: str, code: int = EXIT_INPUT) -> typer.Exit:
    """Print ``error: message`` on stderr and return the Exit to raise."""
    typer.echo(f"error: {message}", err=True)
    return typer.Exit(code)


@contextlib.contextmanager
def reported_errors() -> Iterator[None]:
    """Turn hri-formal exceptions into a message on stderr and the matching exit code."""
    try:
        yield
    except NoPlanError as exc:
        raise fail(f"no plan: {exc.reason}", exit_code(exc)) from None
    except HriFormalError as exc:
        raise fail(str(exc), exit_code(exc)) from None


class Progress:
    """Progress messages on stderr, silenced by ``--quiet``."""

    def __init__(self, quiet: bool):
        self.quiet = quiet

    def __call__(self, message: str) -> None:
        """Print ``message`` unless quiet."""
        if not self.quiet:
            typer.echo(message, err=True)


def prepare_out_dir(path: Path) -> Path:
    """Create the output folder (and parents); raise a clear error if it cannot be."""
    try:
        path.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise ScenarioError(
            f"cannot create the output folder: {exc.strerror or exc}", str(path)
        ) from None
    if not path.is_dir():
        raise ScenarioError("the output path exists and is not a folder", str(path))
    return path


def write_text_atomic(path: Path, text: str) -> None:
    """Write ``text`` to ``path`` through a temporary file, so a failure leaves the old file."""
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp")
    try:
        with os.fdopen(fd, "w", encoding="utf-8") as fh:
            fh.write(text)
        umask = os.umask(0)
        os.umask(umask)
        os.chmod(tmp, 0o666 & ~umask)
        os.replace(tmp, path)
    except BaseException:
        with contextlib.suppress(OSError):
            os.unlink(tmp)
        raise


_FLAT_LIST = re.compile(r"\[[^\[\]{}]*\]")


def dumps_json(data: Any) -> str:
    """Return indented JSON with innermost lists (cells, rows of numbers) on one line."""
    text = json.dumps(data, indent=2)
    def flatten(m: re.Match[str]) -> str:
        return re.sub(r"\s*\n\s*", " ", m.group()).replace("[ ", "[").replace(" ]", "]")

    return _FLAT_LIST.sub(flatten, text)


def write_json_atomic(path: Path, data: Any) -> None:
    """Write ``data`` as indented JSON, atomically."""
    write_text_atomic(path, dumps_json(data) + "\n")


# -- options shared by the commands ---------------------------------------------------------

ScenarioArg = Annotated[Path, typer.Argument(help="Scenario YAML file.", show_default=False)]
EngineOpt = Annotated[
    str,
    typer.Option(
        "--engine",
        help="Encoding: 'shortest' (fewest moves, reach/avoid/final-goal specifications), "
        "'ltl' (any LTL), or 'auto' (shortest when it fits).",
    ),
]
TimeoutOpt = Annotated[
    float, typer.Option("--timeout", min=0.1, help="Time limit of each NuSMV check, seconds.")
]
QuietOpt = Annotated[bool, typer.Option("--quiet", "-q", help="No progress messages.")]
