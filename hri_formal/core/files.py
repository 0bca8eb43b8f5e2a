"""Reading user files and writing outputs safely.

Reading: :func:`read_text` reads a bounded number of bytes and decodes them as UTF-8 (or
ASCII), so a binary or mis-encoded file is a :class:`~hri_formal.errors.ScenarioError`
naming the file and the byte offset of the first bad byte, never a ``UnicodeDecodeError``.

Writing: every output of hri-formal (plans, models, JSON, CSV, figures, animations) goes
through :func:`write_atomic`. The data is written to a temporary file created exclusively
(``O_CREAT | O_EXCL | O_NOFOLLOW``, a random name) in the target folder, flushed to disk,
then renamed over the target. A failure at any point (a full disk, a folder in the way,
an exception of the caller) removes the temporary file and leaves the previous target as
it was; a symbolic link at the target is replaced, never followed. Failures raise
:class:`~hri_formal.errors.OutputError`.

JSON: :func:`dumps_json` is the one JSON writer; it refuses NaN and infinities (standard
JSON has no such tokens).
"""

from __future__ import annotations

import contextlib
import errno
import json
import math
import os
import re
import shutil
from collections.abc import Callable, Iterator
from pathlib import Path
from typing import IO, Any

from hri_formal.errors import OutputError, ScenarioError


def _token() -> str:
    """Return 16 random hex digits for a private file name.

    ``secrets`` is imported here, not at the top: it costs start-up time of every command,
    ``--help`` included.
    """
    import secrets

    return secrets.token_hex(8)

__all__ = [
    "MAX_INPUT_BYTES",
    "read_text",
    "write_atomic",
    "write_text_atomic",
    "write_json_atomic",
    "dumps_json",
    "staged_folder",
    "check_output_dir",
    "make_output_dir",
]

#: Largest input file read, in bytes (64 MiB).
MAX_INPUT_BYTES = 64 * 1024 * 1024


def read_text(
    path: str | Path, what: str = "file", encoding: str = "utf-8", max_bytes: int = MAX_INPUT_BYTES
) -> str:
    """Read a text file with a size limit and strict decoding.

    Parameters
    ----------
    path : str or Path
    what : str
        What the file is, for messages ("scenario", "map", ...).
    encoding : {"utf-8", "ascii"}
    max_bytes : int
        Largest size accepted.

    Returns
    -------
    str

    Raises
    ------
    ScenarioError
        When the file cannot be read, is larger than ``max_bytes``, holds a NUL byte (a
        binary file) or is not valid in ``encoding``; the message names the file and, for
        a bad byte, its offset.
    """
    source = str(path)
    try:
        with open(path, "rb") as fh:
            data = fh.read(max_bytes + 1)
    except IsADirectoryError:
        raise ScenarioError(f"cannot read the {what}: it is a folder", source) from None
    except OSError as exc:
        raise ScenarioError(f"cannot read the {what}: {exc.strerror or exc}", source) from None
    if len(data) > max_bytes:
        raise ScenarioError(
            f"the {what} is larger than {max_bytes // (1024 * 1024)} MiB: not read", source
        )
    nul = data.find(b"\0")
    if nul >= 0:
        raise ScenarioError(
            f"the {what} is not a text file (a NUL byte at byte offset {nul})", source
        )
    try:
        text = data.decode(encoding)
    except UnicodeDecodeError as exc:
        name = "UTF-8" if encoding.replace("-", "").lower() == "utf8" else encoding.upper()
        line = data.count(b"\n", 0, exc.start) + 1
        raise ScenarioError(
            f"the {what} is not {name} text: byte 0x{data[exc.start]:02x} at byte offset "
            f"{exc.start} (line {line})",
            source,
        ) from None
    return text.removeprefix("\ufeff")


