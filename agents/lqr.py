"""Clipped-optimal semi-active control: an LQR designed for ideal active forces at the
controlled dampers, clipped to what each semi-active damper can produce.

Design model (per trailer load, from the env's vehicle model; no road preview):
the 30-state first-order form x = [X, Ẋ] of M Ẍ + C₀ Ẋ + K X = −Σ_j g_j f_j, where C₀ is
C without the controlled dampers (their whole force f_j is the control) and g_j their
deflection rows (Δ_j = g_j·X; f_j > 0 resists compression, as a damper force c·Δ̇_j).
Cost (Krasnicki / Tseng–Hedrick clipped-optimal form)::

    J = ∫ a_z² + w_x a_x² + q_s Σ_j (Δ_j / Δmax_j)² + ρ Σ_j (f_j / f_ref_j)² dt

with a_z the driver vertical and a_x the driver longitudinal (h1·θ̈c) acceleration, both
linear in (x, f) (a feed-through, so the Riccati equation has a cross term), Δmax_j the
usable stroke and f_ref_j = c_max_j · 0.1 m/s. The optimal active force is f = −K x
(``scipy.linalg.solve_continuous_are``). The semi-active damper can only resist the
stroke motion, so the commanded coefficient is

    c_j = clip(f_j / Δ̇_j, c_min_j, c_max_j) if f_j Δ̇_j > 0, else c_min_j,

computed as f·Δ̇ / max(Δ̇², ε²) with ε = 1e-6 m/s (like the other controllers).
The controller reads full-state observations (``full_state=True``).

**Rigid joints** (issue 21): by default (``slow_state=True``) the gain's state block is
restricted to the slow subspace of the model's penalty-spring joints, K → K P
(:func:`ride_env_agents.iso_lqr.slow_projection`), as for the ISO LQRs. On the design
vehicle the law is nearly the same (SeatDamper a_wz 0.55 % higher on validation episodes:
the continuous design leans a little on the penalty-spring dynamics; AllDampers has no
rigid joint and is unchanged); on a vehicle whose stations differ (the fifth wheel slid)
it reads no phantom penalty-spring deflection, which made the unprojected law worse than
passive (``docs/BENCHMARKS.md``, "the plain clipped LQR condensed too").
``slow_state=False`` gives the original design.
"""

from __future__ import annotations

from typing import Any, ClassVar

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy import linalg

from ride_env.envs.core import STATE_SCALES, RideBatch
from ride_env.model import N_DOF, VehicleModel, output_table
from ride_env_agents.classical import _EPS_V, ClassicalController
from ride_env_agents.iso_lqr import slow_projection

__all__ = ["ClippedLQR", "lqr_gain"]

FloatArray = NDArray[np.float64]

F_REF_VELOCITY_M_S = 0.1  # f_ref = c_max · 0.1 m/s


def lqr_gain(model: VehicleModel, elements: tuple[str, ...], c_max_N_s_per_m: FloatArray,
             stroke_limit_m: FloatArray, *, rho: float, w_x: float = 0.0,
             q_stroke: float = 0.0) -> FloatArray:
    """LQR gains K (n_config, n_act, 30) of the active-force problem (module docstring).

    Raises ValueError for non-positive ρ or negative weights, and if the Riccati equation
    has no stabilising solution.
    """
    if not (np.isfinite(rho) and rho > 0):
        raise ValueError(f"rho must be finite and > 0, got {rho!r}")
    if not (w_x >= 0 and q_stroke >= 0):
        raise ValueError(f"w_x and q_stroke must be >= 0, got {w_x!r}, {q_stroke!r}")
    table = output_table(model)
    gains = []
    for b in range(model.n_batch):
        G = np.stack([model.elements[e].g[b] for e in elements], axis=1)  # (15, m)
        C0 = model.C[b].copy()
        for j, e in enumerate(elements):
            C0 -= model.elements[e].c_N_s_per_m[b] * np.outer(G[:, j], G[:, j])
        minv = np.linalg.inv(model.M[b])
        n, m = 2 * N_DOF, len(elements)
        A = np.zeros((n, n))
        A[:N_DOF, N_DOF:] = np.eye(N_DOF)
        A[N_DOF:, :N_DOF] = -minv @ model.K[b]
        A[N_DOF:, N_DOF:] = -minv @ C0
        B = np.zeros((n, m))
        B[N_DOF:] = -minv @ G
        rows_z, rows_d, weights = [], [], []
        for name, w in (("driver_vertical_acc", 1.0), ("driver_longitudinal_acc", w_x)):
            if w == 0.0:
                continue
            ca = table[name].ca[b]  # acceleration = ca · Ẍ = ca · (A[N:] x + B[N:] f)
            rows_z.append(ca @ A[N_DOF:])
            rows_d.append(ca @ B[N_DOF:])
            weights.append(w)
        Cz = np.array(rows_z)
        Dz = np.array(rows_d)
        W = np.diag(weights)
        Q = Cz.T @ W @ Cz
        for j in range(m):
            gx = np.zeros(n)
            gx[:N_DOF] = G[:, j] / stroke_limit_m[j]
            Q += q_stroke * np.outer(gx, gx)
        f_ref = np.asarray(c_max_N_s_per_m, dtype=float) * F_REF_VELOCITY_M_S
        R = Dz.T @ W @ Dz + rho * np.diag(1.0 / f_ref**2)
        N = Cz.T @ W @ Dz
        try:
            P = linalg.solve_continuous_are(A, B, Q, R, s=N)
        except (np.linalg.LinAlgError, ValueError) as exc:
            raise ValueError(f"no stabilising LQR solution for rho={rho!r}: {exc}") from exc
        K = np.linalg.solve(R, B.T @ P + N.T)
        eig = np.linalg.eigvals(A - B @ K)
        if not np.all(np.isfinite(K)) or eig.real.max() >= 0:
            raise ValueError(f"the LQR design for rho={rho!r} is not stabilising")
        gains.append(K)
    return np.stack(gains)


