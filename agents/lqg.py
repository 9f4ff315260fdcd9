"""LQG: the ISO LQR on a steady-state Kalman-filter estimate from the truck's sensors.

Issue 21 asked for classical laws that survive what a truck knows: its **sensors**, not the
model state, and **a vehicle it was not designed on** (payload, wear, the fifth-wheel
station slid from trip to trip). This module holds the sensor-side half: a Kalman filter
on the version-1 sensor observation, feeding the ISO LQR of :mod:`ride_env_agents.iso_lqr`.

Why the full-state laws broke on moved stations (and the fix, in ``iso_lqr``)
----------------------------------------------------------------------------
The measured failure: the adaptive ISO LQR designed on the nominal ``benchmark_v1`` vehicle
goes from 0.18 m/s² a_wz (−43 % vs passive) to 0.77 m/s² (+136 %, worse than passive, the
seat beyond its stroke 1.5 % of the time) when only the fifth-wheel station
``geometry.b_fw_m`` and the tractor-frame CG ``geometry.a1_m`` move within their ranges
(12 validation episodes, ``scripts/fleet_classical_study.py stations``; the gain and
the phantom deflection: ``... diagnose``).

Cause: the SeatDamper vehicle has two **rigid joints** modelled as penalty springs of
``rigid.k_N_per_m`` = 1.6e12 N/m: the front cab mount (the cab has rear suspension only) and
the conventional fifth wheel. Their deflections g_r·X are ≈ 0 on the vehicle the state
comes from, but the **lever arms in g_r are the stations**: on a vehicle with b_fw or a1
moved, the true state satisfies g_r,true·X ≈ 0, so the nominal model reads a deflection
g_r,nom·X = (g_r,nom − g_r,true)·X = Δb·θ_t ≈ 0.1 mm … 1 mm, i.e. through 1.6e12 N/m a
spring force of 1e8–1e9 N that is not there. The LQR, designed on the nominal, answers it:
its gain has components of up to 6e7 N per metre of state along the penalty directions
(against 2e4 N/m on the rest of the displacement state), so the commanded force on the moved
vehicle is dominated by the phantom deflection, saturates the damper between c_min and
c_max at random and drives the seat into its end stops. The AllDampers vehicle (full cab
suspension, fifth-wheel suspension) has no rigid joint, which is why the same vehicles cost
its nominal designs only 1–4 %.

Fix: static condensation of the penalty-spring coordinates
(:func:`ride_env_agents.iso_lqr.slow_projection`): each rigid joint eliminates one
coordinate (the cab's heave, the trailer's heave), X = T q on the slow subspace, and the
gain's state block becomes K_x P with P = T S (S selects the master coordinates). On the
nominal vehicle the state lies on that subspace, so the law is the same (a_wz identical to
four digits); on moved stations the phantom deflection no longer reaches the force
(``slow_state=True``, the default of the ISO LQRs). The penalty-spring modes (5–16 kHz)
are far above anything a 100 Hz damper command can or should act on, so leaving them out
loses nothing.

The LQG
-------
Estimator state at the control rate (one control step = ``n_sub`` physics steps)::

    e = [x (30), u (5), r (5), z_Wk, z_Wd]

x the vehicle state, u the road heights under the axles, r their rates (m/s) over the
coming control step, z the driver's ISO filter states. Over a control step the road is a
ramp, u(t_i) = u + i·dt·r; between steps u⁺ = a_u (u + n_sub·dt·r) and r⁺ = a_r r + w, a
first-order Gauss–Markov rate (pole ``rate_pole_hz``) whose low-frequency PSD equals the
ISO 8608 road's white road velocity, S_u̇ = 4π² C V (one-sided, m²/s²/Hz; C the road's
``c_sp`` at waviness 2, V the design speed): Var(r) = S_u̇ λ / 4 with λ = 2π·rate_pole_hz.
The vehicle, the road ramps and the ISO filters are lifted over the step with the
project's exact discretisation (:func:`ride_env.sim.discretize`, the same lifting as the
ISO LQR's design), with the extra damper force v held over the step as the known input.

Measurements: every noisy entry of the version-1 sensor observation (seat, cab, driver
longitudinal and frame accelerations, each damper's stroke and stroke rate, each axle's
acceleration and suspension deflection), as linear maps of the state after the step
(:func:`ride_env.sim.discretize.output_matrices`) plus the feedthrough of the extra force
at that sample. Their noise is the env's own (``sensor_noise`` per entry, whatever the
noise model), floored at ``noise_floor`` × the entry's scale for model error.

The known input is what the damper produces: v = −(c − c_nom)·Δ̇ with c the coefficient
commanded on the previous step (clipped to the damper's range) and Δ̇ the **measured**
stroke rate (for the step: at its start; for the measurement's feedthrough: at the sample).

The filter is the steady-state (predictor–corrector) Kalman filter: P from the discrete
algebraic Riccati equation of the filter (``scipy.linalg.solve_discrete_are`` on the dual
problem), the correction gain M = P Cᵀ(C P Cᵀ + R)⁻¹; ``tests/test_lqg.py`` checks it
against ``control.dlqe`` and the estimate's error covariance on a simulated run against
the predicted one. The control is the ISO LQR's (:func:`ride_env_agents.iso_lqr.iso_lqr_design`
with ``slow_state=True``) on the estimate [x̂, û, ẑ], clipped to the semi-active damper as
in :class:`~ride_env_agents.iso_lqr.ClippedISOLQR` with the measured stroke rate. The
adaptive variant schedules the stroke weight on the road severity estimated from r̂
(axle 1), as the full-state law does from the measured road rate.

The fleet options (issue 21, part 3; every default keeps the law as it was)
--------------------------------------------------------------------------
* ``rate_source="estimate"``: the stroke rate of c = c_nom − v Δ̇/Δ̇² and of the known
  damper force is the filter's (C_Δ̇ x̂) instead of the stroke-rate sensor's (0.023 m/s
  noise, large against a seat's stroke rate); tested against the simulator's true rate.
* ``usage_gain`` / ``usage_power`` / ``usage_tau_s``: the stroke weight is also scheduled
  on the **measured stroke usage** ū² (the running mean over ``usage_tau_s`` of the largest
  (Δ_j/Δmax_j)²): factor (1 + usage_gain (ū²)^usage_power). A power of 3 leaves the mild
  episodes alone and stiffens the law only where the stroke runs out (the fleet's harsh
  vehicles on rough roads at speed, where the rule is decided).
* ``design_vehicle="fleet_train_mean"``: gain and filter designed on the training fleet's
  centre (every drawn parameter at its mean over ``fleet_train``, :func:`fleet_centre`)
  instead of the nominal vehicle, which is not central in the fleet (passive a_wz 0.38
  against the fleet's 0.62 m/s²). What a manufacturer knows from its own vehicles; the
  held-out vehicles are never read.
* ``end_stop_horizon_s``: a predictive end-stop
  (:func:`ride_env_agents.classical.end_stop_override`).
* ``filter_start="stationary"``: the filter starts an episode from a zero estimate with the
  model's stationary state covariance and the time-varying Kalman gains of that start
  (:func:`start_gains`, :data:`START_STEPS` control steps), instead of the steady-state gain
  from the first step (``steady``, the default). Measured on the SeatDamper fleet it moves
  the receding-horizon law by 0.07 points (``docs/BENCHMARKS.md``).

:class:`FleetLQGISO` (family ``fleet_lqg_iso``) is the adaptive LQG with the first three
on by default.

Designs are cached per process (the same vehicle, task and parameters design once).
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable
from typing import Any, ClassVar

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy import linalg

from ride_env.envs.core import RideBatch
from ride_env.iso2631 import discrete_weighting_sos, sos_state_space
from ride_env.model import N_AXLES, N_DOF, VehicleModel
from ride_env.road import road_psd
from ride_env.sim.discretize import N_STATES, discretize
from ride_env_agents.classical import _EPS_V, ClassicalController, end_stop_override
from ride_env_agents.iso_lqr import (
    _FILTERS,
    _SEVERITY_REF_M_S,
    condensation,
    dare_doubling,
    iso_lqr_design,
    set_iso_weights,
)

__all__ = ["DESIGN_VEHICLES", "FILTER_STARTS", "LQGISO", "RATE_SOURCES", "START_STEPS",
           "AdaptiveLQGISO", "FleetLQGISO", "SensorModel", "design_core", "fleet_centre",
           "kalman_gain", "process_noise", "sensor_model", "start_gains"]

FloatArray = NDArray[np.float64]

#: Sensor observation entries the filter reads: (observation name pattern, model output).
_AXLE_ACC = tuple(f"z{n}_acc" for n in range(1, N_AXLES + 1))
_AXLE_STROKE = tuple(f"axle{n}_stroke" for n in range(1, N_AXLES + 1))


class SensorModel:
    """The lifted estimator model of one configuration (module docstring), on the condensed
    state e = [q, q̇, u, r, z_Wk, z_Wd] (X = T q).

    Attributes:
        A: (n_e, n_e) transition over a control step; B: (n_e, m) per newton of extra
        force; C: (n_y, n_e) sensor maps of the state (physical units); D: (n_y, m) the
        extra force's feedthrough at the sample; G: (n_e, 5) process-noise input (road
        rates), Qw (5,) their variances; T (15, n_q) the condensation; ``scale`` (n_e,)
        the typical size of each state (balancing).
    """

    def __init__(self, A: FloatArray, B: FloatArray, C: FloatArray, D: FloatArray,
                 G: FloatArray, Qw: FloatArray, n_z: int, T: FloatArray) -> None:
        self.A, self.B, self.C, self.D, self.G, self.Qw, self.T = A, B, C, D, G, Qw, T
        self.n_e = A.shape[0]
        nq = T.shape[1]
        self.n_x = 2 * nq
        self.i_u = slice(self.n_x, self.n_x + N_AXLES)
        self.i_r = slice(self.n_x + N_AXLES, self.n_x + 2 * N_AXLES)
        self.i_z = slice(self.n_x + 2 * N_AXLES, self.n_x + 2 * N_AXLES + n_z)
        self.scale = np.concatenate([np.full(nq, 0.01), np.full(nq, 0.1),
                                     np.full(N_AXLES, 0.01), np.full(N_AXLES, 0.1),
                                     np.ones(n_z)])

    def state_map(self) -> FloatArray:
        """(n_s, n_e): the ISO LQR's state s = [x (30), u, z_Wk, z_Wd] from e (x = [T q, T q̇])."""
        nq = self.T.shape[1]
        nz = self.i_z.stop - self.i_z.start
        S = np.zeros((N_STATES + N_AXLES + nz, self.n_e))
        S[:N_DOF, :nq] = self.T
        S[N_DOF:N_STATES, nq:self.n_x] = self.T
        S[N_STATES:N_STATES + N_AXLES, self.i_u] = np.eye(N_AXLES)
        S[N_STATES + N_AXLES:, self.i_z] = np.eye(nz)
        return S