def check_output_dir(path: Path) -> Path:
    """Check, before any work, that the output folder can be made; create nothing.

    Raises
    ------
    ScenarioError
        When ``path`` exists and is not a folder, when the nearest existing folder above it
        is in fact a file, or when that folder is not writable.
    """
    path = Path(path)
    if path.exists() and not path.is_dir():
        raise ScenarioError("the output path exists and is not a folder", str(path))
    probe = path
    while not probe.exists():
        if probe.parent == probe:
            break
        probe = probe.parent
    if probe.exists() and not probe.is_dir():
        raise ScenarioError(f"cannot create the output folder: {probe} is a file", str(path))
    if probe.exists() and not os.access(probe, os.W_OK | os.X_OK):
        raise ScenarioError(f"the output folder {probe} is not writable", str(path))
    return path


def make_output_dir(path: Path) -> Path:
    """Create the output folder (and parents) after :func:`check_output_dir`.

    Raises
    ------
    ScenarioError
        When it cannot be created.
    """
    path = check_output_dir(path)
    try:
        path.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise ScenarioError(
            f"cannot create the output folder: {exc.strerror or exc}", str(path)
        ) from None
    return path


def _open_temp(folder: Path, name: str) -> tuple[int, Path]:
    flags = os.O_WRONLY | os.O_CREAT | os.O_EXCL | getattr(os, "O_NOFOLLOW", 0)
    flags |= getattr(os, "O_CLOEXEC", 0)
    for _ in range(100):
        tmp = folder / f".{name}.{_token()}.tmp"
        try:
            return os.open(tmp, flags, 0o600), tmp
        except FileExistsError:
            continue
    raise OutputError(f"cannot create a temporary file in {folder}", str(folder / name))


def _describe(exc: OSError) -> str:
    if exc.errno == errno.ENOSPC:
        return "no space left on the device"
    if exc.errno == errno.EDQUOT:
        return "disk quota exceeded"
    return exc.strerror or str(exc)


def _stage(path: Path, write: Callable[[IO[bytes]], object]) -> Path:
    """Write a temporary file next to ``path`` and return it (not yet renamed)."""
    path = Path(path)
    folder = path.parent if str(path.parent) else Path(".")
    if path.is_dir() and not path.is_symlink():
        raise OutputError("the output is a folder, not a file", str(path))
    try:
        fd, tmp = _open_temp(folder, path.name)
    except OSError as exc:
        raise OutputError(f"cannot write: {_describe(exc)}", str(path)) from None
    try:
        with os.fdopen(fd, "wb") as fh:
            write(fh)
            fh.flush()
            os.fsync(fh.fileno())
        umask = os.umask(0)
        os.umask(umask)
        os.chmod(tmp, 0o666 & ~umask)
    except OSError as exc:
        with contextlib.suppress(OSError):
            os.unlink(tmp)
        raise OutputError(f"cannot write: {_describe(exc)}", str(path)) from None
    except BaseException:
        with contextlib.suppress(OSError):
            os.unlink(tmp)
        raise
    return tmp


def _commit(staged: list[tuple[Path, Path]]) -> None:
    for n, (tmp, path) in enumerate(staged):
        try:
            os.replace(tmp, path)
        except OSError as exc:
            for rest, _ in staged[n:]:
                with contextlib.suppress(OSError):
                    os.unlink(rest)
            raise OutputError(f"cannot write: {_describe(exc)}", str(path)) from None


def write_atomic(path: str | Path, write: Callable[[IO[bytes]], object]) -> Path:
    """Write a file atomically: ``write(fh)`` fills a temporary file, then it is renamed.

    Parameters
    ----------
    path : str or Path
        The target file.
    write : callable
        Called with a binary file object open for writing.

    Returns
    -------
    Path
        ``path``.

    Raises
    ------
    OutputError
        When the file cannot be written (no space left, no permission, a folder in the
        way); the previous file at ``path``, if any, is left as it was.
    """
    path = Path(path)
    _commit([(_stage(path, write), path)])
    return path