class ClippedLQR(ClassicalController):
    """Clipped-optimal LQR (module docstring); one gain per trailer load.

    Args:
        rho: control weight ρ (> 0, dimensionless: f is scaled by c_max·0.1 m/s).
        w_x: weight of the driver longitudinal acceleration (>= 0).
        q_stroke: weight of the strokes scaled by their usable stroke (>= 0).
        slow_state: restrict the gain to the slow subspace of the rigid joints (default
            True; the module docstring).
    """

    name: ClassVar[str] = "clipped_lqr"

    def __init__(self, core: RideBatch, rho: float = 1e-2, w_x: float = 1.0,
                 q_stroke: float = 0.0, slow_state: bool = True) -> None:
        super().__init__(core)
        self.rho, self.w_x, self.q_stroke = float(rho), float(w_x), float(q_stroke)
        self.slow_state = bool(slow_state)
        limit = np.array([d.stroke_limit_m for d in core.task.dampers])
        self.gain = lqr_gain(core.model, self.elements, self.c_max, limit, rho=self.rho,
                             w_x=self.w_x, q_stroke=self.q_stroke)
        if self.slow_state:
            self.gain = np.einsum("baj,bjk->bak", self.gain, slow_projection(core.model))
        # Δ̇ rows: g = s(g_body − g_base) per damper
        self._g = np.stack([np.asarray(core.model.elements[e].g, dtype=float)
                            for e in self.elements], axis=1)  # (n_config, m, 15)
        self._scale = np.concatenate([np.full(N_DOF, STATE_SCALES[0]),
                                      np.full(N_DOF, STATE_SCALES[1])])

    def desired_force(self, obs: ArrayLike, config_index: ArrayLike | None = None
                      ) -> tuple[FloatArray, FloatArray]:
        """(f = −K x (N), Δ̇ (m/s)), each (n, n_act), from full-state observations."""
        o = self._check_obs(obs)
        n = o.shape[0]
        x = o[:, :2 * N_DOF] * self._scale
        if config_index is None:
            config_index = self.core.config_index if self.core.n == n else np.zeros(n, int)
        ci = np.asarray(config_index, dtype=np.intp).reshape(n)
        f = -np.einsum("naj,nj->na", self.gain[ci], x)
        d_rate = np.einsum("naj,nj->na", self._g[ci], x[:, N_DOF:])
        return f, d_rate

    def coefficients(self, obs: ArrayLike, config_index: ArrayLike | None = None) -> FloatArray:
        f, d_rate = self.desired_force(obs, config_index)
        c = f * d_rate / np.maximum(d_rate * d_rate, _EPS_V * _EPS_V)
        return np.where(f * d_rate > 0.0, c, self.c_min)

    def params(self) -> dict[str, Any]:
        p: dict[str, Any] = {"rho": self.rho, "w_x": self.w_x, "q_stroke": self.q_stroke}
        if not self.slow_state:
            p["slow_state"] = False
        return p