def _condensed(model: VehicleModel, b: int, elements: tuple[str, ...],
               names: list[str]) -> tuple[Any, FloatArray, tuple[FloatArray, ...]]:
    """The condensed model of configuration b (rigid joints' coordinates eliminated,
    X = T q): (a model view with M, C, K, A_r, B_r in q for :func:`discretize`, T, the
    force rows g_j T (1, m, n_q) and the output maps (ox, ou, ov, of) of ``names`` in the
    condensed state [q, q̇])."""
    T, _ = condensation(model, b)
    one = model.select([b])
    Mr = T.T @ one.M[0] @ T
    Cr = T.T @ one.C[0] @ T
    Kr = T.T @ one.K[0] @ T
    Ar = T.T @ one.Ar[0]
    Br = T.T @ one.Br[0]
    red = dataclasses.replace(one, M=Mr[None], C=Cr[None], K=Kr[None], Ar=Ar[None],
                              Br=Br[None])
    g = np.stack([np.asarray(model.elements[e].g[b], dtype=float) @ T for e in elements])
    specs = one.outputs(names)
    minv = np.linalg.inv(Mr)
    nq = T.shape[1]
    ny = len(names)
    ox = np.zeros((ny, 2 * nq))
    ou = np.zeros((ny, N_AXLES))
    ov = np.zeros((ny, N_AXLES))
    of = np.zeros((ny, len(elements)))
    for i, sp in enumerate(specs):
        cam = (sp.ca[0] @ T) @ minv
        ox[i, :nq] = sp.cx[0] @ T - cam @ Kr
        ox[i, nq:] = sp.cv[0] @ T - cam @ Cr
        ou[i] = sp.du[0] + cam @ Br
        ov[i] = sp.dv[0] + cam @ Ar
        of[i] = cam @ g.T
    return red, T, g[None], (ox, ou, ov, of)


