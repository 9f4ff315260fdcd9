"""Clipped-optimal LQR on the ISO-weighted cost, designed in discrete time at the action rate.

:class:`ClippedISOLQR` differs from :class:`ride_env_agents.lqr.ClippedLQR` (continuous design on
unweighted accelerations, vehicle state only) in what it optimises and what it knows:

* **the reward's own cost**: the driver's ISO 2631-1 Wk (vertical) and Wd (longitudinal)
  weighted accelerations, sample by sample at the physics rate, exactly as the env's
  comfort reward sums them over a control step (the discrete Wk/Wd filters of the
  simulator are part of the design model, their states part of its state);
* **the road under each axle**: the road heights are states of the design model
  (first-order Gauss–Markov, u̇ = −2π f_r u + w, a white road velocity for f_r → 0, which is
  the ISO 8608 displacement PSD ∝ n⁻²), so the law has feedforward from the road;
* **discrete time at the action rate**: the force is held over the control step (10
  physics steps), the design model is the simulator's own exact discretisation
  (:func:`ride_env.sim.discretize`) lifted over the step, and the cost is the sum over the
  step's physics samples (the "lifted" LQR of a sampled-data system).

Design model per trailer load, at the physics step dt (one step i → i + 1)::

    s = [x (30), u (5), z_Wk, z_Wd]          x = [X, Ẋ], u road heights, z filter states
    u_{i+1} = a u_i,                          a = exp(−2π f_r dt)
    x_{i+1} = Φ x_i + B0 u_i + B1 u_{i+1} + Γ_f v
    â_{i+1} = O_x x_{i+1} + O_u u_{i+1} + O_v u̇_{i+1} + O_f v   (driver accelerations)
    y_{i+1} = Wk/Wd cascade (direct form II transposed, the simulator's SOS) of â_{i+1}

with v the **extra** damper force along each controlled element (v = −(c − c_nom)·Δ̇, so
v = 0 is the passive vehicle, exactly as the simulator's semi-active force), held over the
control step. Lifting the ``n_sub`` physics steps of a control step gives s⁺ = A s + B v
and the stage cost

    Σ_{i=1..n_sub} [y_z,i² + w_x y_x,i² + q_s Σ_j (Δ_j,i/Δmax_j)²] / n_sub + ρ Σ_j (v_j/f_ref_j)²

(f_ref_j = c_max_j · 0.1 m/s), quadratic in (s, v) with a cross term; the gain is the
discrete algebraic Riccati solution (``scipy.linalg.solve_discrete_are``). The commanded
coefficient is what produces the optimal extra force at the current stroke rate,

    c_j = clip(c_nom,j − v_j Δ̇_j / max(Δ̇_j², ε²), c_min,j, c_max,j),

so a desired force that would need pushing is clipped to c_min (semi-active). The damper
lag is not in the design model (its coefficient follows the command within ~τ).

Optional **road-severity adaptation** (``q_stroke_gain`` > 0): the stroke weight is
scheduled on a causal estimate of the road severity, the running RMS of the road height
rate under axle 1 (an exponential mean over ``severity_tau_s``), q_s = q_stroke ·
(1 + q_stroke_gain · (σ_u̇ / 0.1 m/s)²); gains are precomputed on a grid of q_s and
taken nearest on a log grid of factors 1 … 1000. This controller is then stateful (it keeps σ_u̇).

**Rigid joints** (issue 21): the cab mounts without suspension and the conventional fifth
wheel are penalty springs of 1.6e12 N/m in the model. A gain designed on the full model has
components of up to 6e7 N/m along their deflections, and a vehicle whose stations differ
from the design's (the fifth wheel slid, another frame CG) shows the nominal model a
phantom penalty deflection of a fraction of a millimetre: the law answered it with forces
that made the seat worse than passive. By default (``slow_state=True``) the gain's state
block is therefore restricted to the slow subspace of the rigid joints, K_x P
(:func:`slow_projection`, static condensation of the penalty-spring coordinates): the same
law on the nominal vehicle (identical a_wz to four digits), no phantom on the others. The
analysis is in :mod:`ride_env_agents.lqg` and ``docs/BENCHMARKS.md`` ("Issue 21: why the
full-state laws broke").

The controller reads the version-1 full-state observation (``observation_version=1``,
``full_state=True``): the vehicle state, the road under each axle and the driver's ISO
filter states. Families (``ride_env_agents.tuning``): ``clipped_iso_lqr`` (:class:`ClippedISOLQR`,
stateless), ``adaptive_iso_lqr`` (:class:`AdaptiveISOLQR`, the severity adaptation on)
and ``preview_iso_lqr`` (:class:`PreviewISOLQR`: on the preview tasks, the road preview
points ahead of axle 1 are states of the design model too).
"""

