"""The recorded time series of an AUV run (``timeseries.json``), written and read back.

Every ``hri auv`` run writes, next to its ``metrics.json``, a ``timeseries.json`` that
holds what its figures are drawn from, so ``hri figures OUT_DIR`` can draw them again
without simulating (the commands themselves draw their figures from this record too, so
the two are the same figures). Its JSON Schema is ``hri schema timeseries``.

Layout (``format`` 1)::

    {"format": 1, "kind": "mission" | "obstacles", "sample_s": 0.5,
     "series": {"t_s": [...], "x_m": [...], ..., "rpm": [...], "mode": [...], ...},
     "waypoints": [[x, y, z], ...], ...}

``series`` holds equally long columns, one sample every ``sample_s`` seconds of
simulated time (and the last sample): the 12 states (:data:`STATE_COLUMNS`), the applied
inputs (:data:`INPUT_COLUMNS`), the mode (1 manual / stopped for the operator,
2 autonomous) and, for a mission, the utilization, the cross-track error and the drift
estimate; for the obstacle study the forward sensor's reading. A mission record also
carries the waypoint outcomes, the current band and, for a collaborative run, the mode
eq. 2.13 prefers on a grid of cross-track error and drift (``preference``, one string of
``1``/``2`` per drift value), which is what ``mode_preference.png`` shows.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from hri_formal.auv.currents import BandCurrent
from hri_formal.auv.missions import MissionResult
from hri_formal.auv.obstacles import BoxObstacle, ObstacleResult
from hri_formal.auv.slqr import RiccatiSet
from hri_formal.errors import ScenarioError

__all__ = [
    "FORMAT",
    "STATE_COLUMNS",
    "INPUT_COLUMNS",
    "PREFERENCE_CROSS_M",
    "PREFERENCE_DRIFT_MPS",
    "PREFERENCE_GAMMA",
    "preference_map",
    "mission_timeseries",
    "obstacle_timeseries",
    "MissionSeries",
    "ObstacleSeries",
    "series_from_json",
    "load_timeseries",
]

FORMAT = 1
STATE_COLUMNS = (
    "x_m",
    "y_m",
    "z_m",
    "phi_rad",
    "theta_rad",
    "psi_rad",
    "u_mps",
    "v_mps",
    "w_mps",
    "p_radps",
    "q_radps",
    "r_radps",
)
INPUT_COLUMNS = ("alpha_rad", "beta_rad", "rpm")
#: The grid of ``preference`` (lo, hi, count) and the utilization it is drawn at.
PREFERENCE_CROSS_M = (-12.0, 12.0, 121)
PREFERENCE_DRIFT_MPS = (-0.4, 0.4, 81)
PREFERENCE_GAMMA = 0.1


def _every(t: np.ndarray, sample_s: float) -> np.ndarray:
    if not (math.isfinite(sample_s) and sample_s > 0):
        raise ValueError(f"sample_s must be > 0, got {sample_s}")
    if len(t) < 2:
        return np.arange(len(t))
    step = max(1, int(round(sample_s / float(t[1] - t[0]))))
    idx = np.arange(0, len(t), step)
    if idx[-1] != len(t) - 1:
        idx = np.append(idx, len(t) - 1)
    return idx


def _col(values: np.ndarray, digits: int) -> list[float]:
    return [round(float(v), digits) for v in values]


def _motion(
    t: np.ndarray, states: np.ndarray, inputs: np.ndarray, mode: np.ndarray, idx: np.ndarray
) -> dict[str, list[Any]]:
    cols: dict[str, list[Any]] = {"t_s": _col(t[idx], 3)}
    for j, name in enumerate(STATE_COLUMNS):
        cols[name] = _col(states[idx, j], 4 if j < 3 else 5)
    for j, name in enumerate(INPUT_COLUMNS):
        cols[name] = _col(inputs[idx, j], 1 if name == "rpm" else 5)
    cols["mode"] = [int(m) for m in mode[idx]]
    return cols


def preference_map(riccati: RiccatiSet) -> dict[str, Any]:
    """Return the mode eq. 2.13 prefers on the grid of cross-track error and drift.

    The states are nominal except for the cross-track error (:data:`PREFERENCE_CROSS_M`)
    and the drift estimate (:data:`PREFERENCE_DRIFT_MPS`), at utilization
    :data:`PREFERENCE_GAMMA`; the result is the ``preference`` entry of the record.
    """
    es = np.linspace(*PREFERENCE_CROSS_M[:2], PREFERENCE_CROSS_M[2])
    ds = np.linspace(*PREFERENCE_DRIFT_MPS[:2], PREFERENCE_DRIFT_MPS[2])
    z = np.zeros(riccati.P.shape[1])
    z[-1], z[-2] = 1.0, PREFERENCE_GAMMA
    # all grid states at once: (drift, cross, n)
    zz = np.broadcast_to(z, (len(ds), len(es), len(z))).copy()
    zz[:, :, 8] = es[None, :]
    zz[:, :, 9] = ds[:, None]
    vals = np.einsum("dei,kij,dej->kde", zz, riccati.P, zz)
    modes = riccati.mode[np.argmin(vals, axis=0)]
    return {
        "cross_track_m": list(PREFERENCE_CROSS_M),
        "drift_mps": list(PREFERENCE_DRIFT_MPS),
        "gamma": PREFERENCE_GAMMA,
        "rows": ["".join(str(int(m)) for m in row) for row in modes],
    }


def _current_json(current: BandCurrent | None) -> dict[str, Any] | None:
    if current is None:
        return None
    return {
        "center_x_m": current.center_x,
        "width_m": current.width,
        "velocity_mps": list(current.velocity),
        "edge_m": current.edge,
    }


def mission_timeseries(
    res: MissionResult, current: BandCurrent | None = None, sample_s: float = 0.5
) -> dict[str, Any]:
    """Return the ``timeseries.json`` document of a waypoint mission (module docstring)."""
    idx = _every(res.t, sample_s)
    series = _motion(res.t, res.states, res.inputs, res.mode, idx)
    series["gamma"] = _col(res.gamma[idx], 5)
    series["cross_track_m"] = _col(res.cross_track[idx], 4)
    series["drift_mps"] = _col(res.drift[idx], 5)
    return {
        "format": FORMAT,
        "kind": "mission",
        "mode": res.mode_name,
        "sample_s": sample_s,
        "series": series,
        "waypoints": [[float(v) for v in w] for w in res.waypoints],
        "outcomes": list(res.outcomes),
        "event_time_s": [None if t is None else round(float(t), 2) for t in res.event_time_s],
        "mission_time_s": round(res.mission_time_s, 2),
        "operator_time_s": round(res.operator_time_s, 2),
        "current": _current_json(current),
        "preference": None if res.srs is None else preference_map(res.srs.final),
    }


def obstacle_timeseries(
    res: ObstacleResult,
    obstacles: Sequence[BoxObstacle],
    sensor_range_m: float,
    sample_s: float = 0.5,
) -> dict[str, Any]:
    """Return the ``timeseries.json`` document of the obstacle study (module docstring)."""
    idx = _every(res.t, sample_s)
    series = _motion(res.t, res.states, res.inputs, res.mode, idx)
    series["sensor_m"] = _col(res.sensor[idx], 3)
    return {
        "format": FORMAT,
        "kind": "obstacles",
        "sample_s": sample_s,
        "series": series,
        "waypoints": [[float(v) for v in w] for w in res.waypoints],
        "reached_time_s": [round(float(t), 2) for t in res.reached_time_s],
        "mission_time_s": round(res.mission_time_s, 2),
        "obstacles": [{"center_m": list(o.center), "size_m": list(o.size)} for o in obstacles],
        "sensor_range_m": sensor_range_m,
        "requests": res.metrics_requests(),
    }


def _array(doc: dict[str, Any], names: Sequence[str]) -> np.ndarray:
    return np.column_stack([np.asarray(doc["series"][n], dtype=float) for n in names])


@dataclass(frozen=True)
class MissionSeries:
    """A waypoint mission read back from ``timeseries.json`` (what its figures need).

    The attribute names follow :class:`~hri_formal.auv.missions.MissionResult`.

    Attributes
    ----------
    mode_name : str
    t : ndarray, shape (N,)
    states : ndarray, shape (N, 12)
    inputs : ndarray, shape (N, 3)
    mode : ndarray of int, shape (N,)
    gamma, cross_track, drift : ndarray, shape (N,)
    waypoints : ndarray, shape (W, 3)
    outcomes : tuple of str
    event_time_s : tuple of (float or None)
    mission_time_s, operator_time_s : float
    current : BandCurrent or None
    preference : dict or None
        The ``preference`` entry (collaborative runs).
    """

    mode_name: str
    t: np.ndarray
    states: np.ndarray
    inputs: np.ndarray
    mode: np.ndarray
    gamma: np.ndarray
    cross_track: np.ndarray
    drift: np.ndarray
    waypoints: np.ndarray
    outcomes: tuple[str, ...]
    event_time_s: tuple[float | None, ...]
    mission_time_s: float
    operator_time_s: float
    current: BandCurrent | None
    preference: dict[str, Any] | None

    @property
    def waypoints_reached(self) -> int:
        """Number of waypoints reached."""
        return sum(o == "reached" for o in self.outcomes)

    @property
    def reached_time_s(self) -> tuple[float, ...]:
        """Times of the reached waypoints, in order."""
        return tuple(
            float(t)
            for o, t in zip(self.outcomes, self.event_time_s, strict=True)
            if o == "reached" and t is not None
        )

    def preference_grid(self) -> tuple[np.ndarray, np.ndarray, np.ndarray] | None:
        """Return ``(cross_m, drift_mps, modes)`` of the preferred-mode map, or None."""
        p = self.preference
        if p is None:
            return None
        es = np.linspace(p["cross_track_m"][0], p["cross_track_m"][1], int(p["cross_track_m"][2]))
        ds = np.linspace(p["drift_mps"][0], p["drift_mps"][1], int(p["drift_mps"][2]))
        modes = np.array([[int(c) for c in row] for row in p["rows"]], dtype=int)
        return es, ds, modes

    @classmethod
    def from_json(cls, doc: dict[str, Any]) -> MissionSeries:
        """Build from a ``timeseries.json`` document of kind ``mission``."""
        s = doc["series"]
        cur = doc.get("current")
        return cls(
            mode_name=str(doc["mode"]),
            t=np.asarray(s["t_s"], dtype=float),
            states=_array(doc, STATE_COLUMNS),
            inputs=_array(doc, INPUT_COLUMNS),
            mode=np.asarray(s["mode"], dtype=int),
            gamma=np.asarray(s["gamma"], dtype=float),
            cross_track=np.asarray(s["cross_track_m"], dtype=float),
            drift=np.asarray(s["drift_mps"], dtype=float),
            waypoints=np.asarray(doc["waypoints"], dtype=float).reshape(-1, 3),
            outcomes=tuple(doc["outcomes"]),
            event_time_s=tuple(doc["event_time_s"]),
            mission_time_s=float(doc["mission_time_s"]),
            operator_time_s=float(doc["operator_time_s"]),
            current=None
            if cur is None
            else BandCurrent(
                center_x=float(cur["center_x_m"]),
                width=float(cur["width_m"]),
                velocity=tuple(float(v) for v in cur["velocity_mps"]),  # type: ignore[arg-type]
                edge=float(cur["edge_m"]),
            ),
            preference=doc.get("preference"),
        )


@dataclass(frozen=True)
class ObstacleSeries:
    """The obstacle study read back from ``timeseries.json``.

    Attributes
    ----------
    t : ndarray, shape (N,)
    states : ndarray, shape (N, 12)
    inputs : ndarray, shape (N, 3)
    mode : ndarray of int, shape (N,)
        1 stopped for the operator, 2 autonomous.
    sensor : ndarray, shape (N,)
        Reading r (<= 0; ``-sensor_range_m`` with nothing in range).
    waypoints : ndarray, shape (W, 3)
    reached_time_s : tuple of float
    mission_time_s : float
    obstacles : tuple of BoxObstacle
    sensor_range_m : float
    requests : tuple of dict
        As in ``metrics.json``.
    """

    t: np.ndarray
    states: np.ndarray
    inputs: np.ndarray
    mode: np.ndarray
    sensor: np.ndarray
    waypoints: np.ndarray
    reached_time_s: tuple[float, ...]
    mission_time_s: float
    obstacles: tuple[BoxObstacle, ...]
    sensor_range_m: float
    requests: tuple[dict[str, Any], ...]

    @classmethod
    def from_json(cls, doc: dict[str, Any]) -> ObstacleSeries:
        """Build from a ``timeseries.json`` document of kind ``obstacles``."""
        s = doc["series"]
        return cls(
            t=np.asarray(s["t_s"], dtype=float),
            states=_array(doc, STATE_COLUMNS),
            inputs=_array(doc, INPUT_COLUMNS),
            mode=np.asarray(s["mode"], dtype=int),
            sensor=np.asarray(s["sensor_m"], dtype=float),
            waypoints=np.asarray(doc["waypoints"], dtype=float).reshape(-1, 3),
            reached_time_s=tuple(float(t) for t in doc["reached_time_s"]),
            mission_time_s=float(doc["mission_time_s"]),
            obstacles=tuple(
                BoxObstacle(
                    (float(o["center_m"][0]), float(o["center_m"][1])),
                    (float(o["size_m"][0]), float(o["size_m"][1])),
                )
                for o in doc["obstacles"]
            ),
            sensor_range_m=float(doc["sensor_range_m"]),
            requests=tuple(doc["requests"]),
        )


def series_from_json(
    doc: dict[str, Any], source: str = "timeseries.json"
) -> MissionSeries | ObstacleSeries:
    """Validate a ``timeseries.json`` document and read it back.

    Raises
    ------
    ScenarioError
        Naming ``source`` and the first key that is missing or wrong.
    """
    from pydantic import ValidationError

    from hri_formal.schemas import MissionTimeseries, ObstacleTimeseries

    models: dict[str, type[MissionTimeseries] | type[ObstacleTimeseries]] = {
        "mission": MissionTimeseries,
        "obstacles": ObstacleTimeseries,
    }
    kind = doc.get("kind")
    if not isinstance(kind, str) or kind not in models:
        raise ScenarioError(
            f"not a timeseries record: kind must be 'mission' or 'obstacles', got {kind!r}",
            source,
            "kind",
        )
    try:
        models[kind].model_validate(doc)
    except ValidationError as exc:
        err = exc.errors()[0]
        key = ".".join(str(p) for p in err["loc"])
        raise ScenarioError(f"not a timeseries record: {err['msg']}", source, key) from None
    lengths = {len(v) for v in doc["series"].values()}
    if len(lengths) != 1:
        raise ScenarioError("the series columns differ in length", source, "series")
    if doc["kind"] == "mission":
        return MissionSeries.from_json(doc)
    return ObstacleSeries.from_json(doc)


def load_timeseries(path: Path) -> MissionSeries | ObstacleSeries:
    """Read and validate ``timeseries.json`` (see :func:`series_from_json`)."""
    import json

    try:
        doc = json.loads(path.read_text(encoding="utf-8"))
    except OSError as exc:
        raise ScenarioError(f"cannot read the file: {exc.strerror or exc}", str(path)) from None
    except json.JSONDecodeError as exc:
        raise ScenarioError(f"invalid JSON: line {exc.lineno}: {exc.msg}", str(path)) from None
    if not isinstance(doc, dict):
        raise ScenarioError("expected a JSON object", str(path))
    return series_from_json(doc, str(path))
