"""Nonlinear 6-DOF model of the REMUS 100 AUV (thesis eq. 2.1).

The equations of motion are those of Prestero (2001), chapter 3, written as

.. math::

    M \\dot V = f(\\eta, V, \\delta_s, \\delta_r, n), \\qquad
    \\dot \\eta = T(\\eta) V + c(\\eta),

where :math:`M` is the rigid-body plus added-mass inertia matrix (constant),
:math:`f` collects Coriolis/centripetal terms, damping, hydrostatics, fin lift and
propeller thrust, :math:`V = [u, v, w, p, q, r]` is the velocity **relative to the water**
in the body frame and :math:`c` is the water current in the inertial (NED) frame. The
current therefore enters the kinematics only: a cross current pushes the vehicle sideways
over ground without changing the hydrodynamic forces (a uniform, steady current).

State ordering (12): ``[x, y, z, phi, theta, psi, u, v, w, p, q, r]`` with NED axes
(x north, y east, z down) and ZYX Euler angles. Input ordering (3): ``[alpha, beta, rpm]``
= [stern-plane angle delta_s, rudder angle delta_r, propeller speed n in rpm], as in the
thesis's ``U = [alpha, beta, rpm]``.

Modelling choices (documented here because the sources leave them open):

- Coefficients come from ``remus100.yaml`` (Prestero, Table 4.13), with Y_{v|v|} set to
  Z_{w|w|} = -131 kg/m (the printed -1.31e3 is inconsistent with the axisymmetric hull).
- Thrust is :math:`T = c_T n|n|` with :math:`c_T` chosen so that Prestero's cruise thrust
  3.86 N occurs at 1500 rpm; the propeller roll torque is omitted by default (the thesis's
  linear model assumes :math:`\\phi_0 = 0`).
- Inputs saturate at the limits of the data file (fins +-15 deg, 0..2400 rpm).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from hri_formal.core.messages import excerpt
from hri_formal.core.names import key_path
from hri_formal.core.yaml_input import load_yaml
from hri_formal.errors import ScenarioError

__all__ = [
    "VehicleParams",
    "load_vehicle",
    "saturate",
    "vehicle_derivative",
    "rk4_step",
    "STATE_NAMES",
    "INPUT_NAMES",
    "DATA_FILE",
]

STATE_NAMES = ("x", "y", "z", "phi", "theta", "psi", "u", "v", "w", "p", "q", "r")
INPUT_NAMES = ("alpha", "beta", "rpm")
DATA_FILE = Path(__file__).with_name("remus100.yaml")

CurrentFn = Callable[[float, float, float], tuple[float, float, float]]

_REQUIRED_COEFFS = (
    "X_uu X_ud X_wq X_qq X_vr X_rr Y_vv Y_rr Y_uv Y_vd Y_rd Y_ur Y_wp Y_pq Y_uudr "
    "Z_ww Z_qq Z_uw Z_wd Z_qd Z_uq Z_vp Z_rp Z_uuds K_pp K_pd M_ww M_qq M_uw M_wd M_qd "
    "M_uq M_vp M_rp M_uuds N_vv N_rr N_uv N_vd N_rd N_ur N_wp N_pq N_uudr"
).split()


@dataclass(frozen=True)
class VehicleParams:
    """Physical parameters of the vehicle.

    Attributes
    ----------
    mass, weight, buoyancy : float
        Mass (kg), weight W and buoyancy B (N).
    cg, cb : tuple of float, shape (3,)
        Centres of gravity and buoyancy in the body frame (m).
    inertia : tuple of float, shape (3,)
        Principal moments of inertia I_xx, I_yy, I_zz (kg m^2).
    coeffs : Mapping[str, float]
        Hydrodynamic coefficients named as in Prestero (``X_uu`` = X_{u|u|}, ...).
    c_thrust, c_torque : float
        Propeller thrust and torque coefficients, T = c_T n|n| (N/rpm^2).
    fin_max : float
        Fin saturation (rad), the same for stern planes and rudder.
    rpm_min, rpm_max : float
        Propeller speed limits (rpm).
    source : str
        Where the numbers come from.
    mass_matrix : ndarray, shape (6, 6)
        Rigid-body plus added-mass inertia matrix (computed).
    mass_matrix_inv : ndarray, shape (6, 6)
        Its inverse (computed).
    """

    mass: float
    weight: float
    buoyancy: float
    cg: tuple[float, float, float]
    cb: tuple[float, float, float]
    inertia: tuple[float, float, float]
    coeffs: Mapping[str, float]
    c_thrust: float
    c_torque: float
    fin_max: float
    rpm_min: float
    rpm_max: float
    source: str = ""
    mass_matrix: np.ndarray = field(init=False, repr=False, compare=False)
    mass_matrix_inv: np.ndarray = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        missing = [k for k in _REQUIRED_COEFFS if k not in self.coeffs]
        if missing:
            raise ScenarioError(f"missing coefficients {missing}", key="coefficients")
        m = self.mass
        xg, yg, zg = self.cg
        ixx, iyy, izz = self.inertia
        c = self.coeffs
        mm = np.array(
            [
                [m - c["X_ud"], 0.0, 0.0, 0.0, m * zg, -m * yg],
                [0.0, m - c["Y_vd"], 0.0, -m * zg, 0.0, m * xg - c["Y_rd"]],
                [0.0, 0.0, m - c["Z_wd"], m * yg, -m * xg - c["Z_qd"], 0.0],
                [0.0, -m * zg, m * yg, ixx - c["K_pd"], 0.0, 0.0],
                [m * zg, 0.0, -m * xg - c["M_wd"], 0.0, iyy - c["M_qd"], 0.0],
                [-m * yg, m * xg - c["N_vd"], 0.0, 0.0, 0.0, izz - c["N_rd"]],
            ]
        )
        object.__setattr__(self, "mass_matrix", mm)
        object.__setattr__(self, "mass_matrix_inv", np.linalg.inv(mm))


def load_vehicle(path: str | Path | None = None) -> VehicleParams:
    """Load vehicle parameters from a YAML data file.

    Parameters
    ----------
    path : str or Path, optional
        Data file; defaults to the bundled ``remus100.yaml`` (Prestero 2001).

    Returns
    -------
    VehicleParams

    Raises
    ------
    ScenarioError
        If the file is missing, unreadable or lacks a required key.
    """
    p = Path(path) if path is not None else DATA_FILE
    raw = load_yaml(p, "vehicle data")
    if not isinstance(raw, dict):
        raise ScenarioError("vehicle data must be a mapping of keys", source=str(p))
    _check_numbers(raw, str(p))
    try:
        prop = raw["propulsion"]
        rpm = float(prop["cruise_rpm"])
        if rpm <= 0:
            raise ScenarioError(
                f"must be a positive number of revolutions per minute, got {excerpt(rpm)}",
                source=str(p),
                key="propulsion.cruise_rpm",
            )
        c_t = float(prop["cruise_thrust"]) / rpm**2
        c_q = float(prop["cruise_torque"]) / rpm**2 if prop.get("include_torque", False) else 0.0
        lim = raw["limits"]
        return VehicleParams(
            mass=float(raw["mass"]),
            weight=float(raw["weight"]),
            buoyancy=float(raw["buoyancy"]),
            cg=tuple(float(v) for v in raw["cg"]),  # type: ignore[arg-type]
            cb=tuple(float(v) for v in raw["cb"]),  # type: ignore[arg-type]
            inertia=tuple(float(v) for v in raw["inertia"]),  # type: ignore[arg-type]
            coeffs={k: float(v) for k, v in raw["coefficients"].items()},
            c_thrust=c_t,
            c_torque=c_q,
            fin_max=float(lim["fin_max_rad"]),
            rpm_min=float(lim["rpm_min"]),
            rpm_max=float(lim["rpm_max"]),
            source=str(raw.get("source", "")),
        )
    except ScenarioError as exc:
        raise ScenarioError(exc.message, source=str(p), key=exc.key) from None
    except KeyError as exc:
        raise ScenarioError(f"missing key {exc}", source=str(p), key=str(exc)) from None
    except (TypeError, ValueError, AttributeError) as exc:
        raise ScenarioError(f"bad value: {excerpt(str(exc), 200)}", source=str(p)) from None


def _check_numbers(raw: Any, source: str) -> None:
    """Refuse NaN and infinities anywhere in vehicle data, naming the key path."""
    stack: list[tuple[Any, str]] = [(raw, "")]
    while stack:
        node, key = stack.pop()
        if isinstance(node, float) and not math.isfinite(node):
            raise ScenarioError(f"{node} is not a finite number", source=source, key=key)
        if isinstance(node, dict):
            stack.extend((v, key_path(key, k)) for k, v in node.items())
        elif isinstance(node, list):
            stack.extend((v, f"{key}[{i}]") for i, v in enumerate(node))


def saturate(params: VehicleParams, inputs: np.ndarray) -> np.ndarray:
    """Clip ``[alpha, beta, rpm]`` to the vehicle's limits.

    Parameters
    ----------
    params : VehicleParams
    inputs : array_like, shape (3,)

    Returns
    -------
    ndarray, shape (3,)
    """
    a = np.asarray(inputs, dtype=float)
    return np.array(
        [
            min(max(a[0], -params.fin_max), params.fin_max),
            min(max(a[1], -params.fin_max), params.fin_max),
            min(max(a[2], params.rpm_min), params.rpm_max),
        ]
    )


def _no_current(x: float, y: float, z: float) -> tuple[float, float, float]:
    return (0.0, 0.0, 0.0)


def vehicle_derivative(
    params: VehicleParams,
    state: np.ndarray,
    inputs: np.ndarray,
    current: CurrentFn | None = None,
) -> np.ndarray:
    """Time derivative of the 12-state nonlinear model (eq. 2.1).

    Parameters
    ----------
    params : VehicleParams
    state : array_like, shape (12,)
        ``[x, y, z, phi, theta, psi, u, v, w, p, q, r]``; velocities relative to the water.
    inputs : array_like, shape (3,)
        ``[alpha, beta, rpm]`` (rad, rad, rpm), assumed already saturated.
    current : callable, optional
        ``current(x, y, z) -> (cx, cy, cz)``, water velocity in the NED frame (m/s).

    Returns
    -------
    ndarray, shape (12,)
    """
    x, y, z, phi, th, psi, u, v, w, p, q, r = (float(s) for s in state)
    ds, dr, n = float(inputs[0]), float(inputs[1]), float(inputs[2])
    c = params.coeffs
    m = params.mass
    xg, yg, zg = params.cg
    xb, yb, zb = params.cb
    ixx, iyy, izz = params.inertia
    wt, bu = params.weight, params.buoyancy
    sph, cph = math.sin(phi), math.cos(phi)
    sth, cth = math.sin(th), math.cos(th)
    sps, cps = math.sin(psi), math.cos(psi)
    wb = wt - bu
    thrust = params.c_thrust * n * abs(n)
    kprop = params.c_torque * n * abs(n)
    uu = u * u

    fx = (
        -wb * sth
        + c["X_uu"] * u * abs(u)
        + c["X_wq"] * w * q
        + c["X_qq"] * q * q
        + c["X_vr"] * v * r
        + c["X_rr"] * r * r
        + thrust
        - m * (-v * r + w * q - xg * (q * q + r * r) + yg * p * q + zg * p * r)
    )
    fy = (
        wb * cth * sph
        + c["Y_vv"] * v * abs(v)
        + c["Y_rr"] * r * abs(r)
        + c["Y_ur"] * u * r
        + c["Y_wp"] * w * p
        + c["Y_pq"] * p * q
        + c["Y_uv"] * u * v
        + c["Y_uudr"] * uu * dr
        - m * (-w * p + u * r - yg * (r * r + p * p) + zg * q * r + xg * q * p)
    )
    fz = (
        wb * cth * cph
        + c["Z_ww"] * w * abs(w)
        + c["Z_qq"] * q * abs(q)
        + c["Z_uq"] * u * q
        + c["Z_vp"] * v * p
        + c["Z_rp"] * r * p
        + c["Z_uw"] * u * w
        + c["Z_uuds"] * uu * ds
        - m * (-u * q + v * p - zg * (p * p + q * q) + xg * r * p + yg * r * q)
    )
    fk = (
        -(yg * wt - yb * bu) * cth * cph
        - (zg * wt - zb * bu) * cth * sph
        + c["K_pp"] * p * abs(p)
        + kprop
        - ((izz - iyy) * q * r + m * (yg * (-u * q + v * p) - zg * (-w * p + u * r)))
    )
    fm = (
        -(zg * wt - zb * bu) * sth
        - (xg * wt - xb * bu) * cth * cph
        + c["M_ww"] * w * abs(w)
        + c["M_qq"] * q * abs(q)
        + c["M_uq"] * u * q
        + c["M_vp"] * v * p
        + c["M_rp"] * r * p
        + c["M_uw"] * u * w
        + c["M_uuds"] * uu * ds
        - ((ixx - izz) * r * p + m * (zg * (-v * r + w * q) - xg * (-u * q + v * p)))
    )
    fn = (
        -(-xg * wt + xb * bu) * cth * sph
        - (yg * wt - yb * bu) * sth
        + c["N_vv"] * v * abs(v)
        + c["N_rr"] * r * abs(r)
        + c["N_ur"] * u * r
        + c["N_wp"] * w * p
        + c["N_pq"] * p * q
        + c["N_uv"] * u * v
        + c["N_uudr"] * uu * dr
        - ((iyy - ixx) * p * q + m * (xg * (-w * p + u * r) - yg * (-v * r + w * q)))
    )
    acc = params.mass_matrix_inv @ np.array([fx, fy, fz, fk, fm, fn])

    cx, cy, cz = (current or _no_current)(x, y, z)
    xd = cps * cth * u + (cps * sth * sph - sps * cph) * v + (sps * sph + cps * cph * sth) * w
    yd = sps * cth * u + (cps * cph + sph * sth * sps) * v + (sth * sps * cph - cps * sph) * w
    zd = -sth * u + cth * sph * v + cth * cph * w
    tth = sth / cth
    phid = p + (q * sph + r * cph) * tth
    thd = q * cph - r * sph
    psid = (q * sph + r * cph) / cth
    out = np.empty(12)
    out[0] = xd + cx
    out[1] = yd + cy
    out[2] = zd + cz
    out[3] = phid
    out[4] = thd
    out[5] = psid
    out[6:] = acc
    return out


def rk4_step(
    params: VehicleParams,
    state: np.ndarray,
    inputs: np.ndarray,
    dt: float,
    current: CurrentFn | None = None,
    clip: bool = True,
) -> np.ndarray:
    """Advance the nonlinear model by one step with a zero-order-hold input (RK4).

    Parameters
    ----------
    params : VehicleParams
    state : ndarray, shape (12,)
    inputs : ndarray, shape (3,)
        Saturated before use.
    dt : float
        Step (s).
    current : callable, optional
        Water current field, see :func:`vehicle_derivative`.
    clip : bool
        Saturate the inputs first (False: the caller has limited them, e.g. reverse
        thrust during a stop manoeuvre).

    Returns
    -------
    ndarray, shape (12,)
    """
    uin = saturate(params, inputs) if clip else np.asarray(inputs, dtype=float)
    k1 = vehicle_derivative(params, state, uin, current)
    k2 = vehicle_derivative(params, state + 0.5 * dt * k1, uin, current)
    k3 = vehicle_derivative(params, state + 0.5 * dt * k2, uin, current)
    k4 = vehicle_derivative(params, state + dt * k3, uin, current)
    return state + (dt / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4)