def sensor_model(model: VehicleModel, elements: tuple[str, ...], outputs: list[str], *,
                 dt_s: float, n_sub: int, speed_m_s: float, road: str = "iso_b",
                 rate_pole_hz: float = 20.0, height_pole_hz: float = 0.05
                 ) -> list[SensorModel]:
    """Per configuration, the lifted estimator model (module docstring) for the sensor
    outputs ``outputs`` (model output names: accelerations, element strokes and rates),
    on the condensed model (the rigid joints' penalty-spring coordinates eliminated,
    X = T q: the accelerometers would otherwise read the 1.6e12 N/m springs directly and
    the filter's Riccati equation is too ill-conditioned to solve).

    Raises ValueError for a bad speed or pole, or an output the model does not have.
    """
    if not (np.isfinite(speed_m_s) and speed_m_s > 0):
        raise ValueError(f"speed_m_s must be finite and > 0 m/s, got {speed_m_s!r}")
    for name, v in (("rate_pole_hz", rate_pole_hz), ("height_pole_hz", height_pole_hz)):
        if not (np.isfinite(v) and v > 0):
            raise ValueError(f"{name} must be finite and > 0 Hz, got {v!r}")
    psd = road_psd(road)
    s_rate = 4.0 * np.pi**2 * psd.c_sp * speed_m_s  # one-sided PSD of the road velocity
    lam = 2.0 * np.pi * rate_pole_hz
    dt_c = n_sub * dt_s
    a_r = float(np.exp(-lam * dt_c))
    a_u = float(np.exp(-2.0 * np.pi * height_pole_hz * dt_c))
    var_r = s_rate * lam / 4.0
    m = len(elements)
    acc_names = [f[0] for f in _FILTERS]
    fs_hz = 1.0 / dt_s
    filt = [sos_state_space(discrete_weighting_sos(w, fs_hz)) for *_, w in _FILTERS]
    nz = [f[0].shape[0] for f in filt]
    out = []
    for b in range(model.n_batch):
        red, T, g, (ox_a, ou_a, ov_a, of_a) = _condensed(model, b, elements,
                                                         [*acc_names, *outputs])
        nq = T.shape[1]
        nx = 2 * nq
        dm = discretize(red, dt_s, g)
        n_e = nx + 2 * N_AXLES + sum(nz)
        iu = np.arange(nx, nx + N_AXLES)
        ir = np.arange(nx + N_AXLES, nx + 2 * N_AXLES)
        iz0 = nx + 2 * N_AXLES
        iz = [slice(iz0, iz0 + nz[0]), slice(iz0 + nz[0], n_e)]

        def umap(i: int, n_e: int = n_e, iu: Any = iu, ir: Any = ir) -> FloatArray:
            U = np.zeros((N_AXLES, n_e))  # road heights at physics sample i of the step
            U[np.arange(N_AXLES), iu] = 1.0
            U[np.arange(N_AXLES), ir] = i * dt_s
            return U

        R_map = np.zeros((N_AXLES, n_e))
        R_map[np.arange(N_AXLES), ir] = 1.0
        Xs = np.zeros((nx, n_e))
        Xs[:, :nx] = np.eye(nx)
        Xv = np.zeros((nx, m))
        Zs = []
        for k in range(2):
            z0 = np.zeros((nz[k], n_e))
            z0[:, iz[k]] = np.eye(nz[k])
            Zs.append(z0)
        Zv = [np.zeros((nz[k], m)) for k in range(2)]
        for i in range(n_sub):
            Xs = dm.phi[0] @ Xs + dm.b0[0] @ umap(i) + dm.b1[0] @ umap(i + 1)
            Xv = dm.phi[0] @ Xv + dm.gamma_f[0]
            for k, (Af, Bf, _Cf, _Df) in enumerate(filt):
                acc_s = ox_a[k] @ Xs + ou_a[k] @ umap(i + 1) + ov_a[k] @ R_map
                acc_v = ox_a[k] @ Xv + of_a[k]
                Zs[k] = Af @ Zs[k] + np.outer(Bf, acc_s)
                Zv[k] = Af @ Zv[k] + np.outer(Bf, acc_v)
        A = np.zeros((n_e, n_e))
        B = np.zeros((n_e, m))
        A[:nx], B[:nx] = Xs, Xv
        A[iu] = a_u * umap(n_sub)
        A[ir, ir] = a_r
        for k in range(2):
            A[iz[k]], B[iz[k]] = Zs[k], Zv[k]
        # the sensors at the step's last sample, as maps of the state after the step
        ny = len(outputs)
        C = np.zeros((ny, n_e))
        C[:, :nx] = ox_a[2:]
        C[:, iu] = ou_a[2:]
        C[:, ir] = ov_a[2:]
        G = np.zeros((n_e, N_AXLES))
        G[ir, np.arange(N_AXLES)] = 1.0
        out.append(SensorModel(A, B, C, of_a[2:].copy(), G,
                               np.full(N_AXLES, var_r * (1.0 - a_r**2)), sum(nz), T))
    return out