from __future__ import annotations

from typing import Any, ClassVar

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy import linalg

from ride_env.envs.core import STATE_SCALES, RideBatch
from ride_env.iso2631 import discrete_weighting_sos, sos_state_space
from ride_env.model import IDX, N_AXLES, N_DOF, VehicleModel
from ride_env.sim.discretize import N_STATES, discretize, output_matrices
from ride_env_agents.classical import _EPS_V, ClassicalController

__all__ = ["PENALTY_K_MIN_N_PER_M", "AdaptiveISOLQR", "ClippedISOLQR", "PreviewISOLQR",
           "condensation", "dare_doubling", "iso_lqr_design", "penalty_elements",
           "slow_projection"]

FloatArray = NDArray[np.float64]

F_REF_VELOCITY_M_S = 0.1  # f_ref = c_max · 0.1 m/s
_FILTERS = (("driver_vertical_acc", "driver_vertical_acc_wk", "Wk"),
            ("driver_longitudinal_acc", "driver_longitudinal_acc_wd", "Wd"))
_SEVERITY_REF_M_S = 0.1


def dare_doubling(A: FloatArray, B: FloatArray, Q: FloatArray, R: FloatArray,
                  N: FloatArray | None = None, *, tol: float = 1e-12, max_iter: int = 100
                  ) -> FloatArray:
    """Stabilising solution P of the discrete algebraic Riccati equation
    AᵀPA − P − (AᵀPB + N)(R + BᵀPB)⁻¹(BᵀPA + Nᵀ) + Q = 0 by the structured doubling
    algorithm (Chu, Fan, Lin 2005), after removing the cross term N. Raises ValueError if
    it does not converge."""
    n = A.shape[0]
    N = np.zeros((n, B.shape[1])) if N is None else N
    Ri = np.linalg.inv(R)
    Ak = A - B @ Ri @ N.T
    Gk = B @ Ri @ B.T
    Hk = Q - N @ Ri @ N.T
    Hk = 0.5 * (Hk + Hk.T)
    eye = np.eye(n)
    for _ in range(max_iter):
        W = np.linalg.solve((eye + Gk @ Hk).T, eye).T  # (I + G H)⁻¹
        AW = Ak @ W
        H_new = Hk + Ak.T @ Hk @ W @ Ak
        Gk = Gk + AW @ Gk @ Ak.T
        Ak = AW @ Ak
        Gk = 0.5 * (Gk + Gk.T)
        H_new = 0.5 * (H_new + H_new.T)
        done = np.linalg.norm(H_new - Hk) <= tol * max(1.0, np.linalg.norm(H_new))
        Hk = H_new
        if done:
            return Hk
    raise ValueError("the Riccati doubling iteration did not converge")


#: Springs at least this stiff are the model's penalty springs of "rigid" joints (the cab
#: mounts without suspension, the conventional fifth wheel: ``rigid.k_N_per_m``, 1.6e12 N/m);
#: the stiffest real spring of the vehicle configs is below 1e9 N/m.
PENALTY_K_MIN_N_PER_M = 1e10
#: Per element that can be rigid: the coordinates its constraint eliminates, in order of
#: preference (the upper body's heave, then its pitch).
_SLAVES: dict[str, tuple[str, ...]] = {
    "seat": ("zs",), "cab_front": ("zc", "thc"), "cab_rear": ("zc", "thc"),
    "engine": ("ze",), "fifth_wheel": ("ztlr", "thtlr")}


