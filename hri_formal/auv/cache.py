"""Save and load switched Riccati sets (``.npz``), keyed by a hash of what determines them.

The key is the SHA-256 of the switched LQR problem itself (every matrix of every mode,
the fixed gains, the terminal weight, all derived from the vehicle model and the weights)
together with the recursion's parameters (epsilon, scaling, hold, step limit, fixed-point
tolerance). Any change to the vehicle data, the weights or epsilon gives another key, so a
stale set is never reused. The file also stores the key and is checked on load.

The default folder is ``$HRI_FORMAL_CACHE/auv`` or ``~/.cache/hri-formal/auv``.
"""

from __future__ import annotations

import hashlib
import json
import os
import tempfile
from collections.abc import Callable
from pathlib import Path

import numpy as np

from hri_formal.auv.slqr import RiccatiSet, SRSResult, SwitchedLQRProblem
from hri_formal.errors import ScenarioError

__all__ = ["default_cache_dir", "problem_hash", "save_srs", "load_srs", "cached_riccati"]

_FORMAT = 1


def default_cache_dir() -> Path:
    """``$HRI_FORMAL_CACHE/auv`` if set, else ``~/.cache/hri-formal/auv``."""
    root = os.environ.get("HRI_FORMAL_CACHE")
    base = Path(root) if root else Path.home() / ".cache" / "hri-formal"
    return base / "auv"


def problem_hash(problem: SwitchedLQRProblem, params: dict[str, object]) -> str:
    """Hex SHA-256 of the problem's matrices and the recursion parameters ``params``."""
    h = hashlib.sha256()
    h.update(f"format={_FORMAT};".encode())
    mats = [*problem.A, *problem.B, *problem.Q, *problem.R, problem.Qf]
    if problem.fixed_gains is not None:
        mats += [g if g is not None else np.zeros(0) for g in problem.fixed_gains]
    for m in mats:
        a = np.ascontiguousarray(np.asarray(m, dtype=np.float64))
        h.update(str(a.shape).encode())
        h.update(a.tobytes())
    h.update(json.dumps(params, sort_keys=True).encode())
    h.update(str(problem.constant_state).encode())
    return h.hexdigest()


def save_srs(path: Path, srs: SRSResult, key: str) -> Path:
    """Write ``srs`` with its ``key`` to ``path`` (atomically); return the path."""
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=path.parent, suffix=".npz.tmp")
    os.close(fd)
    try:
        with open(tmp, "wb") as fh:
            np.savez_compressed(
                fh,
                key=np.array(key),
                P=srs.final.P,
                K=srs.final.K,
                mode=srs.final.mode,
                sizes=np.array(srs.sizes, dtype=int),
                steps=np.array(srs.steps),
                converged=np.array(srs.converged),
                stop_reason=np.array(srs.stop_reason),
                elapsed_s=np.array(srs.elapsed_s),
                sdp_solves=np.array(srs.sdp_solves),
                epsilon=np.array(srs.epsilon),
                scaling=np.array(srs.scaling),
                hold_steps=np.array(srs.hold_steps),
                value_changes=np.array(srs.value_changes, dtype=float),
                pruning_loss=np.array(srs.pruning_loss, dtype=float),
            )
        os.replace(tmp, path)
    finally:
        if os.path.exists(tmp):
            os.unlink(tmp)
    return path


def load_srs(path: Path, key: str) -> SRSResult | None:
    """Load the set stored at ``path`` if it carries ``key``; None otherwise.

    Raises
    ------
    ScenarioError
        If the file exists but cannot be read as a saved set.
    """
    if not path.exists():
        return None
    try:
        with np.load(path, allow_pickle=False) as d:
            if str(d["key"]) != key:
                return None
            return SRSResult(
                final=RiccatiSet(P=d["P"], K=d["K"], mode=d["mode"]),
                sizes=tuple(int(v) for v in d["sizes"]),
                steps=int(d["steps"]),
                converged=bool(d["converged"]),
                elapsed_s=float(d["elapsed_s"]),
                sdp_solves=int(d["sdp_solves"]),
                epsilon=float(d["epsilon"]),
                stop_reason=str(d["stop_reason"]),
                scaling=str(d["scaling"]),
                hold_steps=int(d["hold_steps"]),
                value_changes=tuple(float(v) for v in d["value_changes"]),
                pruning_loss=tuple(float(v) for v in d["pruning_loss"]),
            )
    except (OSError, KeyError, ValueError) as exc:
        raise ScenarioError(
            f"cannot read the cached Riccati set: {exc}", source=str(path)
        ) from None


def cached_riccati(
    compute: Callable[[], SRSResult],
    problem: SwitchedLQRProblem,
    params: dict[str, object],
    cache_dir: Path | None = None,
    use_cache: bool = True,
) -> tuple[SRSResult, bool, Path]:
    """Load the set for ``problem`` and ``params`` from the cache, or compute and save it.

    Parameters
    ----------
    compute : callable
        Computes the set when it is not cached (or ``use_cache`` is False).
    problem : SwitchedLQRProblem
    params : dict
        The recursion's parameters (part of the key).
    cache_dir : Path, optional
        Default :func:`default_cache_dir`.
    use_cache : bool
        False: always compute (and refresh the cached file).

    Returns
    -------
    srs : SRSResult
    loaded : bool
        Whether it came from the cache.
    path : Path
        The cache file.
    """
    key = problem_hash(problem, params)
    path = (cache_dir or default_cache_dir()) / f"srs-{key[:20]}.npz"
    if use_cache:
        got = load_srs(path, key)
        if got is not None:
            return got, True, path
    srs = compute()
    try:
        save_srs(path, srs, key)
    except OSError:  # pragma: no cover - a read-only cache folder does not stop the run
        pass
    return srs, False, path