def kalman_gain(A: FloatArray, C: FloatArray, Qn: FloatArray, Rn: FloatArray,
                scale: FloatArray | None = None) -> tuple[FloatArray, FloatArray]:
    """Steady-state Kalman filter of x⁺ = A x + w (Cov w = Qn), y = C x + v (Cov v = Rn):
    the prior (predicted) error covariance P from the filter's discrete algebraic Riccati
    equation (``scipy.linalg.solve_discrete_are(Aᵀ, Cᵀ, Qn, Rn)``, the structured doubling
    algorithm :func:`~ride_env_agents.iso_lqr.dare_doubling` where ordqz fails on the stiff
    problem) and the correction gain M = P Cᵀ (C P Cᵀ + Rn)⁻¹ (x̂ = x̂⁻ + M (y − C x̂⁻)).
    The predictor-form gain of ``control.dlqe`` is A M.

    ``scale`` (n,) balances the problem (x = scale·x̃, the measurements per their noise).
    Raises ValueError if the Riccati equation has no stabilising solution.
    """
    n = A.shape[0]
    t = np.ones(n) if scale is None else np.asarray(scale, dtype=float)
    sr = np.sqrt(np.diag(Rn))
    At = A * (t[None, :] / t[:, None])
    Ct = C * (t[None, :] / sr[:, None])
    Qt = Qn / np.outer(t, t)
    Rt = Rn / np.outer(sr, sr)
    Qt = 0.5 * (Qt + Qt.T)
    Pt = None
    try:
        Pt = linalg.solve_discrete_are(At.T, Ct.T, Qt, Rt)
    except (np.linalg.LinAlgError, ValueError):
        Pt = None

    def radius(P: FloatArray) -> float:
        M = np.linalg.solve(Ct @ P @ Ct.T + Rt, Ct @ P).T
        return float(np.abs(np.linalg.eigvals((np.eye(n) - M @ Ct) @ At)).max())

    if Pt is None or not np.all(np.isfinite(Pt)) or radius(Pt) >= 1.0:
        try:
            Pt = dare_doubling(At.T, Ct.T, Qt, Rt)
        except (np.linalg.LinAlgError, ValueError) as exc:
            raise ValueError(f"the Kalman filter's Riccati equation has no solution: "
                             f"{exc}") from exc
    Pt = 0.5 * (Pt + Pt.T)
    rad = radius(Pt)
    if not rad < 1.0:
        raise ValueError(f"the Kalman filter is not stable (spectral radius {rad:.6f})")
    P = Pt * np.outer(t, t)
    M = np.linalg.solve(C @ P @ C.T + Rn, C @ P).T
    if not np.all(np.isfinite(M)):
        raise ValueError("the Kalman gain is not finite")
    return P, M


#: How the filter starts an episode (:class:`LQGISO`, ``filter_start``).
FILTER_STARTS = ("steady", "stationary")
#: Control steps of time-varying gains after a ``stationary`` start (4 s at 100 Hz; by
#: then they are within 1e-4 of the steady state, ``tests/test_lqg.py``).
START_STEPS = 400


def process_noise(sm: SensorModel, model_noise_m_s: float) -> FloatArray:
    """The filter's process-noise covariance (n_e, n_e): the road-rate noise through G,
    plus white accelerations of ``model_noise_m_s`` (per control step) on every velocity
    state, its allowance for model error."""
    Qn = sm.G @ np.diag(sm.Qw) @ sm.G.T
    nq = sm.T.shape[1]
    Qn[nq:sm.n_x, nq:sm.n_x] += np.eye(nq) * model_noise_m_s**2
    return Qn


def start_gains(sm: SensorModel, Qn: FloatArray, Rn: FloatArray,
                steps: int = START_STEPS) -> FloatArray:
    """The time-varying Kalman correction gains (steps, n_e, n_y) of a filter that starts
    from a zero estimate with the model's stationary state covariance P₀ (P₀ = A P₀ Aᵀ +
    Qn, ``scipy.linalg.solve_discrete_lyapunov``; the prior of a vehicle already driving
    on the road): M_k = P_k Cᵀ (C P_k Cᵀ + Rn)⁻¹, P_{k+1} = A (I − M_k C) P_k Aᵀ + Qn."""
    t = sm.scale
    At = sm.A * (t[None, :] / t[:, None])
    Qt = 0.5 * (Qn + Qn.T) / np.outer(t, t)
    P = linalg.solve_discrete_lyapunov(At, Qt) * np.outer(t, t)
    C = sm.C
    out = np.empty((int(steps), sm.n_e, C.shape[0]))
    for k in range(int(steps)):
        M = np.linalg.solve(C @ P @ C.T + Rn, C @ P).T
        out[k] = M
        Pc = P - M @ (C @ P)
        P = sm.A @ Pc @ sm.A.T + Qn
        P = 0.5 * (P + P.T)
    return out


def _sensor_rows(core: RideBatch) -> tuple[list[int], list[str]]:
    """Observation indices and model output names of the sensors the filter reads."""
    idx, outs = [], []
    for i, r in enumerate(core.obs_table):
        if not r.noisy:
            continue
        name = r.name
        if name in ("driver_vertical_acc", "zc_acc", "driver_longitudinal_acc", "zt_acc",
                    *_AXLE_ACC, *_AXLE_STROKE) or name.endswith(("_stroke", "_stroke_rate")):
            idx.append(i)
            outs.append(name)
    return idx, outs


#: Where the law takes the stroke rate Δ̇ of c = c_nom − v Δ̇/Δ̇² (and of the known damper
#: force): ``measured`` (the stroke-rate sensor, 0.023 m/s noise) or ``estimate`` (the
#: filter's, C_Δ̇ x̂: the predicted rate in the innovation's feedthrough, the corrected one
#: for the command and the next prediction).
RATE_SOURCES = ("measured", "estimate")

#: The vehicles the law can be designed on: ``nominal`` (the design core it is given: the
#: benchmark's nominal vehicle) or ``fleet_train_mean`` (every fleet parameter at its mean
#: over the **training** fleet ``fleet_train`` of the task's vehicle: the fleet's centre,
#: which a manufacturer knows from its own vehicles; never a held-out vehicle).
DESIGN_VEHICLES = ("nominal", "fleet_train_mean")