def penalty_elements(model: VehicleModel, b: int = 0) -> tuple[str, ...]:
    """The elements of configuration ``b`` whose spring is a penalty spring
    (k >= :data:`PENALTY_K_MIN_N_PER_M`): the model's rigid joints."""
    return tuple(e for e, el in model.elements.items()
                 if float(el.k_N_per_m[b]) >= PENALTY_K_MIN_N_PER_M)


def condensation(model: VehicleModel, b: int = 0) -> tuple[FloatArray, list[int]]:
    """Static condensation of the rigid joints of configuration ``b``: (T (15, n_q), masters)
    with X = T q on the constrained subspace, q the master coordinates (``masters``, indices
    into X). Each rigid joint r (:func:`penalty_elements`) eliminates one coordinate
    (:data:`_SLAVES`: the cab's heave for a rigid cab mount, the trailer's heave for the
    conventional fifth wheel), T = [I; −G_s⁻¹ G_m] (rows ordered back). T = I without rigid
    joints."""
    rigid = penalty_elements(model, b)
    slaves: list[int] = []
    for e in rigid:
        if e not in _SLAVES:
            raise ValueError(f"rigid element {e!r} has no coordinate to condense out")
        free = [IDX[c] for c in _SLAVES[e] if IDX[c] not in slaves]
        if not free:
            raise ValueError(f"rigid element {e!r}: its coordinates are already condensed out "
                             f"by another rigid joint")
        slaves.append(free[0])
    masters = [i for i in range(N_DOF) if i not in slaves]
    T = np.zeros((N_DOF, len(masters)))
    T[masters, np.arange(len(masters))] = 1.0
    if slaves:
        G = np.stack([np.asarray(model.elements[e].g[b], dtype=float) for e in rigid])
        T[slaves] = -np.linalg.solve(G[:, slaves], G[:, masters])
    return T, masters


def slow_projection(model: VehicleModel) -> FloatArray:
    """Per configuration, the projection P (n_config, 30, 30) of the state x = [X, Ẋ] onto
    the slow (constrained) subspace of the model's rigid joints: static condensation of the
    penalty-spring coordinates (:func:`condensation`), P = T S for X and Ẋ alike, S the
    selection of the master coordinates.

    Each rigid joint r ties its deflection g_r·X to ≈ 0 (1.6e12 N/m). A gain K P reads the
    masters only and never the penalty-spring deflections G_r X, which a vehicle with other
    stations (or any error in the rigid joints' lever arms) shifts by up to millimetres:
    through the nominal model's 1.6e12 N/m those read as 1e8–1e9 N (see the module
    docstring of :mod:`ride_env_agents.lqg`). Identity blocks for a configuration without
    rigid joints.
    """
    out = np.zeros((model.n_batch, N_STATES, N_STATES))
    for b in range(model.n_batch):
        T, masters = condensation(model, b)
        S = np.zeros((len(masters), N_DOF))
        S[np.arange(len(masters)), masters] = 1.0
        P = T @ S
        out[b, :N_DOF, :N_DOF] = P
        out[b, N_DOF:, N_DOF:] = P
    return out


