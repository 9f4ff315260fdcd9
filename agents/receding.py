"""A receding-horizon LQG: the fleet LQG's cost, planned over a short horizon under the
semi-active damper's constraint (issue 21, part 3: a classical law structurally better
than the clipped LQG).

Why
---
The fleet LQG (:class:`~ride_env_agents.lqg.FleetLQGISO`) computes the ISO LQR's extra
force v = −K ŝ as if an active actuator could produce it, then clips the coefficient
c = c_nom − v Δ̇/Δ̇² to the damper's range. On the SeatDamper training fleet the command is
clipped 56 % of the control steps (51 % at c_min: the LQR asks for energy a damper cannot
give). The LQR's plan assumes every *future* force is available too, so the present one
is chosen for a future that will not happen.

The law
-------
At every control step, from the filter's estimate ŝ (the same estimate, design vehicle,
weights and stroke-weight schedule as the fleet LQG), minimise the LQR's own cost over
``horizon_steps`` control steps with the Riccati solution as terminal cost::

    J(v_0 … v_{N−1}) = Σ_k (s_kᵀ Q s_k + 2 s_kᵀ N v_k + v_kᵀ R v_k) + s_Nᵀ P s_N,
    s_{k+1} = A s_k + B v_k,

subject to what a semi-active damper can produce: v_k between −(c_max − c_nom)Δ̇_k and
−(c_min − c_nom)Δ̇_k, with Δ̇_0 the law's stroke rate now and Δ̇_k (k ≥ 1) the rate the
model predicts for the plan (re-linearised ``passes`` times). A, B, Q, N, R, P are the
lifted problem of :func:`~ride_env_agents.iso_lqr.iso_lqr_design` (one per configuration
and stroke-weight factor); the road is the design's Gauss–Markov model, so nothing is
previewed. The box-constrained quadratic programme is solved by ``iterations`` steps of
accelerated projected gradient (FISTA, step 1/λ_max(H)), warm-started from the previous
plan shifted by one step; only v_0 is applied. With ``horizon_steps=1`` the unconstrained
minimiser is the LQR's own −K ŝ, so the law is the clipped fleet LQG
(``tests/test_receding.py`` checks both, and the solver against
``scipy.optimize.lsq_linear``).
"""

from __future__ import annotations

from typing import Any, ClassVar

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ride_env.envs.core import RideBatch
from ride_env.model import N_DOF
from ride_env.sim.discretize import N_STATES
from ride_env_agents.classical import _EPS_V, end_stop_override
from ride_env_agents.iso_lqr import slow_projection
from ride_env_agents.lqg import FleetLQGISO, _design_cached, _model_key, design_core

__all__ = ["RecedingLQGISO", "condensed_qp", "solve_box_qp"]

FloatArray = NDArray[np.float64]


def condensed_qp(problem: dict[str, Any], horizon: int) -> dict[str, FloatArray]:
    """The condensed quadratic programme of one lifted problem over ``horizon`` steps.

    Returns ``H`` (N m, N m), ``F`` (N m, n_s): J = Vᵀ H V + 2 Vᵀ F s̃_0 + const with
    V = [ṽ_0 … ṽ_{N−1}] (scaled forces) and s̃_0 the scaled state; ``Phi`` ((N+1) n_s, n_s)
    and ``Gam`` ((N+1) n_s, N m): the stacked states S = Phi s̃_0 + Gam V."""
    A, B = problem["A"], problem["B"]
    ns, m = B.shape
    n = int(horizon)
    Phi = np.zeros(((n + 1) * ns, ns))
    Gam = np.zeros(((n + 1) * ns, n * m))
    Ak = np.eye(ns)
    for k in range(n + 1):
        Phi[k * ns:(k + 1) * ns] = Ak
        Ak = A @ Ak
    for k in range(1, n + 1):  # s_k = A s_{k−1} + B v_{k−1}
        Gam[k * ns:(k + 1) * ns] = A @ Gam[(k - 1) * ns:k * ns]
        Gam[k * ns:(k + 1) * ns, (k - 1) * m:k * m] = B
    Qb = np.zeros(((n + 1) * ns, (n + 1) * ns))
    Nb = np.zeros(((n + 1) * ns, n * m))
    Rb = np.zeros((n * m, n * m))
    for k in range(n):
        Qb[k * ns:(k + 1) * ns, k * ns:(k + 1) * ns] = problem["Q"]
        Nb[k * ns:(k + 1) * ns, k * m:(k + 1) * m] = problem["N"]
        Rb[k * m:(k + 1) * m, k * m:(k + 1) * m] = problem["R"]
    Qb[n * ns:, n * ns:] = problem["P"]
    H = Gam.T @ Qb @ Gam + Gam.T @ Nb + Nb.T @ Gam + Rb
    return {"H": 0.5 * (H + H.T), "F": (Gam.T @ Qb + Nb.T) @ Phi, "Phi": Phi, "Gam": Gam}