def write_text_atomic(path: str | Path, text: str) -> Path:
    """Write ``text`` (UTF-8) to ``path`` atomically (see :func:`write_atomic`)."""
    data = text.encode("utf-8")
    return write_atomic(path, lambda fh: fh.write(data))


_FLAT_LIST = re.compile(r"\[[^\[\]{}]*\]")


def _check_finite(data: Any, where: str = "") -> None:
    stack: list[tuple[Any, str]] = [(data, where)]
    while stack:
        node, key = stack.pop()
        if isinstance(node, float) and not math.isfinite(node):
            raise ValueError(f"{key or '<top level>'}: {node} is not a JSON number")
        if isinstance(node, dict):
            stack.extend((v, f"{key}.{k}" if key else str(k)) for k, v in node.items())
        elif isinstance(node, (list, tuple)):
            stack.extend((v, f"{key}[{i}]") for i, v in enumerate(node))


def dumps_json(data: Any) -> str:
    """Return standard, indented JSON with innermost lists (cells, rows) on one line.

    Raises
    ------
    ValueError
        When ``data`` holds NaN or an infinity (the message names the key path): standard
        JSON has no such numbers.
    """
    try:
        text = json.dumps(data, indent=2, allow_nan=False)
    except ValueError:
        _check_finite(data)
        raise

    def flatten(m: re.Match[str]) -> str:
        return re.sub(r"\s*\n\s*", " ", m.group()).replace("[ ", "[").replace(" ]", "]")

    return _FLAT_LIST.sub(flatten, text)


def _json_text(path: str | Path, data: Any) -> str:
    try:
        return dumps_json(data) + "\n"
    except ValueError as exc:
        raise OutputError(f"not written: {exc}", str(path)) from None


def write_json_atomic(path: str | Path, data: Any) -> Path:
    """Write ``data`` as standard JSON (:func:`dumps_json`), atomically.

    Raises
    ------
    OutputError
        When the file cannot be written, or ``data`` holds NaN or an infinity.
    """
    return write_text_atomic(path, _json_text(path, data))


@contextlib.contextmanager
def staged_folder(out: str | Path) -> Iterator[Path]:
    """Stage every output of a command in a private folder, then move them into ``out``.

    Yields a fresh folder inside ``out`` (a random name, created exclusively, mode 0700,
    so no link can be planted in it). Whatever writes into it (JSON, figures, CSV,
    animations, by any library) writes there; when the block ends without an error, each
    file is renamed into ``out`` (replacing a symbolic link there, never following it) and
    the folder is removed. When the block fails, nothing in ``out`` is touched.

    Raises
    ------
    OutputError
        When the files cannot be written (a full disk, say): the previous files are intact.
    """
    out = Path(out)
    try:
        out.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise OutputError(f"cannot create the folder: {_describe(exc)}", str(out)) from None
    stage = out / f".hri-staging-{_token()}"
    try:
        stage.mkdir(mode=0o700)
    except OSError as exc:
        raise OutputError(f"cannot write: {_describe(exc)}", str(out)) from None
    try:
        try:
            yield stage
        except OSError as exc:
            if exc.errno in (errno.ENOSPC, errno.EDQUOT, errno.EFBIG):
                raise OutputError(f"cannot write: {_describe(exc)}", str(out)) from None
            raise
        staged = [(p, out / p.relative_to(stage)) for p in sorted(stage.rglob("*")) if p.is_file()]
        for tmp, _ in staged:
            with open(tmp, "rb") as fh:
                os.fsync(fh.fileno())
        umask = os.umask(0)
        os.umask(umask)
        for tmp, target in staged:
            os.chmod(tmp, 0o666 & ~umask)
            if target.parent != out:
                target.parent.mkdir(parents=True, exist_ok=True)
        _commit(staged)
    finally:
        shutil.rmtree(stage, ignore_errors=True)