def iso_lqr_design(model: VehicleModel, elements: tuple[str, ...], c_max_N_s_per_m: FloatArray,
                   stroke_limit_m: FloatArray, *, dt_s: float, n_sub: int, rho: float,
                   w_x: float = 1.0, q_stroke: ArrayLike = 0.0,
                   stroke_factors: ArrayLike | None = None,
                   road_pole_hz: float = 0.05, preview_steps: int = 0,
                   slow_state: bool = False, problems: list[dict[str, Any]] | None = None
                   ) -> FloatArray:
    """Gains K (n_config, [n_f,] n_act, n_s) of the lifted ISO-weighted LQR (module docstring):
    v = −K s with s = [x, u, z_Wk, z_Wd] and v the extra damper forces (N).

    With ``slow_state`` the gain's state block is restricted to the slow subspace of the
    rigid joints, K_x → K_x P (:func:`slow_projection`): the law reads no penalty-spring
    deflection (the fix of the full-state laws on vehicles with other stations).

    With ``preview_steps`` = n > 0 the state also holds the road under axle 1 at 1 … n
    control steps ahead (a preview sensor), which moves on by one point per control step;
    between points the road is linear in time, beyond the last one Gauss–Markov.
    ``q_stroke`` is one stroke weight for every damper or one per damper;
    ``stroke_factors`` (n_f,), if given, multiplies them: one gain per factor (axis 1).
    If ``problems`` is a list, the lifted problem of every config and factor is appended
    to it (``problems[b * n_f + f]``): the scaled one-step model ``A``, ``B``, weights
    ``Q``, ``N``, ``R``, Riccati solution ``P`` and gain ``K`` (ṽ = −K s̃), the scalings
    ``T`` (s = T s̃) and ``f_ref`` (v = f_ref ṽ, N) and the damper directions ``g``
    (n_act, n_dof): what a receding-horizon law on the same cost needs.
    Raises ValueError for bad weights or when the Riccati equation has no stabilising
    solution.
    """
    if not (np.isfinite(rho) and rho > 0):
        raise ValueError(f"rho must be finite and > 0, got {rho!r}")
    m = len(elements)
    qv = np.array(q_stroke, dtype=float).reshape(-1)
    if qv.size == 1:
        qv = np.full(m, qv[0])
    if qv.size != m:
        raise ValueError(f"q_stroke must be a scalar or have one value per damper ({m}), "
                         f"got {qv.size}")
    factors = np.ones(1) if stroke_factors is None else np.asarray(stroke_factors, float)
    if not (np.isfinite(w_x) and w_x >= 0 and np.all(np.isfinite(qv)) and np.all(qv >= 0)
            and np.all(np.isfinite(factors)) and np.all(factors >= 0)):
        raise ValueError(f"w_x, q_stroke and stroke_factors must be finite and >= 0, got "
                         f"{w_x!r}, {q_stroke!r}, {stroke_factors!r}")
    if not (np.isfinite(road_pole_hz) and road_pole_hz > 0):
        raise ValueError(f"road_pole_hz must be finite and > 0 Hz, got {road_pole_hz!r}")
    if int(n_sub) < 1:
        raise ValueError(f"n_sub must be >= 1, got {n_sub!r}")
    n_sub = int(n_sub)
    g = np.stack([np.asarray(model.elements[e].g, dtype=float) for e in elements], axis=1)
    dm = discretize(model, dt_s, g)
    ox, ou, ov, of = output_matrices(model, [f[0] for f in _FILTERS], g)
    fs_hz = 1.0 / dt_s
    filt = [sos_state_space(discrete_weighting_sos(w, fs_hz)) for *_, w in _FILTERS]
    nz = [f[0].shape[0] for f in filt]
    n_s = N_STATES + N_AXLES + sum(nz)
    a_road = float(np.exp(-2.0 * np.pi * road_pole_hz * dt_s))
    f_ref = np.asarray(c_max_N_s_per_m, dtype=float) * F_REF_VELOCITY_M_S
    lim = np.asarray(stroke_limit_m, dtype=float)
    ix = slice(0, N_STATES)
    iu = slice(N_STATES, N_STATES + N_AXLES)
    iz = [slice(N_STATES + N_AXLES, N_STATES + N_AXLES + nz[0]),
          slice(N_STATES + N_AXLES + nz[0], n_s)]
    n_p = int(preview_steps)
    ip0 = N_STATES + N_AXLES + sum(nz)  # first preview state
    n_s += n_p

    def road_map(i: int) -> FloatArray:
        """Road heights under the axles at physics sample i of the control step, as a map
        of s (5, n_s): the Gauss–Markov road (a^i u), or for axle 1 with preview the line
        through u1 (now) and the preview points (one control step apart)."""
        U = np.zeros((N_AXLES, n_s))
        for j in range(N_AXLES):
            if j == 0 and n_p:
                tau = i / n_sub
                seg = min(int(np.floor(tau)), n_p - 1)
                w = tau - seg
                lo = N_STATES if seg == 0 else ip0 + seg - 1
                U[0, lo] += 1.0 - w
                U[0, ip0 + seg] += w
            else:
                U[j, N_STATES + j] = a_road ** i
        return U

    umaps = [road_map(i) for i in range(n_sub + 2)]
    eye_x = np.zeros((N_STATES, n_s))
    eye_x[:, ix] = np.eye(N_STATES)
    gains = []
    for b in range(model.n_batch):
        Gf = dm.gamma_f[b] * f_ref[None, :]  # scaled control ṽ = v / f_ref
        # the state x and filter states z before physics step i, as maps of [s; ṽ]
        Xs, Xv = eye_x.copy(), np.zeros((N_STATES, m))
        Zs = []
        for k in range(2):
            z0 = np.zeros((nz[k], n_s))
            z0[:, iz[k]] = np.eye(nz[k])
            Zs.append(z0)
        Zv = [np.zeros((nz[k], m)) for k in range(2)]
        w = np.array([1.0, w_x])
        Qy = np.zeros((n_s, n_s))
        Ny = np.zeros((n_s, m))
        Ry = np.zeros((m, m))
        Qd = np.zeros((n_s, n_s))
        Nd = np.zeros((n_s, m))
        Rd = np.zeros((m, m))
        for i in range(n_sub):
            Xs = dm.phi[b] @ Xs + dm.b0[b] @ umaps[i] + dm.b1[b] @ umaps[i + 1]
            Xv = dm.phi[b] @ Xv + Gf
            ud = (umaps[i + 2] - umaps[i]) / (2.0 * dt_s)  # the simulator's u̇ at a sample
            ys = np.zeros((2, n_s))
            yv = np.zeros((2, m))
            for k, (Af, Bf, Cf, Df) in enumerate(filt):
                acc_s = ox[b, k] @ Xs + ou[b, k] @ umaps[i + 1] + ov[b, k] @ ud
                acc_v = ox[b, k] @ Xv + of[b, k] * f_ref
                ys[k] = Cf @ Zs[k] + Df * acc_s
                yv[k] = Cf @ Zv[k] + Df * acc_v
                Zs[k] = Af @ Zs[k] + np.outer(Bf, acc_s)
                Zv[k] = Af @ Zv[k] + np.outer(Bf, acc_v)
            # deflections Δ_j = g_j·X at the new sample, per usable stroke
            ds = (g[b] @ Xs[:N_DOF]) / lim[:, None]
            dv = (g[b] @ Xv[:N_DOF]) / lim[:, None]
            Qy += ys.T @ (w[:, None] * ys)
            Ny += ys.T @ (w[:, None] * yv)
            Ry += yv.T @ (w[:, None] * yv)
            Qd += ds.T @ (qv[:, None] * ds)
            Nd += ds.T @ (qv[:, None] * dv)
            Rd += dv.T @ (qv[:, None] * dv)
        # the state after the control step
        Ss = np.zeros((n_s, n_s))
        Sv = np.zeros((n_s, m))
        Ss[ix], Sv[ix] = Xs, Xv
        Ss[iu] = umaps[n_sub]
        for k in range(2):
            Ss[iz[k]], Sv[iz[k]] = Zs[k], Zv[k]
        for k in range(n_p):  # the preview window moves on by one point
            if k + 1 < n_p:
                Ss[ip0 + k, ip0 + k + 1] = 1.0
            else:
                Ss[ip0 + k, ip0 + k] = a_road ** n_sub
        # balance the Riccati problem: states in the observation's scales (s = T s̃)
        T = np.concatenate([np.full(N_DOF, STATE_SCALES[0]), np.full(N_DOF, STATE_SCALES[1]),
                            np.full(N_AXLES, STATE_SCALES[0]), np.ones(sum(nz)),
                            np.full(n_p, STATE_SCALES[0])])
        A = Ss * (T[None, :] / T[:, None])
        Bm = Sv / T[:, None]
        per_q = []
        for q in factors:
            Q = ((Qy + q * Qd) / n_sub) * np.outer(T, T)
            N = ((Ny + q * Nd) / n_sub) * T[:, None]
            R = (Ry + q * Rd) / n_sub + rho * np.eye(m)
            Q = 0.5 * (Q + Q.T)
            try:
                P = linalg.solve_discrete_are(A, Bm, Q, R, s=N)
            except (np.linalg.LinAlgError, ValueError):
                P = None
            if P is None or not np.all(np.isfinite(P)):
                try:  # ordqz can fail on this stiff problem; the doubling algorithm does not
                    P = dare_doubling(A, Bm, Q, R, N)
                except (np.linalg.LinAlgError, ValueError) as exc:
                    raise ValueError(f"no stabilising ISO-LQR solution for rho={rho!r}, "
                                     f"q_stroke={(q * qv).tolist()!r}: {exc}") from exc
            K = np.linalg.solve(R + Bm.T @ P @ Bm, Bm.T @ P @ A + N.T)
            rad = np.abs(np.linalg.eigvals(A - Bm @ K)).max()
            if not (np.all(np.isfinite(K)) and rad < 1.0):
                raise ValueError(f"the ISO-LQR design for rho={rho!r}, q_stroke="
                                 f"{(q * qv).tolist()!r} is not stabilising (spectral radius "
                                 f"{rad:.6f})")
            per_q.append(K * f_ref[:, None] / T[None, :])  # v = f_ref ṽ (N), s = T s̃
            if problems is not None:
                problems.append({"A": A, "B": Bm, "Q": Q, "N": N, "R": R, "P": P, "K": K,
                                 "T": T, "f_ref": f_ref, "g": g[b]})
        gains.append(np.stack(per_q))
    out = np.stack(gains)  # (n_config, n_f, m, n_s)
    if slow_state:
        P = slow_projection(model)  # (n_config, 30, 30)
        out[..., :N_STATES] = np.einsum("bfaj,bjk->bfak", out[..., :N_STATES], P)
    return out if stroke_factors is not None else out[:, 0]