def fleet_centre(task: Any, fleet: str = "fleet_train") -> tuple[tuple[str, float], ...]:
    """The mean of every drawn parameter over a named fleet of the task's vehicle (its
    config and overrides), as override pairs (the config files' units)."""
    from ride_env.fleet import named_fleet

    f = named_fleet(fleet, task.config, task.overrides)
    keys = sorted(dict(f.vehicles[0]))
    return tuple((k, float(np.mean([dict(v)[k] for v in f.vehicles]))) for k in keys)


def design_core(core: RideBatch, design_vehicle: str) -> RideBatch:
    """A core of the same task on the design vehicle (:data:`DESIGN_VEHICLES`), never
    reset or stepped; cached per process."""
    from ride_env.envs.tasks import make_task

    if design_vehicle == "nominal":
        return core
    if design_vehicle != "fleet_train_mean":
        raise ValueError(f"design_vehicle must be one of {', '.join(DESIGN_VEHICLES)}, got "
                         f"{design_vehicle!r}")
    task = make_task(core.task, vehicles=())
    centre = fleet_centre(task)
    t = make_task(task, overrides=tuple(task.overrides) + centre)
    return _design_cached(("design_core", t), lambda: RideBatch(t, 1))


_CACHE: dict[Any, Any] = {}
_CACHE_MAX = 32


def _design_cached(key: Any, builder: Callable[[], Any]) -> Any:
    """``builder()``, once per key and process (designs of the same vehicle and weights)."""
    if key not in _CACHE:
        if len(_CACHE) >= _CACHE_MAX:
            _CACHE.pop(next(iter(_CACHE)))
        _CACHE[key] = builder()
    return _CACHE[key]


def _model_key(model: VehicleModel) -> bytes:
    return b"".join(np.ascontiguousarray(a).tobytes() for a in (model.M, model.C, model.K,
                                                                  model.Ar, model.Br))