def solve_box_qp(H: FloatArray, g: FloatArray, lo: FloatArray, hi: FloatArray,
                 v0: FloatArray, step: FloatArray, iterations: int) -> FloatArray:
    """Batched min ½ vᵀ H v + gᵀ v subject to lo ≤ v ≤ hi by accelerated projected
    gradient (FISTA): H (n, d, d) positive definite, g, lo, hi, v0 (n, d), step (n,) at
    most 1/λ_max(H). Returns v (n, d)."""
    v = np.clip(v0, lo, hi)
    y = v.copy()
    t = 1.0
    for _ in range(int(iterations)):
        vn = np.clip(y - step[:, None] * (np.einsum("nij,nj->ni", H, y) + g), lo, hi)
        tn = 0.5 * (1.0 + np.sqrt(1.0 + 4.0 * t * t))
        y = vn + ((t - 1.0) / tn) * (vn - v)
        v, t = vn, tn
    return v


class RecedingLQGISO(FleetLQGISO):
    """The fleet LQG with the force planned over a short horizon under the semi-active
    constraint (module docstring; family ``receding_lqg_iso``). Every argument of
    :class:`~ride_env_agents.lqg.FleetLQGISO` (same defaults), and:

    Args:
        horizon_steps: control steps planned (>= 1; 1: the clipped fleet LQG).
        iterations: projected-gradient iterations per pass (>= 1).
        passes: re-linearisations of the predicted stroke rates in the constraint (>= 1).
    """

    name: ClassVar[str] = "receding_lqg_iso"

    def __init__(self, core: RideBatch, horizon_steps: int = 8, iterations: int = 60,
                 passes: int = 2, **kwargs: Any) -> None:
        for key, val, low in (("horizon_steps", horizon_steps, 1), ("iterations", iterations, 1),
                              ("passes", passes, 1)):
            if isinstance(val, bool) or int(val) != val or int(val) < low:
                raise ValueError(f"{key} must be an integer >= {low}, got {val!r}")
        super().__init__(core, **kwargs)
        self.horizon_steps, self.iterations, self.passes = (int(horizon_steps),
                                                            int(iterations), int(passes))
        design = core if self.design_vehicle == "nominal" else design_core(
            core, self.design_vehicle)
        model = design.model
        task = core.task
        key = ("receding", _model_key(model), self.elements, core.dt_s, task.steps_per_action,
               self.c_max.tobytes(), self._limit.tobytes(), self.rho, self.w_x,
               self.q_stroke.tobytes(), self.road_pole_hz, self.adaptive, self.horizon_steps)

        def build() -> dict[str, FloatArray]:
            problems = self.problems  # the fleet LQG's own design (iso_lqr_design)
            nf = 1 if self._factors is None else len(self._factors)
            nb = len(problems) // nf
            H, F, step, K, rs, rv = [], [], [], [], [], []
            for b in range(nb):
                p0 = problems[b * nf]
                ns, m = p0["B"].shape
                # the stroke rates Δ̇ = g·Ẋ (m/s) at the start of every planned step
                cr = np.zeros((m, ns))
                cr[:, N_DOF:N_STATES] = p0["g"] * p0["T"][None, N_DOF:N_STATES]
                hb, fb, sb = [], [], []
                for f in range(nf):
                    qp = condensed_qp(problems[b * nf + f], self.horizon_steps)
                    hb.append(qp["H"])
                    fb.append(qp["F"])
                    sb.append(1.0 / np.linalg.eigvalsh(qp["H"]).max())
                H.append(hb)
                F.append(fb)
                step.append(sb)
                K.append([problems[b * nf + f]["K"] for f in range(nf)])
                n = self.horizon_steps
                rs.append(np.stack([cr @ qp["Phi"][k * ns:(k + 1) * ns] for k in range(n)]))
                rv.append(np.stack([cr @ qp["Gam"][k * ns:(k + 1) * ns] for k in range(n)]))
            return {"H": np.array(H), "F": np.array(F), "step": np.array(step),
                    "K": np.array(K), "rate_s": np.array(rs), "rate_v": np.array(rv),
                    "T": np.stack([problems[b * nf]["T"] for b in range(nb)]),
                    "f_ref": problems[0]["f_ref"], "slow": slow_projection(model)}

        self._qp = qp = _design_cached(key, build)
        # the programme's maps of the filter's estimate ê, once: s̃ = E ê with
        # E = diag(1/T) [P_slow ⊕ I] S per configuration (S the state map)
        E = np.array([np.concatenate([qp["slow"][b] @ S[:N_STATES], S[N_STATES:]])
                      / qp["T"][b][:, None] for b, S in enumerate(self._smap)])
        self._F_e = np.einsum("bfij,bje->bfie", qp["F"], E)  # linear term: F s̃
        self._K_e = np.einsum("bfaj,bje->bfae", qp["K"], E)  # the LQR's ṽ = −K s̃
        self._rate_e = np.einsum("bkaj,bje->bkae", qp["rate_s"], E)  # free stroke rates
        self._plan: FloatArray | None = None
        self._plan_fresh: NDArray[np.bool_] | None = None

    def reset(self, mask: ArrayLike | None = None) -> None:
        super().reset(mask)
        if mask is None or self._plan_fresh is None:
            self._plan, self._plan_fresh = None, None
        else:
            self._plan_fresh[np.asarray(mask, dtype=bool).reshape(-1)] = True

    def coefficients(self, obs: ArrayLike, config_index: ArrayLike | None = None) -> FloatArray:
        xhat, rate, ci = self.estimate(obs, config_index)
        o = self._check_obs(obs)
        stroke = o[:, self._i_stroke] * self._stroke_scale
        n, m, nh = xhat.shape[0], self.n_act, self.horizon_steps
        qp = self._qp
        cb = ci % qp["H"].shape[0]
        fi = (np.zeros(n, dtype=np.intp) if not self.adaptive
              else self._gain_index(xhat, stroke))
        H, g = qp["H"][cb, fi], np.einsum("nie,ne->ni", self._F_e[cb, fi], xhat)
        # warm start: the previous plan shifted by one step, the LQR's force where fresh
        v_lqr = -np.einsum("nae,ne->na", self._K_e[cb, fi], xhat)
        v = np.tile(v_lqr, nh)
        if self._plan is not None and self._plan.shape[0] == n:
            assert self._plan_fresh is not None
            keep = ~self._plan_fresh
            v[keep, :-m] = self._plan[keep, m:]
        cnom = self.c_nom[ci]
        f_ref = qp["f_ref"]
        r_free = np.einsum("nkae,ne->nka", self._rate_e[cb], xhat)
        for _ in range(self.passes):
            r = r_free + np.einsum("nkav,nv->nka", qp["rate_v"][cb], v)
            r[:, 0] = rate
            a = -(self.c_max - cnom)[:, None, :] * r / f_ref
            b = -(self.c_min - cnom)[:, None, :] * r / f_ref
            lo = np.minimum(a, b).reshape(n, nh * m)
            hi = np.maximum(a, b).reshape(n, nh * m)
            v = solve_box_qp(H, g, lo, hi, v, qp["step"][cb, fi], self.iterations)
        self._plan = v
        self._plan_fresh = np.zeros(n, dtype=bool)
        force = v[:, :m] * f_ref
        c = cnom - force * rate / np.maximum(rate * rate, _EPS_V * _EPS_V)
        c = end_stop_override(c, stroke, rate, self._limit, self.end_stop, self.c_max,
                              self.end_stop_horizon_s)
        self._c_prev = np.clip(c, self.c_min, self.c_max)
        return c

    def params(self) -> dict[str, Any]:
        return {**super().params(), "horizon_steps": self.horizon_steps,
                "iterations": self.iterations, "passes": self.passes}
