"""Steady-cornering (quasi-static) roll model of the tractor semi-trailer.

In the tradition of the UMTRI static roll model (Winkler & Ervin, UMTRI-99-19; the
thesis's ROLL10WB3.m, which we do not have): two rigid sprung masses (tractor, trailer)
on five axles, small angles, steady lateral acceleration ``a_y`` (in g). Roll angles are
positive outward (toward the outside of the turn); moments are taken about longitudinal
axes on the ground and are positive when they overturn.

Quantities (axle i = 1..5; unit j = tractor (axles 1-3) or trailer (axles 4, 5)):

* ``W_i``: static axle load (the ride model's static solution, :func:`ride_env.static.
  static_analysis`); ``m_ui`` unsprung mass at the wheel-centre height ``h_ui``;
  ``V_i = W_i − m_ui g``: the sprung load the axle carries at its roll centre (height
  ``h_ri``); ``V_kp = m_trailer g − V_4 − V_5``: the kingpin load at the fifth-wheel
  height ``h_fw``. Lateral loads follow the vertical ones: each support carries
  ``a_y g`` times its vertical load (steady cornering, no longitudinal load transfer).
* Tires: per side vertical stiffness ``k_ti = k_tire,i / 2`` (the ride model's axle tire
  stiffness, half per side) at ``±T_i/2``. Both sides in contact: tire roll moment
  ``M_ti = k_ti T_i² φ_ai / 2``; inside load ``F_in,i = W_i/2 − M_ti/T_i``. Lift-off when
  ``F_in,i = 0``: from then on ``M_ti = W_i T_i / 2`` (the axle pivots on its outside
  tires; the equations switch because ``M_ti`` saturates).
* Lateral tire compliance: the axle translates ``u_i = W_i a_y g / k_yi``, with
  ``k_yi = k_y,side (1 + 2 F_in,i / W_i)`` (both sides, falling continuously to the
  outside tires alone at lift-off: the inside tire's side force follows its load).
* Suspension roll: ``Δ_i = φ_j − φ_ai``; initial stiffness ``K_i = k_si s_i² / 4 +
  K_aux,i`` (the ride model's vertical axle spring ``k_si`` split over two springs ``s_i``
  apart, plus an auxiliary roll stiffness); beyond the lash angle ``λ_i`` the secondary
  stiffness ``r K_i`` (``r = 10``, thesis): ``M_si = K_i Δ`` for ``|Δ| ≤ λ``, else
  ``sign(Δ) (K_i λ + r K_i (|Δ| − λ))``.
* Fifth wheel: ``M_fw = clip(K_fw (φ_trailer − φ_tractor), ±V_kp w_fw / 2)``: torsionally
  stiff until the trailer rocks on the edge of the plate (width ``w_fw``); then the
  moment stays at the rocking limit.

Kinematics (small angles; a point at height z on a body rolling by φ about any ground
point moves laterally by z φ): roll centre ``y_ri = h_ri φ_ai + u_i``; wheel centre
``y_ui = h_ui φ_ai + u_i``. The sprung bodies are rigid, but their supports roll by
different angles; as in the UMTRI model a sprung point at height z of unit j moves by the
load-weighted mean over its supports k: ``y_j(z) = Σ w_k (y_k + (z − h_k) φ_j)``,
``w_k = V_k / Σ V``; the fifth wheel moves with the tandem (axles 2, 3) average
``y_fw = Σ_{2,3} w_k (y_rk + (h_fw − h_rk) φ_tractor)``; the trailer's supports are the
fifth wheel (V_kp) and axles 4, 5.

Equilibrium, seven equations:

* axle i (about its ground centre):
  ``M_si + V_i (a_y h_ri + y_ri) + m_ui g (a_y h_ui + y_ui) − M_ti = 0``;
* tractor sprung mass (weight W_1 = m_tractor g, CG height h_1):
  ``W_1 (a_y h_1 + y_1(h_1)) + V_kp (a_y h_fw + y_fw) + M_fw
  − Σ_{1..3} [V_i (a_y h_ri + y_ri) + M_si] = 0``;
* trailer sprung mass (W_2, h_2):
  ``W_2 (a_y h_2 + y_2(h_2)) − V_kp (a_y h_fw + y_fw) − M_fw
  − Σ_{4,5} [V_i (a_y h_ri + y_ri) + M_si] = 0``.

Their sum is the whole vehicle's balance ``Σ M_ti = overturning moment``.

Solution: the equations are piecewise linear in (a_y, angles). The path is traced by
*displacement control*: the trailer roll angle is prescribed in small steps and a_y is an
unknown (scipy.optimize.root, warm-started), so the path goes through each lift-off and
past the limit point. The rollover threshold is the maximum of a_y along the path: for a
larger a_y no equilibrium exists (what a continuation in a_y finds as a failure to
converge). Lift-off accelerations are interpolated where ``F_in,i`` crosses zero.

Simplifications (ours): rigid frames in torsion; no suspension lateral compliance or
roll steer; no lash in the fifth wheel and no stiffness after rocking; axle loads fixed at
their static values; small angles (the tire contact points do not move laterally with
the roll).
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass, field
from typing import TYPE_CHECKING, Any

import numpy as np
from scipy.optimize import root

if TYPE_CHECKING:
    from ride_env.config import VehicleConfig

__all__ = ["RollParams", "RollResult", "roll_params", "rollover_analysis", "solve_at_ay"]

G_M_S2 = 9.80665
N_AXLES = 5
TRACTOR_AXLES = (0, 1, 2)
TRAILER_AXLES = (3, 4)


@dataclass(frozen=True)
class RollParams:
    """Inputs of the roll model, SI units, axle arrays of length 5 (axles 1..5)."""

    tractor_kg: float
    trailer_kg: float
    tractor_cg_height_m: float
    trailer_cg_height_m: float
    axle_load_N: np.ndarray
    unsprung_kg: np.ndarray
    wheel_centre_height_m: np.ndarray
    roll_centre_height_m: np.ndarray
    track_m: np.ndarray
    tire_k_side_N_per_m: np.ndarray
    tire_lateral_k_side_N_per_m: np.ndarray
    roll_k_init_N_m_per_rad: np.ndarray
    lash_rad: np.ndarray
    secondary_roll_ratio: float
    fifth_wheel_height_m: float
    fifth_wheel_width_m: float
    fifth_wheel_roll_k_N_m_per_rad: float
    name: str = "vehicle"
    sprung_load_N: np.ndarray = field(init=False)
    kingpin_load_N: float = field(init=False)

    def __post_init__(self) -> None:
        arrays = ("axle_load_N", "unsprung_kg", "wheel_centre_height_m", "roll_centre_height_m",
                  "track_m", "tire_k_side_N_per_m", "tire_lateral_k_side_N_per_m",
                  "roll_k_init_N_m_per_rad", "lash_rad")
        for k in arrays:
            a = np.asarray(getattr(self, k), dtype=float)
            if a.shape != (N_AXLES,) or not np.all(np.isfinite(a)):
                raise ValueError(f"rollover: {k} must be 5 finite numbers (axles 1-5), got {a!r}")
            object.__setattr__(self, k, a)
        for k in ("axle_load_N", "track_m", "tire_k_side_N_per_m", "tire_lateral_k_side_N_per_m",
                  "wheel_centre_height_m", "roll_k_init_N_m_per_rad"):
            if np.any(getattr(self, k) <= 0.0):
                raise ValueError(f"rollover: every {k} must be > 0, got {getattr(self, k)!r}")
        for k in ("unsprung_kg", "roll_centre_height_m", "lash_rad"):
            if np.any(getattr(self, k) < 0.0):
                raise ValueError(f"rollover: every {k} must be >= 0, got {getattr(self, k)!r}")
        for k in ("tractor_kg", "trailer_kg", "tractor_cg_height_m", "trailer_cg_height_m",
                  "fifth_wheel_height_m", "fifth_wheel_width_m", "fifth_wheel_roll_k_N_m_per_rad"):
            v = getattr(self, k)
            if not (math.isfinite(v) and v > 0.0):
                raise ValueError(f"rollover: {k} must be a finite number > 0, got {v!r}")
        if not self.secondary_roll_ratio >= 1.0:
            raise ValueError("rollover: secondary_roll_ratio must be >= 1, got "
                             f"{self.secondary_roll_ratio!r}")
        V = self.axle_load_N - self.unsprung_kg * G_M_S2
        kp = self.trailer_kg * G_M_S2 - V[3] - V[4]
        tractor_sum = V[0] + V[1] + V[2]
        if np.any(V <= 0.0) or kp <= 0.0:
            raise ValueError(f"rollover: the sprung loads {V!r} N and the kingpin load {kp!r} N "
                             "must all be positive (axle loads vs masses)")
        if not math.isclose(tractor_sum, self.tractor_kg * G_M_S2 + kp, rel_tol=1e-6):
            raise ValueError(f"rollover: tractor axles carry {tractor_sum!r} N of sprung load "
                             f"but the tractor weighs {self.tractor_kg * G_M_S2!r} N plus the "
                             f"kingpin load {kp!r} N; the axle loads do not balance the masses")
        object.__setattr__(self, "sprung_load_N", V)
        object.__setattr__(self, "kingpin_load_N", float(kp))

    @property
    def total_weight_N(self) -> float:
        return float(self.axle_load_N.sum())


def roll_params(cfg: VehicleConfig) -> RollParams:
    """The roll-model inputs of a vehicle configuration: masses, axle loads, vertical tire
    and suspension stiffness from the ride model, the rest from ``cfg.rollover``."""
    from ride_env.model import build_model, resolve
    from ride_env.static import static_analysis

    p = resolve(cfg)
    r = cfg.rollover
    loads = static_analysis(build_model(cfg)).axle_load_N[0]
    loaded = cfg.options.trailer_load == "loaded"

    def ax(suffix: str) -> np.ndarray:
        return np.array([getattr(r, f"axle{n}_{suffix}").value for n in range(1, 6)])

    spacing = ax("spring_spacing_m")
    k_susp = np.array([p[f"k_axle{n}"] for n in range(1, 6)])
    groups = ("steer", "drive", "drive", "trailer", "trailer")
    per_axle = np.array([getattr(cfg.tires, g).per_axle for g in groups], dtype=float)
    lat = np.array([getattr(r, f"{g}_tire_lateral_stiffness_N_per_m").value for g in groups])
    return RollParams(
        name=cfg.name,
        tractor_kg=p["m_s"] + p["m_c"] + p["m_e"] + p["m_t"],
        trailer_kg=p["m_tlr"],
        tractor_cg_height_m=r.tractor_cg_height_m.value,
        trailer_cg_height_m=(r.trailer_loaded_cg_height_m if loaded
                             else r.trailer_unloaded_cg_height_m).value,
        axle_load_N=loads,
        unsprung_kg=np.array([p[f"m_{n}"] for n in range(1, 6)]),
        wheel_centre_height_m=ax("wheel_centre_height_m"),
        roll_centre_height_m=ax("roll_centre_height_m"),
        track_m=ax("track_m"),
        tire_k_side_N_per_m=np.array([p[f"k_tire{n}"] for n in range(1, 6)]) / 2.0,
        tire_lateral_k_side_N_per_m=lat * per_axle / 2.0,
        roll_k_init_N_m_per_rad=k_susp * spacing**2 / 4.0 + ax("aux_roll_N_m_per_rad"),
        lash_rad=np.radians(ax("lash_deg")),
        secondary_roll_ratio=r.secondary_roll_ratio.value,
        fifth_wheel_height_m=r.fifth_wheel_height_m.value,
        fifth_wheel_width_m=r.fifth_wheel_width_m.value,
        fifth_wheel_roll_k_N_m_per_rad=r.fifth_wheel_roll_k_N_m_per_rad.value,
    )


# --------------------------------------------------------------------------- equations


def _suspension_moment(p: RollParams, d: np.ndarray) -> np.ndarray:
    k, lash = p.roll_k_init_N_m_per_rad, p.lash_rad
    a = np.abs(d)
    m = np.where(a <= lash, k * a, k * lash + p.secondary_roll_ratio * k * (a - lash))
    return np.sign(d) * m


def _state(p: RollParams, ay: float, phi_tr: float, phi_tl: float,
           phi_a: np.ndarray) -> dict[str, Any]:
    """Every force and moment at one state (ay in g, angles in rad)."""
    W, T, V = p.axle_load_N, p.track_m, p.sprung_load_N
    m_tire_lin = p.tire_k_side_N_per_m * T**2 * phi_a / 2.0
    m_tire_max = W * T / 2.0
    m_tire = np.clip(m_tire_lin, -m_tire_max, m_tire_max)
    f_in = W / 2.0 - m_tire / T
    f_out = W / 2.0 + m_tire / T
    k_lat = p.tire_lateral_k_side_N_per_m * (1.0 + 2.0 * np.minimum(f_in, f_out) / W)
    u = W * ay * G_M_S2 / k_lat
    h_r, h_u = p.roll_centre_height_m, p.wheel_centre_height_m
    y_r = h_r * phi_a + u
    y_u = h_u * phi_a + u
    phi_unit = np.array([phi_tr] * 3 + [phi_tl] * 2)
    m_s = _suspension_moment(p, phi_unit - phi_a)
    m_u_g = p.unsprung_kg * G_M_S2
    axle_res = m_s + V * (ay * h_r + y_r) + m_u_g * (ay * h_u + y_u) - m_tire
    # sprung-body kinematics
    h_fw = p.fifth_wheel_height_m
    wt = V[:3] / V[:3].sum()
    y_tr_cg = float(np.sum(wt * (y_r[:3] + (p.tractor_cg_height_m - h_r[:3]) * phi_tr)))
    wd = V[1:3] / V[1:3].sum()
    y_fw = float(np.sum(wd * (y_r[1:3] + (h_fw - h_r[1:3]) * phi_tr)))
    kp = p.kingpin_load_N
    sup_V = np.array([kp, V[3], V[4]])
    sup_y = np.array([y_fw, y_r[3], y_r[4]])
    sup_h = np.array([h_fw, h_r[3], h_r[4]])
    y_tl_cg = float(np.sum(sup_V / sup_V.sum() * (sup_y + (p.trailer_cg_height_m - sup_h)
                                                  * phi_tl)))
    m_rock = kp * p.fifth_wheel_width_m / 2.0
    m_fw = float(np.clip(p.fifth_wheel_roll_k_N_m_per_rad * (phi_tl - phi_tr), -m_rock, m_rock))
    W1, W2 = p.tractor_kg * G_M_S2, p.trailer_kg * G_M_S2
    support = V * (ay * h_r + y_r) + m_s
    tractor_res = (W1 * (ay * p.tractor_cg_height_m + y_tr_cg) + kp * (ay * h_fw + y_fw) + m_fw
                   - support[:3].sum())
    trailer_res = (W2 * (ay * p.trailer_cg_height_m + y_tl_cg) - kp * (ay * h_fw + y_fw) - m_fw
                   - support[3:].sum())
    overturning = (W1 * (ay * p.tractor_cg_height_m + y_tr_cg)
                   + W2 * (ay * p.trailer_cg_height_m + y_tl_cg)
                   + float(np.sum(m_u_g * (ay * h_u + y_u))))
    return {"residual": np.concatenate([axle_res, [tractor_res, trailer_res]]),
            "inside_load_N": f_in, "outside_load_N": f_out, "tire_moment_N_m": m_tire,
            "suspension_moment_N_m": m_s, "fifth_wheel_moment_N_m": m_fw,
            "fifth_wheel_rocking": abs(m_fw) >= m_rock * (1.0 - 1e-12),
            "overturning_N_m": overturning, "lateral_deflection_m": u}


def _scale(p: RollParams) -> float:
    return p.total_weight_N * float(p.track_m.mean())


def _solve_displacement(p: RollParams, phi_tl: float, guess: np.ndarray) -> np.ndarray | None:
    """Unknowns [ay_g, phi_tractor, phi_a1..5] for a prescribed trailer roll (rad)."""
    s = _scale(p)

    def f(x: np.ndarray) -> np.ndarray:
        return _state(p, float(x[0]), float(x[1]), phi_tl, x[2:])["residual"] / s

    sol = root(f, guess, method="hybr", options={"xtol": 1e-13})
    if not np.all(np.abs(f(sol.x)) < 1e-9):
        sol = root(f, guess, method="lm", options={"xtol": 1e-14, "ftol": 1e-14})
        if not np.all(np.abs(f(sol.x)) < 1e-9):
            return None
    return np.asarray(sol.x, dtype=float)


def solve_at_ay(p: RollParams, ay_g: float, guess: np.ndarray | None = None
                ) -> np.ndarray | None:
    """Equilibrium [phi_tractor, phi_trailer, phi_a1..5] (rad) at a prescribed a_y (g), or
    None when none is found (beyond the rollover threshold)."""
    s = _scale(p)

    def f(x: np.ndarray) -> np.ndarray:
        return _state(p, ay_g, float(x[0]), float(x[1]), x[2:])["residual"] / s

    x0 = np.zeros(7) if guess is None else guess
    sol = root(f, x0, method="hybr", options={"xtol": 1e-13})
    return np.asarray(sol.x) if np.all(np.abs(f(sol.x)) < 1e-9) else None


# --------------------------------------------------------------------------- analysis


@dataclass
class RollResult:
    """The traced equilibrium path; arrays by step (and axle)."""

    name: str
    threshold_g: float
    liftoff_g: dict[str, float | None]
    rocking_g: float | None
    ay_g: np.ndarray
    tractor_roll_deg: np.ndarray
    trailer_roll_deg: np.ndarray
    axle_roll_deg: np.ndarray          # (n, 5)
    inside_load_N: np.ndarray          # (n, 5)
    outside_load_N: np.ndarray         # (n, 5)
    fifth_wheel_moment_N_m: np.ndarray
    max_residual_N_m: float
    static_axle_load_N: np.ndarray

    @property
    def relative_roll_deg(self) -> np.ndarray:
        """Trailer minus tractor roll angle (deg)."""
        return self.trailer_roll_deg - self.tractor_roll_deg

    def to_dict(self) -> dict[str, Any]:
        d = asdict(self)
        d["relative_roll_deg"] = self.relative_roll_deg
        return {k: (v.tolist() if isinstance(v, np.ndarray) else v) for k, v in d.items()}

    def report(self) -> str:
        lines = [f"rollover ({self.name}): threshold {self.threshold_g:.3f} g",
                 "inside-wheel lift-off:"]
        for k, v in self.liftoff_g.items():
            lines.append(f"  {k}: " + (f"{v:.3f} g" if v is not None else "no lift-off "
                                       "before the threshold"))
        lines.append("fifth wheel rocking: " + (f"{self.rocking_g:.3f} g" if self.rocking_g
                                                is not None else "no"))
        lines.append(f"max equilibrium residual {self.max_residual_N_m:.2e} N m "
                     f"({len(self.ay_g)} steps)")
        return "\n".join(lines)


def rollover_analysis(p: RollParams, step_deg: float = 0.02, max_roll_deg: float = 20.0
                      ) -> RollResult:
    """Trace the equilibrium path from straight running to past the rollover threshold.

    Args:
        p: the model inputs (:func:`roll_params`).
        step_deg: trailer roll step of the displacement-controlled continuation.
        max_roll_deg: stop here at the latest (the path normally stops earlier, once a_y
            has fallen 10 % below its maximum).
    """
    if not (math.isfinite(step_deg) and 0.0 < step_deg <= 1.0):
        raise ValueError(f"rollover: step_deg must lie in (0, 1], got {step_deg!r}")
    if not (math.isfinite(max_roll_deg) and step_deg < max_roll_deg <= 60.0):
        raise ValueError(f"rollover: max_roll_deg must lie in (step_deg, 60], got "
                         f"{max_roll_deg!r}")
    xs: list[np.ndarray] = [np.zeros(7)]
    phis: list[float] = [0.0]
    states = [_state(p, 0.0, 0.0, 0.0, np.zeros(5))]
    step = math.radians(step_deg)
    n_max = math.ceil(max_roll_deg / step_deg)
    for k in range(1, n_max + 1):
        phi = k * step
        guess = 2 * xs[-1] - xs[-2] if len(xs) > 1 else xs[-1]
        x = _solve_displacement(p, phi, guess)
        if x is None:
            x = _solve_displacement(p, phi, xs[-1])
        if x is None:
            break
        xs.append(x)
        phis.append(phi)
        states.append(_state(p, float(x[0]), float(x[1]), phi, x[2:]))
        ay = np.array([v[0] for v in xs])
        if ay[-1] < 0.9 * ay.max() and ay.max() > 0.0:
            break
    X = np.array(xs)
    ay = X[:, 0]
    i_max = int(np.argmax(ay))
    if i_max == len(ay) - 1:
        raise ValueError(f"rollover: no maximum of the lateral acceleration within "
                         f"{phis[-1] * 180 / math.pi:.1f} deg of trailer roll (path stopped "
                         f"at {ay[-1]:.3f} g); the vehicle did not reach its threshold")
    f_in = np.array([s["inside_load_N"] for s in states])
    liftoff: dict[str, float | None] = {}
    for i in range(N_AXLES):
        hit = np.nonzero(f_in[: i_max + 1, i] <= 1e-9 * p.axle_load_N[i])[0]
        if hit.size == 0:
            liftoff[f"axle{i + 1}"] = None
            continue
        j = int(hit[0])
        a0, a1, f0, f1 = ay[j - 1], ay[j], f_in[j - 1, i], f_in[j, i]
        liftoff[f"axle{i + 1}"] = float(a0 + (a1 - a0) * f0 / (f0 - f1)) if f0 != f1 else float(a1)
    rock = np.nonzero([s["fifth_wheel_rocking"] for s in states[: i_max + 1]])[0]
    resid = max(float(np.abs(s["residual"]).max()) for s in states)
    return RollResult(
        name=p.name, threshold_g=float(ay[i_max]), liftoff_g=liftoff,
        rocking_g=float(ay[rock[0]]) if rock.size else None,
        ay_g=ay, tractor_roll_deg=np.degrees(X[:, 1]), trailer_roll_deg=np.degrees(phis),
        axle_roll_deg=np.degrees(X[:, 2:]), inside_load_N=f_in,
        outside_load_N=np.array([s["outside_load_N"] for s in states]),
        fifth_wheel_moment_N_m=np.array([s["fifth_wheel_moment_N_m"] for s in states]),
        max_residual_N_m=resid, static_axle_load_N=p.axle_load_N.copy())