class LQGISO(ClassicalController):
    """The ISO LQR on a steady-state Kalman-filter estimate from the sensors (module
    docstring). Reads the version-1 **sensor** observation (``full_state=False``,
    ``observation_version=1``). Stateful: the estimate per environment (:meth:`reset`).

    Args:
        rho, w_x, q_stroke, road_pole_hz, q_stroke_gain, severity_tau_s: the ISO LQR's
            weights (:class:`~ride_env_agents.iso_lqr.ClippedISOLQR`).
        road: the ISO 8608 / Wong road whose roughness sets the filter's road-rate noise.
        rate_pole_hz: pole of the road-rate model (Hz, > 0).
        noise_floor: floor of every sensor's noise (fraction of the entry's scale, > 0):
            the filter's allowance for model error.
        model_noise_m_s: the filter's process noise on every velocity state per control
            step (m/s or rad/s, >= 0): its allowance for model error (other vehicles).
        end_stop: end-stop control (:func:`~ride_env_agents.classical.end_stop_override`):
            c_max where the measured stroke is beyond this fraction of the usable stroke
            and moving outwards (0: off).
        design_speed_m_s: the speed of the filter's road model (m/s; None: the middle of
            the task's speed range).
        rate_source: the stroke rate of the command, ``measured`` or ``estimate``
            (:data:`RATE_SOURCES`).
        usage_gain, usage_power, usage_tau_s: the stroke-usage schedule of the stroke
            weight (gain >= 0, 0: off; power >= 1; time constant (s) > 0; module docstring).
        design_vehicle: ``nominal`` (the core's) or ``fleet_train_mean``
            (:data:`DESIGN_VEHICLES`).
        end_stop_horizon_s: prediction horizon of the end-stop control (s, >= 0; 0: the
            measured stroke itself).
        filter_start: how the filter starts an episode (:data:`FILTER_STARTS`): ``steady``
            (a zero estimate corrected with the steady-state gain from the first step) or
            ``stationary`` (a zero estimate whose error covariance is the model's own
            stationary state covariance, corrected with the time-varying Kalman gains of
            that start until they reach the steady state).
    """

    name: ClassVar[str] = "lqg_iso"
    needs_state: ClassVar[bool] = False
    observation_version: ClassVar[int] = 1
    _Q_GRID = 13

    def __init__(self, core: RideBatch, rho: float = 0.1, w_x: float = 1.0,
                 q_stroke: ArrayLike = 0.1, road_pole_hz: float = 0.05,
                 q_stroke_gain: float = 0.0, severity_tau_s: float = 2.0,
                 road: str = "iso_b", rate_pole_hz: float = 5.0, noise_floor: float = 0.005,
                 model_noise_m_s: float = 3e-3, design_speed_m_s: float | None = None,
                 end_stop: float = 0.0, rate_source: str = "measured",
                 usage_gain: float = 0.0, usage_tau_s: float = 2.0, usage_power: float = 1.0,
                 design_vehicle: str = "nominal", end_stop_horizon_s: float = 0.0,
                 filter_start: str = "steady") -> None:
        task = core.task
        if task.observation_version < 1 or task.full_state:
            raise ValueError(f"{type(self).__name__} reads the version-1 sensor observation: "
                             f"make the env with full_state=False and observation_version=1 "
                             f"(task {task.name!r} has full_state={task.full_state}, "
                             f"observation_version={task.observation_version})")
        super().__init__(core)
        set_iso_weights(self, rho, w_x, q_stroke, road_pole_hz, q_stroke_gain, severity_tau_s)
        self.usage_gain, self.usage_tau_s = float(usage_gain), float(usage_tau_s)
        if not (np.isfinite(self.usage_gain) and self.usage_gain >= 0):
            raise ValueError(f"usage_gain must be finite and >= 0 (0: off), got {usage_gain!r}")
        if not (np.isfinite(self.usage_tau_s) and self.usage_tau_s > 0):
            raise ValueError(f"usage_tau_s must be finite and > 0 s, got {usage_tau_s!r}")
        self.usage_power = float(usage_power)
        if not (np.isfinite(self.usage_power) and self.usage_power >= 1):
            raise ValueError(f"usage_power must be finite and >= 1, got {usage_power!r}")
        if self.usage_gain > 0 and self._factors is None:  # scheduled on the usage alone
            self._factors = np.geomspace(1.0, 1e3, self._Q_GRID)
            self.adaptive = True
        if filter_start not in FILTER_STARTS:
            raise ValueError(f"filter_start must be one of {', '.join(FILTER_STARTS)}, got "
                             f"{filter_start!r}")
        self.filter_start = str(filter_start)
        if design_vehicle not in DESIGN_VEHICLES:
            raise ValueError(f"design_vehicle must be one of {', '.join(DESIGN_VEHICLES)}, "
                             f"got {design_vehicle!r}")
        self.design_vehicle = str(design_vehicle)
        self.road, self.rate_pole_hz = str(road), float(rate_pole_hz)
        self.noise_floor = float(noise_floor)
        self.model_noise_m_s = float(model_noise_m_s)
        if not (np.isfinite(self.model_noise_m_s) and self.model_noise_m_s >= 0):
            raise ValueError(f"model_noise_m_s must be finite and >= 0, got {model_noise_m_s!r}")
        if not (np.isfinite(self.noise_floor) and self.noise_floor > 0):
            raise ValueError(f"noise_floor must be finite and > 0, got {noise_floor!r}")
        lo, hi = task.speed_range_m_s
        self.design_speed_m_s = (0.5 * (lo + hi) if design_speed_m_s is None
                                 else float(design_speed_m_s))
        limit = np.array([d.stroke_limit_m for d in task.dampers])
        self._obs_idx, outs = _sensor_rows(core)
        scales = np.array([r.scale for r in core.obs_table])
        self._scale = scales[self._obs_idx]
        names = [r.name for r in core.obs_table]
        self._i_rate = np.array([names.index(f"{e}_stroke_rate") for e in self.elements])
        self._rate_scale = scales[self._i_rate]
        if rate_source not in RATE_SOURCES:
            raise ValueError(f"rate_source must be one of {', '.join(RATE_SOURCES)}, got "
                             f"{rate_source!r}")
        self.rate_source = str(rate_source)
        # the stroke-rate entries' rows among the filter's measurements
        self._j_rate = np.array([self._obs_idx.index(int(i)) for i in self._i_rate])
        self._i_stroke = np.array([names.index(f"{e}_stroke") for e in self.elements])
        self._stroke_scale = scales[self._i_stroke]
        self._limit = limit
        self.end_stop = float(end_stop)
        self.end_stop_horizon_s = float(end_stop_horizon_s)
        if not (np.isfinite(self.end_stop_horizon_s) and self.end_stop_horizon_s >= 0):
            raise ValueError(f"end_stop_horizon_s must be finite and >= 0 s, got "
                             f"{end_stop_horizon_s!r}")
        if not (np.isfinite(self.end_stop) and 0.0 <= self.end_stop < 1.0):
            raise ValueError(f"end_stop must be in [0, 1) (0: off), got {end_stop!r}")
        noise = np.asarray(getattr(core, "_noise_scale", np.zeros(len(scales))), dtype=float)
        sigma = np.maximum(noise[self._obs_idx], self.noise_floor) * self._scale
        design = core if self.design_vehicle == "nominal" else design_core(
            core, self.design_vehicle)
        model = design.model
        mkey = (_model_key(model), self.elements, tuple(outs), core.dt_s, task.steps_per_action)

        def build_gain() -> tuple[FloatArray, list[dict[str, Any]]]:
            problems: list[dict[str, Any]] = []
            K = iso_lqr_design(model, self.elements, self.c_max, limit, dt_s=core.dt_s,
                               n_sub=task.steps_per_action, rho=self.rho, w_x=self.w_x,
                               q_stroke=self.q_stroke, stroke_factors=self._factors,
                               road_pole_hz=self.road_pole_hz, slow_state=True,
                               problems=problems)
            return K, problems

        def build_filter() -> tuple[list[SensorModel], list[FloatArray], list[FloatArray]]:
            sms = sensor_model(model, self.elements, outs, dt_s=core.dt_s,
                               n_sub=task.steps_per_action, speed_m_s=self.design_speed_m_s,
                               road=self.road, rate_pole_hz=self.rate_pole_hz)
            Ps, Ms = [], []
            for sm in sms:
                Qn = process_noise(sm, self.model_noise_m_s)
                P, M = kalman_gain(sm.A, sm.C, Qn, np.diag(sigma**2), scale=sm.scale)
                Ps.append(P)
                Ms.append(M)
            return sms, Ps, Ms

        #: the gain and the lifted problems it solved (``iso_lqr_design(problems=...)``:
        #: per config and stroke-weight factor, for laws that plan on the same cost)
        self.gain, self.problems = _design_cached(
            ("gain", mkey, self.c_max.tobytes(), limit.tobytes(), self.rho, self.w_x,
             self.q_stroke.tobytes(), self.road_pole_hz, self.adaptive), build_gain)
        self.models, self.prior_cov, self.kalman = _design_cached(
            ("filter", mkey, self.design_speed_m_s, self.road, self.rate_pole_hz,
             sigma.tobytes(), self.model_noise_m_s), build_filter)
        self._M_start: FloatArray | None = None
        if self.filter_start == "stationary":
            self._M_start = _design_cached(
                ("filter_start", mkey, self.design_speed_m_s, self.road, self.rate_pole_hz,
                 sigma.tobytes(), self.model_noise_m_s),
                lambda: np.stack([start_gains(sm, process_noise(sm, self.model_noise_m_s),
                                              np.diag(sigma**2)) for sm in self.models]))
        self._i_r1 = self.models[0].i_r.start
        # the ISO LQR's gain on the estimator's state: K S (per config [and factor])
        smap = np.stack([sm.state_map() for sm in self.models])
        self._Ke = np.einsum("b...aj,bje->b...ae", self.gain, smap)
        self._smap = smap
        self._ci: NDArray[np.intp] | None = None
        self.c_nom = np.asarray(design.c_passive, dtype=float)
        self._decay = float(np.exp(-1.0 / (self.control_hz * self.severity_tau_s)))
        self._usage_decay = float(np.exp(-1.0 / (self.control_hz * self.usage_tau_s)))
        self._use: FloatArray | None = None
        self._A = np.stack([sm.A for sm in self.models])
        self._B = np.stack([sm.B for sm in self.models])
        self._C = np.stack([sm.C for sm in self.models])
        self._D = np.stack([sm.D for sm in self.models])
        self._M = np.stack(self.kalman)
        self._xhat: FloatArray | None = None
        self._c_prev: FloatArray | None = None
        self._rate_prev: FloatArray | None = None
        self._fresh: NDArray[np.bool_] | None = None
        self._var: FloatArray | None = None
        self._age = np.zeros(0, dtype=np.intp)  # control steps since each member's start

    def reset(self, mask: ArrayLike | None = None) -> None:
        if mask is None or self._xhat is None:
            self._xhat = None
            self._var = None
            self._use = None
            return
        m = np.asarray(mask, dtype=bool).reshape(-1)
        assert self._fresh is not None and self._var is not None and self._use is not None
        self._fresh[m] = True
        self._age[m] = 0
        self._var[m] = np.nan
        self._use[m] = np.nan

    def _ensure(self, n: int) -> None:
        if self._xhat is None or self._xhat.shape[0] != n:
            self._xhat = np.zeros((n, self._A.shape[1]))
            self._c_prev = np.zeros((n, self.n_act))
            self._rate_prev = np.zeros((n, self.n_act))
            self._fresh = np.ones(n, dtype=bool)
            self._age = np.zeros(n, dtype=np.intp)
            self._var = np.full(n, np.nan)
            self._use = np.full(n, np.nan)

    def estimate(self, obs: ArrayLike, config_index: ArrayLike | None = None
                 ) -> tuple[FloatArray, FloatArray, NDArray[np.intp]]:
        """Update the estimate with the observations; returns (ê (n, n_e), measured stroke
        rates (n, n_act) (m/s), config index)."""
        o = self._check_obs(obs)
        n = o.shape[0]
        self._ensure(n)
        assert (self._xhat is not None and self._c_prev is not None
                and self._rate_prev is not None and self._fresh is not None)
        if config_index is None:
            config_index = self.core.config_index if self.core.n == n else np.zeros(n, int)
        ci = np.asarray(config_index, dtype=np.intp).reshape(n) % self._A.shape[0]
        y = o[:, self._obs_idx] * self._scale
        rate = o[:, self._i_rate] * self._rate_scale
        fresh = self._fresh
        c_nom = self.c_nom[ci]
        # prediction with the force the dampers produced over the last step
        v_prev = -(self._c_prev - c_nom) * self._rate_prev
        v_prev[fresh] = 0.0
        xp = (np.einsum("nij,nj->ni", self._A[ci], self._xhat)
              + np.einsum("nij,nj->ni", self._B[ci], v_prev))
        xp[fresh] = 0.0
        c_rate = self._C[ci][:, self._j_rate]  # (n, n_act, n_e): the stroke rates' maps
        if self.rate_source == "estimate":  # the predicted stroke rate at the sample
            rate_now = np.einsum("naj,nj->na", c_rate, xp)
            rate_now[fresh] = rate[fresh]
        else:
            rate_now = rate
        # the extra force at the sample: last command, the (measured or predicted) rate
        v_now = -(self._c_prev - c_nom) * rate_now
        v_now[fresh] = 0.0
        innov = y - np.einsum("nij,nj->ni", self._C[ci], xp) - np.einsum(
            "nij,nj->ni", self._D[ci], v_now)
        M = self._M[ci]
        if self._M_start is not None:  # the time-varying gains of the stationary start
            early = self._age < self._M_start.shape[1]
            if early.any():
                M = M.copy()
                M[early] = self._M_start[ci[early], self._age[early]]
        self._age = self._age + 1
        self._xhat = xp + np.einsum("nij,nj->ni", M, innov)
        if self.rate_source == "estimate":  # the filtered stroke rate (m/s)
            rate = np.einsum("naj,nj->na", c_rate, self._xhat)
        self._ci = ci
        self._fresh = np.zeros(n, dtype=bool)
        self._rate_prev = rate
        #: the stroke rates (n, n_act) (m/s) of the last update: the sensor's or the
        #: filter's (``rate_source``)
        self.last_stroke_rate = rate
        return self._xhat, rate, ci

    def vehicle_state(self) -> FloatArray:
        """The estimate of the vehicle state x = [X, Ẋ] (n, 30) after the last call (m, rad,
        m/s, rad/s; zeros before any call)."""
        if self._xhat is None:
            return np.zeros((self.core.n, N_STATES))
        ci = np.zeros(self._xhat.shape[0], dtype=np.intp)
        if self._ci is not None:
            ci = self._ci
        S = self._smap[ci][:, :N_STATES]
        return np.einsum("nje,ne->nj", S, self._xhat)

    def _gain_index(self, xhat: FloatArray, stroke_m: FloatArray) -> NDArray[np.intp]:
        """Per member, the gain of the scheduled stroke-weight factor: (1 + q_stroke_gain ·
        (σ_u̇ / 0.1 m/s)²) · (1 + usage_gain · (ū²)^usage_power), σ_u̇² the running mean of
        the estimated road rate² under axle 1, ū² that of the largest measured
        (Δ_j / Δmax_j)² (over ``usage_tau_s``); nearest on the log grid of factors."""
        assert self._factors is not None and self._var is not None and self._use is not None
        r2 = xhat[:, self._i_r1] ** 2
        fresh = np.isnan(self._var)
        self._var = np.where(fresh, r2, self._decay * self._var + (1.0 - self._decay) * r2)
        f = 1.0 + self.q_stroke_gain * self._var / _SEVERITY_REF_M_S**2
        if self.usage_gain > 0:
            u2 = np.max((stroke_m / self._limit) ** 2, axis=1)
            a = self._usage_decay
            self._use = np.where(np.isnan(self._use), u2, a * self._use + (1.0 - a) * u2)
            f = f * (1.0 + self.usage_gain * self._use ** self.usage_power)
        step = np.log(self._factors[1] / self._factors[0])
        k = np.rint(np.log(f / self._factors[0]) / step)
        return np.clip(k, 0, self._factors.size - 1).astype(np.intp)

    def coefficients(self, obs: ArrayLike, config_index: ArrayLike | None = None) -> FloatArray:
        xhat, rate, ci = self.estimate(obs, config_index)
        o = self._check_obs(obs)
        stroke = o[:, self._i_stroke] * self._stroke_scale
        K = (self._Ke[ci] if not self.adaptive
             else self._Ke[ci, self._gain_index(xhat, stroke)])
        v = -np.einsum("naj,nj->na", K, xhat)
        c = self.c_nom[ci] - v * rate / np.maximum(rate * rate, _EPS_V * _EPS_V)
        c = end_stop_override(c, stroke, rate, self._limit, self.end_stop, self.c_max,
                              self.end_stop_horizon_s)
        assert self._c_prev is not None
        self._c_prev = np.clip(c, self.c_min, self.c_max)
        return c

    def params(self) -> dict[str, Any]:
        p: dict[str, Any] = {"rho": self.rho, "w_x": self.w_x,
                             "q_stroke": self.q_stroke.tolist(),
                             "road_pole_hz": self.road_pole_hz, "road": self.road,
                             "rate_pole_hz": self.rate_pole_hz, "noise_floor": self.noise_floor,
                             "model_noise_m_s": self.model_noise_m_s,
                             "end_stop": self.end_stop,
                             "design_speed_m_s": self.design_speed_m_s}
        if self.rate_source != "measured":
            p["rate_source"] = self.rate_source
        if self.usage_gain > 0:
            p.update(usage_gain=self.usage_gain, usage_tau_s=self.usage_tau_s,
                     usage_power=self.usage_power)
        if self.design_vehicle != "nominal":
            p["design_vehicle"] = self.design_vehicle
        if self.end_stop_horizon_s > 0:
            p["end_stop_horizon_s"] = self.end_stop_horizon_s
        if self.filter_start != "steady":
            p["filter_start"] = self.filter_start
        if self.adaptive:
            p.update(q_stroke_gain=self.q_stroke_gain, severity_tau_s=self.severity_tau_s)
        return p