def set_iso_weights(ctrl: Any, rho: float, w_x: float, q_stroke: ArrayLike,
                    road_pole_hz: float, q_stroke_gain: float, severity_tau_s: float) -> None:
    """Set and check the ISO-weighted design's parameters on a controller (``rho``, ``w_x``,
    ``q_stroke`` per damper, ``road_pole_hz``, the severity adaptation ``q_stroke_gain`` and
    ``severity_tau_s`` (s)), and its ``adaptive`` flag and stroke-weight factor grid
    ``_factors`` (``_Q_GRID`` points, 1 … 1000); shared by the ISO LQRs and the LQGs."""
    ctrl.rho, ctrl.w_x = float(rho), float(w_x)
    q = np.array(q_stroke, dtype=float).reshape(-1)
    ctrl.q_stroke = np.full(ctrl.n_act, q[0]) if q.size == 1 else q
    ctrl.road_pole_hz = float(road_pole_hz)
    ctrl.q_stroke_gain = float(q_stroke_gain)
    ctrl.severity_tau_s = float(severity_tau_s)
    if not (np.isfinite(ctrl.q_stroke_gain) and ctrl.q_stroke_gain >= 0):
        raise ValueError(f"q_stroke_gain must be finite and >= 0, got {q_stroke_gain!r}")
    if not (np.isfinite(ctrl.severity_tau_s) and ctrl.severity_tau_s > 0):
        raise ValueError(f"severity_tau_s must be finite and > 0 s, got {severity_tau_s!r}")
    ctrl.adaptive = ctrl.q_stroke_gain > 0
    ctrl._factors = np.geomspace(1.0, 1e3, ctrl._Q_GRID) if ctrl.adaptive else None