class AdaptiveLQGISO(LQGISO):
    """:class:`LQGISO` with the road-severity adaptation of the stroke weight on
    (``q_stroke_gain`` > 0), the severity from the filter's road-rate estimate under axle 1."""

    name: ClassVar[str] = "adaptive_lqg_iso"

    def __init__(self, core: RideBatch, rho: float = 0.03, w_x: float = 1.0,
                 q_stroke: ArrayLike = 0.05, road_pole_hz: float = 0.1,
                 q_stroke_gain: float = 0.3, severity_tau_s: float = 2.0,
                 road: str = "iso_b", rate_pole_hz: float = 5.0, noise_floor: float = 0.005,
                 model_noise_m_s: float = 3e-3, design_speed_m_s: float | None = None,
                 end_stop: float = 0.0, rate_source: str = "measured",
                 usage_gain: float = 0.0, usage_tau_s: float = 2.0, usage_power: float = 1.0,
                 design_vehicle: str = "nominal", end_stop_horizon_s: float = 0.0,
                 filter_start: str = "steady") -> None:
        if not (np.isfinite(q_stroke_gain) and q_stroke_gain > 0):
            raise ValueError(f"q_stroke_gain must be finite and > 0 for the adaptive law "
                             f"(0 is lqg_iso), got {q_stroke_gain!r}")
        super().__init__(core, rho=rho, w_x=w_x, q_stroke=q_stroke, road_pole_hz=road_pole_hz,
                         q_stroke_gain=q_stroke_gain, severity_tau_s=severity_tau_s, road=road,
                         rate_pole_hz=rate_pole_hz, noise_floor=noise_floor,
                         model_noise_m_s=model_noise_m_s, design_speed_m_s=design_speed_m_s,
                         end_stop=end_stop, rate_source=rate_source, usage_gain=usage_gain,
                         usage_tau_s=usage_tau_s, usage_power=usage_power,
                         design_vehicle=design_vehicle, end_stop_horizon_s=end_stop_horizon_s,
                         filter_start=filter_start)