class ClippedISOLQR(ClassicalController):
    """Clipped-optimal LQR on the ISO-weighted cost with road states (module docstring).

    Args:
        rho: control weight ρ (> 0; the extra force is scaled by c_max·0.1 m/s).
        w_x: weight of the driver's Wd-weighted longitudinal acceleration (>= 0).
        q_stroke: weight of the strokes scaled by their usable stroke (>= 0), one for
            every damper or one per damper.
        road_pole_hz: pole of the road-height model (Hz, > 0; small: integrated white
            road velocity).
        q_stroke_gain: road-severity adaptation of the stroke weight (>= 0; 0: off).
        severity_tau_s: time constant of the road-severity estimate (s, > 0).
        slow_state: restrict the gain to the slow subspace of the rigid joints (default
            True; False is the design before issue 21, which breaks on moved stations).
    """

    name: ClassVar[str] = "clipped_iso_lqr"
    observation_version: ClassVar[int] = 1
    _Q_GRID = 13  # stroke-weight factors of the adaptive schedule (log grid 1 … 1000)

    def __init__(self, core: RideBatch, rho: float = 0.1, w_x: float = 1.0,
                 q_stroke: ArrayLike = 0.1, road_pole_hz: float = 0.05,
                 q_stroke_gain: float = 0.0, severity_tau_s: float = 2.0,
                 slow_state: bool = True) -> None:
        task = core.task
        if task.observation_version < 1 or not task.full_state:
            raise ValueError(f"{type(self).__name__} reads the version-1 full-state "
                             f"observation: make the env with full_state=True and "
                             f"observation_version=1 (task {task.name!r} has "
                             f"full_state={task.full_state}, observation_version="
                             f"{task.observation_version})")
        super().__init__(core)
        set_iso_weights(self, rho, w_x, q_stroke, road_pole_hz, q_stroke_gain, severity_tau_s)
        self.slow_state = bool(slow_state)
        limit = np.array([d.stroke_limit_m for d in task.dampers])
        n_p = self._preview_steps(task)
        self.gain = iso_lqr_design(core.model, self.elements, self.c_max, limit,
                                   dt_s=core.dt_s, n_sub=task.steps_per_action, rho=self.rho,
                                   w_x=self.w_x, q_stroke=self.q_stroke,
                                   stroke_factors=self._factors,
                                   road_pole_hz=self.road_pole_hz, preview_steps=n_p,
                                   slow_state=self.slow_state)
        names = [r.name for r in core.obs_table]
        scales = np.array([r.scale for r in core.obs_table])
        sel = list(range(2 * N_DOF))
        sel += [names.index(f"road_height{n}") for n in range(1, N_AXLES + 1)]
        for _, key, _ in _FILTERS:
            sel += [i for i, nm in enumerate(names) if nm.startswith(f"{key}_z")]
        sel += [names.index(f"preview{k}") for k in range(1, n_p + 1)]
        self._sel = np.array(sel)
        self._scale = scales[self._sel]
        self._i_rate1 = names.index("road_height1_rate")
        self._rate_scale = scales[self._i_rate1]
        self._g = np.stack([np.asarray(core.model.elements[e].g, dtype=float)
                            for e in self.elements], axis=1)  # (n_config, m, 15)
        self.c_nom = np.asarray(core.c_passive, dtype=float)  # (n_config, m)
        self._decay = float(np.exp(-1.0 / (self.control_hz * self.severity_tau_s)))
        self._var: FloatArray | None = None

    def _preview_steps(self, task: Any) -> int:
        """Preview points the design uses (none: the preview is not read)."""
        return 0

    def reset(self, mask: ArrayLike | None = None) -> None:
        if self._var is None or mask is None:
            self._var = None
            return
        self._var[np.asarray(mask, dtype=bool)] = np.nan

    def _gain_index(self, obs: FloatArray) -> NDArray[np.intp]:
        """Per member, the gain of the scheduled stroke-weight factor (adaptive mode):
        1 + q_stroke_gain · (σ_u̇ / 0.1 m/s)², nearest on the log grid of factors."""
        assert self._factors is not None
        n = obs.shape[0]
        r2 = (obs[:, self._i_rate1] * self._rate_scale) ** 2
        if self._var is None or self._var.shape[0] != n:
            self._var = np.full(n, np.nan)
        fresh = np.isnan(self._var)
        self._var = np.where(fresh, r2, self._decay * self._var + (1.0 - self._decay) * r2)
        f = 1.0 + self.q_stroke_gain * self._var / _SEVERITY_REF_M_S**2
        step = np.log(self._factors[1] / self._factors[0])
        k = np.rint(np.log(f / self._factors[0]) / step)
        return np.clip(k, 0, self._factors.size - 1).astype(np.intp)

    def severity_feature(self) -> FloatArray:
        """log10 of the scheduled stroke-weight factor 1 + q_stroke_gain·(σ_u̇/0.1 m/s)²
        per member, from the running estimate after the last call (adaptive mode only;
        before any call: zeros): the law's memory of the road's roughness."""
        if not self.adaptive:
            raise ValueError(f"{type(self).__name__} has no severity estimate "
                             f"(q_stroke_gain = 0)")
        if self._var is None:
            return np.zeros(self.core.n)
        v = np.nan_to_num(self._var, nan=0.0)
        return np.log10(1.0 + self.q_stroke_gain * v / _SEVERITY_REF_M_S**2)

    def desired_force(self, obs: ArrayLike, config_index: ArrayLike | None = None
                      ) -> tuple[FloatArray, FloatArray, NDArray[np.intp]]:
        """(extra force v = −K s (N), stroke rate Δ̇ (m/s), config index), each per member."""
        o = self._check_obs(obs)
        n = o.shape[0]
        s = o[:, self._sel] * self._scale
        if config_index is None:
            config_index = self.core.config_index if self.core.n == n else np.zeros(n, int)
        ci = np.asarray(config_index, dtype=np.intp).reshape(n)
        K = self.gain[ci] if not self.adaptive else self.gain[ci, self._gain_index(o)]
        v = -np.einsum("naj,nj->na", K, s)
        d_rate = np.einsum("naj,nj->na", self._g[ci], s[:, N_DOF:2 * N_DOF])
        return v, d_rate, ci

    def coefficients(self, obs: ArrayLike, config_index: ArrayLike | None = None) -> FloatArray:
        v, d_rate, ci = self.desired_force(obs, config_index)
        return self.c_nom[ci] - v * d_rate / np.maximum(d_rate * d_rate, _EPS_V * _EPS_V)

    def params(self) -> dict[str, Any]:
        p: dict[str, Any] = {"rho": self.rho, "w_x": self.w_x,
                             "q_stroke": self.q_stroke.tolist(),
                             "road_pole_hz": self.road_pole_hz}
        if not self.slow_state:
            p["slow_state"] = False
        if self.adaptive:
            p.update(q_stroke_gain=self.q_stroke_gain, severity_tau_s=self.severity_tau_s)
        return p