class FleetLQGISO(AdaptiveLQGISO):
    """:class:`AdaptiveLQGISO` built for the fleet (issue 21, part 3; the family
    ``fleet_lqg_iso``): designed on the training fleet's centre
    (``design_vehicle="fleet_train_mean"``), the filter's stroke rate in the command
    (``rate_source="estimate"``) and the stroke weight scheduled on the measured stroke
    usage as well as on the road severity (``usage_gain`` > 0). Only the defaults differ;
    ``adaptive_lqg_iso`` keeps its own (nominal design, measured rate, no usage schedule)."""

    name: ClassVar[str] = "fleet_lqg_iso"

    def __init__(self, core: RideBatch, rho: float = 0.001, w_x: float = 1.0,
                 q_stroke: ArrayLike = 0.05, road_pole_hz: float = 0.02,
                 q_stroke_gain: float = 0.3, severity_tau_s: float = 2.0,
                 road: str = "iso_b", rate_pole_hz: float = 5.0, noise_floor: float = 0.005,
                 model_noise_m_s: float = 3e-3, design_speed_m_s: float | None = None,
                 end_stop: float = 0.0, rate_source: str = "estimate",
                 usage_gain: float = 1500.0, usage_tau_s: float = 2.0, usage_power: float = 3.0,
                 design_vehicle: str = "fleet_train_mean", end_stop_horizon_s: float = 0.0,
                 filter_start: str = "steady") -> None:
        super().__init__(core, rho=rho, w_x=w_x, q_stroke=q_stroke, road_pole_hz=road_pole_hz,
                         q_stroke_gain=q_stroke_gain, severity_tau_s=severity_tau_s, road=road,
                         rate_pole_hz=rate_pole_hz, noise_floor=noise_floor,
                         model_noise_m_s=model_noise_m_s, design_speed_m_s=design_speed_m_s,
                         end_stop=end_stop, rate_source=rate_source, usage_gain=usage_gain,
                         usage_tau_s=usage_tau_s, usage_power=usage_power,
                         design_vehicle=design_vehicle, end_stop_horizon_s=end_stop_horizon_s,
                         filter_start=filter_start)