class AdaptiveISOLQR(ClippedISOLQR):
    """:class:`ClippedISOLQR` with the road-severity adaptation of its stroke weight on
    (``q_stroke_gain`` > 0; module docstring). Stateful: it keeps the running estimate of
    the road severity per environment (:meth:`reset` clears it)."""

    name: ClassVar[str] = "adaptive_iso_lqr"

    def __init__(self, core: RideBatch, rho: float = 0.03, w_x: float = 1.0,
                 q_stroke: ArrayLike = 0.05, road_pole_hz: float = 0.1,
                 q_stroke_gain: float = 0.3, severity_tau_s: float = 2.0,
                 slow_state: bool = True) -> None:
        if not (np.isfinite(q_stroke_gain) and q_stroke_gain > 0):
            raise ValueError(f"q_stroke_gain must be finite and > 0 for the adaptive law "
                             f"(0 is clipped_iso_lqr), got {q_stroke_gain!r}")
        super().__init__(core, rho=rho, w_x=w_x, q_stroke=q_stroke, road_pole_hz=road_pole_hz,
                         q_stroke_gain=q_stroke_gain, severity_tau_s=severity_tau_s,
                         slow_state=slow_state)


class PreviewISOLQR(ClippedISOLQR):
    """:class:`ClippedISOLQR` that also reads the road preview sensor (``preview_s`` > 0,
    points one control step apart): the preview points are states of its design model
    (:func:`iso_lqr_design` with ``preview_steps``), so the law has feedforward from the
    road ahead of axle 1. The clipped preview-LQR baseline of the preview tasks."""

    name: ClassVar[str] = "preview_iso_lqr"

    def _preview_steps(self, task: Any) -> int:
        n = task.preview_points
        if n < 1:
            raise ValueError(f"{type(self).__name__} needs the road preview sensor: make the env "
                             f"with preview_s > 0 (task {task.name!r} has none)")
        if abs(task.preview_step_s * task.control_hz - 1.0) > 1e-9:
            raise ValueError(f"{type(self).__name__} needs preview points one control step "
                             f"apart: preview_step_s = {1.0 / task.control_hz!r} s (task "
                             f"{task.name!r} has {task.preview_step_s!r} s)")
        return n
