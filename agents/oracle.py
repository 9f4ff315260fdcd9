"""The clairvoyant "oracle" ceiling: open-loop damper commands optimised with the whole road
known, per held-out episode. A reference row of the benchmark, not a controller.

For each episode (a ``(seed, options)`` pair) the episode's start is taken from the
environment itself (a :class:`~ride_env.envs.RideBatch` reset exactly as
:func:`ride_env_agents.evaluation.rollout` resets it: the post-warm-up state, the ISO filter states,
the road ahead, the trailer load), and the semi-active commands — one action per control
step per damper, held over the physics steps of the control step, as the environment
holds them — are optimised for the episode's target metric subject to the stroke rule.
The result is replayed open loop through the real simulator (:func:`oracle_spec`), so
every number reported is the simulator's, not this module's.

Differentiable simulation (:class:`OracleProblem`). The same discrete physics as
:mod:`ride_env.sim.simulator`, per physics step i (control step k = i // n_sub):

* passive prediction ``p = Φ x_i + B0 u_i + B1 u_{i+1}`` (the road term precomputed);
* lagged coefficient, command ``c_cmd = c_min + (a_k + 1)(c_max − c_min)/2``:
  ``c̄ = c_cmd + (c_i − c_cmd) β``, ``c_{i+1} = c_cmd + (c_i − c_cmd) α`` with
  ``α = e^{−dt/τ}``, ``β = −expm1(−dt/τ)/(dt/τ)``;
* implicit semi-active force ``(I + diag(δ) S) f = −δ ⊙ G(p − x_i)``,
  ``δ = (c̄ − c_nom)/dt``, ``S = G Γ_f``; ``x_{i+1} = p + Γ_f f``;
* outputs at the sample ``y = Ox x_{i+1} + Of (−(c_{i+1} − c_nom) ⊙ Gv x_{i+1}) + Ou u_{i+1}
  + Ov (u_{i+2} − u_i)/(2 dt)`` (driver vertical and longitudinal acceleration, the
  strokes), the ISO Wk / Wd weighting cascades in state-space form (the same linear map
  as ``sosfilt``) at the physics rate, from the warm-up's filter states.

The gradient is a hand-written adjoint (reverse sweep over the stored trajectory), both
sweeps compiled with numba, all episodes of a batch in one call (per-member matrices of
the two trailer loads by configuration group). It agrees with the simulator to round-off
and with central finite differences (``tests/test_oracle.py``).

Objective of episode b (lower is better)::

    J_b = mean_i(w_z a_wz,i² + w_x a_wx,i²) / (same for the passive vehicle)
          + w · Σ_j mean_i(((|Δ_j,i| / (m · limit_j)) − 1)₊²)

(w_z, w_x) = (1, 0) for the seat task (target ``a_wz_m_s2``), (1, 1) otherwise
(``a_v_m_s2``), m the margin (default 0.9) so that the replayed result keeps the stroke
rule (:data:`ride_env_agents.evaluation.STROKE_EXCEEDANCE_LIMIT`) with room, w the penalty
weight. Actions are bounded to [−1, 1] (``scipy.optimize.minimize``, L-BFGS-B, analytic
gradient); the episodes are independent, so all of them are optimised jointly (the sum
of the J_b).

Cache: ``agents/oracle/<Task>.npz`` (actions float32, the key; read with
``allow_pickle=False``) and ``<Task>.json`` (metadata, with the replay's per-episode
metric). The key (:func:`cache_key`) is the sha256 of the physics-relevant task fields, the
scenarios and every resolved value of the vehicle's config, floats canonicalised, so it is
the same on every platform and library version; observation-only fields (full_state, sensor
noise, reward weights) do not enter it. A hit is checked by its replay
(:func:`verify_replay`: the benchmark drops an oracle row whose replay differs from the
stored one).
"""

from __future__ import annotations

import copy
import dataclasses
import hashlib
import json
import math
import os
import tempfile
import time
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numba
import numpy as np
from numpy.typing import ArrayLike, NDArray

from ride_env._io import atomic_write_json, to_jsonable
from ride_env.envs.core import RideBatch
from ride_env.envs.tasks import RideTask, make_task
from ride_env.iso2631 import discrete_weighting_sos, sos_state_space
from ride_env.metrics import A_V, A_WX, A_WZ, EXCEEDANCE
from ride_env.model import N_DOF
from ride_env.sim.discretize import output_matrices, unique_members
from ride_env.sim.road_input import RoadReader
from ride_env_agents.evaluation import (
    STROKE_EXCEEDANCE_LIMIT,
    ControllerSpec,
    Rollout,
    rollout,
    vehicle_passive_spec,
)

__all__ = [
    "ORACLE_KIND",
    "ORACLE_LABEL",
    "OptimizeReport",
    "OracleProblem",
    "ReplayController",
    "cache_key",
    "ceiling_reference",
    "compute_oracle",
    "default_cache_dir",
    "find_oracle",
    "load_oracle",
    "optimize_episodes",
    "oracle_spec",
    "record_actions",
    "rekey_oracle",
    "replay_spec",
    "save_oracle",
    "validation_cache_dir",
    "vehicle_fields",
    "verify_replay",
]

FloatArray = NDArray[np.float64]
Scenarios = Sequence[tuple[int, Mapping[str, Any]]]

ORACLE_KIND = "oracle"
ORACLE_LABEL = "oracle (clairvoyant)"
#: comfort weights (w_z, w_x) of a_wz² and a_wx² per target metric
_COMFORT_WEIGHTS = {A_WZ.key: (1.0, 0.0), A_V.key: (1.0, 1.0), A_WX.key: (0.0, 1.0)}
_CACHE_VERSION = "oracle-v2"
_N_STATES = 2 * N_DOF


# ---------------------------------------------------------------------- compiled sweeps
@numba.njit(cache=True)
def _solve_small(A: FloatArray, b: FloatArray, n: int) -> None:  # pragma: no cover - numba
    """Solve A x = b in place (b <- x) for n <= 4, Gaussian elimination, partial pivoting."""
    for col in range(n):
        piv = col
        big = abs(A[col, col])
        for r in range(col + 1, n):
            if abs(A[r, col]) > big:
                big = abs(A[r, col])
                piv = r
        if piv != col:
            for q in range(n):
                t = A[col, q]
                A[col, q] = A[piv, q]
                A[piv, q] = t
            t = b[col]
            b[col] = b[piv]
            b[piv] = t
        inv = 1.0 / A[col, col]
        for r in range(col + 1, n):
            fac = A[r, col] * inv
            if fac != 0.0:
                for q in range(col, n):
                    A[r, q] -= fac * A[col, q]
                b[r] -= fac * b[col]
    for r in range(n - 1, -1, -1):
        s = b[r]
        for q in range(r + 1, n):
            s -= A[r, q] * b[q]
        b[r] = s / A[r, r]


@numba.njit(cache=True)
def _forward(acts, n_sub, x0, c0, zk0, zx0, R, YR, grp, PhiT, G, Gam, S, Ox, Of, cnom,
             alpha, beta, cmin, cmax, half, inv_dt, Ak, Bk, Ck, Dk, Ax, Bx, Cx, Dx,
             inv_lim, X, Cs, W, D, sums):  # pragma: no cover - numba
    """Forward sweep of every member; stores the trajectory (X, Cs), the weighted
    accelerations W (nb, N, 2) and the strokes D (nb, N, nd); sums (nb, 2 + nd):
    Σ a_wz², Σ a_wx², Σ_i ((|Δ_j| inv_lim_j − 1)₊)² per damper. PhiT: Φ transposed per
    group (g, q, r)."""
    nb, ns, nd = acts.shape
    ny = Ox.shape[1]
    ndof = G.shape[2]
    nxs = PhiT.shape[1]
    nzk = Ak.shape[0]
    nzx = Ax.shape[0]
    p = np.empty(nxs)
    e = np.empty(nd)
    cc = np.empty(nd)
    dl = np.empty(nd)
    f = np.empty(nd)
    M = np.empty((nd, nd))
    y = np.empty(ny)
    gf = np.empty(nd)
    zn = np.empty(max(nzk, nzx))
    for b in range(nb):
        g = grp[b]
        x = x0[b].copy()
        c = c0[b].copy()
        zk = zk0[b].copy()
        zx = zx0[b].copy()
        X[b, 0] = x
        Cs[b, 0] = c
        s_z = 0.0
        s_x = 0.0
        for j in range(2 + nd):
            sums[b, j] = 0.0
        for k in range(ns):
            for j in range(nd):
                v = cmin[j] + (acts[b, k, j] + 1.0) * half[j]
                cc[j] = min(max(v, cmin[j]), cmax[j])
            for s in range(n_sub):
                i = k * n_sub + s
                # p = R + Φ x as column updates over the transposed Φ: contiguous, independent
                # rows (LLVM vectorises them) and each p[r] summed in the same order (q
                # ascending) as the row-dot form, so the result is the same to the bit
                for r in range(nxs):
                    p[r] = R[b, i, r]
                for q in range(nxs):
                    xq = x[q]
                    for r in range(nxs):
                        p[r] += PhiT[g, q, r] * xq
                for j in range(nd):
                    acc = 0.0
                    for q in range(ndof):
                        acc += G[g, j, q] * (p[q] - x[q])
                    e[j] = acc
                    diff = c[j] - cc[j]
                    cbar = cc[j] + diff * beta[j]
                    c[j] = cc[j] + diff * alpha[j]
                    dl[j] = (cbar - cnom[b, j]) * inv_dt
                if nd == 1:
                    f[0] = -dl[0] * e[0] / (1.0 + dl[0] * S[g, 0, 0])
                else:
                    for j in range(nd):
                        for q in range(nd):
                            M[j, q] = dl[j] * S[g, j, q]
                        M[j, j] += 1.0
                        f[j] = -dl[j] * e[j]
                    _solve_small(M, f, nd)
                for r in range(nxs):
                    acc = p[r]
                    for j in range(nd):
                        acc += Gam[g, r, j] * f[j]
                    x[r] = acc
                X[b, i + 1] = x
                Cs[b, i + 1] = c
                # outputs at the sample
                for j in range(nd):
                    acc = 0.0
                    for q in range(ndof):
                        acc += G[g, j, q] * x[ndof + q]
                    gf[j] = -(c[j] - cnom[b, j]) * acc
                for o in range(ny):
                    acc = YR[b, i, o]
                    for q in range(nxs):
                        acc += Ox[g, o, q] * x[q]
                    for j in range(nd):
                        acc += Of[g, o, j] * gf[j]
                    y[o] = acc
                # ISO weighting, state-space form of the DF2T cascade
                w = Dk * y[0]
                for q in range(nzk):
                    w += Ck[q] * zk[q]
                for r in range(nzk):
                    acc = Bk[r] * y[0]
                    for q in range(nzk):
                        acc += Ak[r, q] * zk[q]
                    zn[r] = acc
                for r in range(nzk):
                    zk[r] = zn[r]
                W[b, i, 0] = w
                s_z += w * w
                w = Dx * y[1]
                for q in range(nzx):
                    w += Cx[q] * zx[q]
                for r in range(nzx):
                    acc = Bx[r] * y[1]
                    for q in range(nzx):
                        acc += Ax[r, q] * zx[q]
                    zn[r] = acc
                for r in range(nzx):
                    zx[r] = zn[r]
                W[b, i, 1] = w
                s_x += w * w
                for j in range(nd):
                    d = y[2 + j]
                    D[b, i, j] = d
                    o = abs(d) * inv_lim[j] - 1.0
                    if o > 0.0:
                        sums[b, 2 + j] += o * o
        sums[b, 0] = s_z
        sums[b, 1] = s_x


@numba.njit(cache=True)
def _backward(acts, n_sub, grp, Phi, G, Gam, S, Ox, Of, cnom, alpha, beta, cmin, cmax,
              half, inv_dt, Ak, Bk, Ck, Dk, Ax, Bx, Cx, Dx, inv_lim, X, Cs, W, D,
              kz, kx, kp, grad):  # pragma: no cover - numba
    """Adjoint sweep: grad (nb, ns, nd) of Σ_b Σ_i [kz_b a_wz² + kx_b a_wx² +
    kp_b Σ_j ((|Δ_j| inv_lim_j − 1)₊)²] with respect to the actions."""
    nb, ns, nd = acts.shape
    ny = Ox.shape[1]
    ndof = G.shape[2]
    nxs = Phi.shape[1]
    nzk = Ak.shape[0]
    nzx = Ax.shape[0]
    lam = np.empty(nxs)
    lam2 = np.empty(nxs)
    mu = np.empty(nd)
    ybar = np.empty(ny)
    gbar = np.empty(nd)
    cc = np.empty(nd)
    dl = np.empty(nd)
    h = np.empty(nd)
    v = np.empty(nd)
    Mt = np.empty((nd, nd))
    zbk = np.empty(nzk)
    zbx = np.empty(nzx)
    zn = np.empty(max(nzk, nzx))
    for b in range(nb):
        g = grp[b]
        lam[:] = 0.0
        mu[:] = 0.0
        zbk[:] = 0.0
        zbx[:] = 0.0
        for k in range(ns - 1, -1, -1):
            for j in range(nd):
                val = cmin[j] + (acts[b, k, j] + 1.0) * half[j]
                cc[j] = min(max(val, cmin[j]), cmax[j])
                grad[b, k, j] = 0.0
            for s in range(n_sub - 1, -1, -1):
                i = k * n_sub + s
                # ---- the sample after step i: filters' adjoints, then the outputs
                wb = 2.0 * kz[b] * W[b, i, 0]
                acc = Dk * wb
                for q in range(nzk):
                    acc += Bk[q] * zbk[q]
                ybar[0] = acc
                for r in range(nzk):
                    a2 = Ck[r] * wb
                    for q in range(nzk):
                        a2 += Ak[q, r] * zbk[q]
                    zn[r] = a2
                for r in range(nzk):
                    zbk[r] = zn[r]
                wb = 2.0 * kx[b] * W[b, i, 1]
                acc = Dx * wb
                for q in range(nzx):
                    acc += Bx[q] * zbx[q]
                ybar[1] = acc
                for r in range(nzx):
                    a2 = Cx[r] * wb
                    for q in range(nzx):
                        a2 += Ax[q, r] * zbx[q]
                    zn[r] = a2
                for r in range(nzx):
                    zbx[r] = zn[r]
                for j in range(nd):
                    d = D[b, i, j]
                    o = abs(d) * inv_lim[j] - 1.0
                    if o > 0.0:
                        ybar[2 + j] = 2.0 * kp[b] * o * inv_lim[j] * (1.0 if d > 0.0 else -1.0)
                    else:
                        ybar[2 + j] = 0.0
                for j in range(nd):
                    acc = 0.0
                    for o in range(ny):
                        acc += Of[g, o, j] * ybar[o]
                    gbar[j] = acc
                for o in range(ny):  # λ += Oxᵀ ȳ, row updates (each λ[q] summed over o
                    yo = ybar[o]     # ascending, as the column-dot form)
                    for q in range(nxs):
                        lam[q] += Ox[g, o, q] * yo
                for j in range(nd):
                    vel = 0.0
                    for q in range(ndof):
                        vel += G[g, j, q] * X[b, i + 1, ndof + q]
                    mu[j] -= vel * gbar[j]
                    fac = -(Cs[b, i + 1, j] - cnom[b, j]) * gbar[j]
                    for q in range(ndof):
                        lam[ndof + q] += G[g, j, q] * fac
                # ---- step i
                for j in range(nd):
                    diff = Cs[b, i, j] - cc[j]
                    cbar = cc[j] + diff * beta[j]
                    dl[j] = (cbar - cnom[b, j]) * inv_dt
                    acc = 0.0
                    for q in range(ndof):
                        acc += G[g, j, q] * (X[b, i + 1, q] - X[b, i, q])
                    h[j] = acc
                    acc = 0.0
                    for r in range(nxs):
                        acc += Gam[g, r, j] * lam[r]
                    v[j] = acc
                if nd == 1:
                    v[0] = v[0] / (1.0 + dl[0] * S[g, 0, 0])
                else:
                    for j in range(nd):
                        for q in range(nd):
                            Mt[j, q] = dl[q] * S[g, q, j]
                        Mt[j, j] += 1.0
                    _solve_small(Mt, v, nd)
                # ē = −δ ⊙ v enters p̄ (+Gᵀē) and x̄_i (−Gᵀē)
                for q in range(nxs):
                    lam2[q] = lam[q]
                for j in range(nd):
                    eb = -dl[j] * v[j]
                    for q in range(ndof):
                        lam2[q] += G[g, j, q] * eb
                # λ = Φᵀ λ2 as row updates (contiguous in q; each λ[q] summed over r ascending,
                # as the column-dot form)
                for q in range(nxs):
                    lam[q] = 0.0
                for r in range(nxs):
                    l2 = lam2[r]
                    for q in range(nxs):
                        lam[q] += Phi[g, r, q] * l2
                for j in range(nd):
                    eb = -dl[j] * v[j]
                    for q in range(ndof):
                        lam[q] -= G[g, j, q] * eb
                    cbb = -h[j] * v[j] * inv_dt
                    ccb = (1.0 - beta[j]) * cbb + (1.0 - alpha[j]) * mu[j]
                    mu[j] = beta[j] * cbb + alpha[j] * mu[j]
                    grad[b, k, j] += ccb * half[j]


# ---------------------------------------------------------------------- the problem
def _scenario_list(scenarios: Scenarios) -> list[tuple[int, dict[str, Any]]]:
    scen = [(int(s), dict(o)) for s, o in scenarios]
    if not scen:
        raise ValueError("need at least one scenario (seed, options)")
    return scen


def _as_task(task: RideTask | str) -> RideTask:
    return make_task(task) if isinstance(task, str) else task


def _comfort_weights(task: RideTask) -> tuple[float, float]:
    if task.target_metric not in _COMFORT_WEIGHTS:
        raise ValueError(f"the oracle optimises {', '.join(_COMFORT_WEIGHTS)}; task "
                         f"{task.name!r} targets {task.target_metric!r}")
    return _COMFORT_WEIGHTS[task.target_metric]


class OracleProblem:
    """The episodes of a task as one differentiable batch (module docstring).

    Args:
        task: the task (name or :class:`RideTask`); its roads/speeds/loads are replaced by
            each scenario's options, as in :func:`ride_env_agents.evaluation.rollout`.
        scenarios: ``(seed, options)`` per episode (batch members in this order).
        margin: the stroke penalty starts at ``margin`` × each damper's usable stroke.
        penalty: weight w of the stroke penalty.

    Attributes:
        n_episodes, n_steps, n_act: the action array's shape (episodes, control steps,
            dampers).
        passive_actions: (n_episodes, n_steps, n_act) float64, the actions commanding each
            damper's passive coefficient (the comfort normalisation).
        passive_comfort: (n_episodes,) mean of w_z a_wz² + w_x a_wx² of the passive run.
    """

    def __init__(self, task: RideTask | str, scenarios: Scenarios, *, margin: float = 0.9,
                 penalty: float = 100.0) -> None:
        task = make_task(_as_task(task), full_state=True, sensor_noise=0.0)
        self.task = task
        self.scenarios = _scenario_list(scenarios)
        if not (math.isfinite(margin) and 0.0 < margin <= 1.0):
            raise ValueError(f"margin must lie in (0, 1], got {margin!r}")
        if not (math.isfinite(penalty) and penalty >= 0.0):
            raise ValueError(f"penalty must be finite and >= 0, got {penalty!r}")
        self.margin = float(margin)
        self.penalty = float(penalty)
        self.w_z, self.w_x = _comfort_weights(task)
        n = len(self.scenarios)
        core = RideBatch(task, n)
        core.reset(list(range(n)), [np.random.default_rng(s) for s, _ in self.scenarios],
                   [o for _, o in self.scenarios])
        self.n_episodes = n
        self.n_steps = task.episode_steps
        self.n_sub = task.steps_per_action
        self.n_act = core.n_act
        self.dt_s = core.dt_s
        n_phys = self.n_steps * self.n_sub
        self.n_samples = n_phys
        sim = core.sim
        elements = [d.element for d in task.dampers]
        # configurations: the simulator's groups (distinct models) in order of appearance
        first, inverse = unique_members(core.model)
        umodel = core.model.select(first)
        self.group = np.ascontiguousarray(inverse[core.config_index], dtype=np.int64)
        dm = sim.discrete
        g = np.stack([umodel.elements[e].g for e in elements], axis=1)  # (n_g, nd, 15)
        self._G = np.ascontiguousarray(g, dtype=float)
        self._Phi = np.ascontiguousarray(dm.phi)
        self._PhiT = np.ascontiguousarray(np.transpose(dm.phi, (0, 2, 1)))
        self._Gam = np.ascontiguousarray(dm.gamma_f)
        gx = np.zeros((g.shape[0], self.n_act, _N_STATES))
        gx[:, :, :N_DOF] = g
        self._S = np.ascontiguousarray(gx @ dm.gamma_f)
        names = ["driver_vertical_acc", "driver_longitudinal_acc",
                 *[f"{e}_stroke" for e in elements]]
        ox, ou, ov, of = output_matrices(umodel, names, g)
        self._Ox, self._Of = np.ascontiguousarray(ox), np.ascontiguousarray(of)
        # damper constants (recomputed from the task's public DamperSpecs)
        self.c_min = np.array([d.c_min_N_s_per_m for d in task.dampers])
        self.c_max = np.array([d.c_max_N_s_per_m for d in task.dampers])
        self._half = 0.5 * (self.c_max - self.c_min)
        tau = np.array([d.tau_s for d in task.dampers])
        dt = self.dt_s
        with np.errstate(divide="ignore", over="ignore", invalid="ignore"):
            r = np.where(tau > 0.0, dt / np.where(tau > 0.0, tau, 1.0), np.inf)
            self._alpha = np.where(tau > 0.0, np.exp(-r), 0.0)
            self._beta = np.where(tau > 0.0, -np.expm1(-r) / r, 0.0)
        self.stroke_limit_m = np.array([d.stroke_limit_m for d in task.dampers])
        self.cnom = np.ascontiguousarray(core.c_passive[core.config_index], dtype=float)
        # start: the env's post-warm-up state, damper coefficients and filter states
        self._x0 = np.ascontiguousarray(sim.state)
        self._c0 = np.ascontiguousarray(np.clip(self.cnom, self.c_min, self.c_max))
        fs = sim.filter_state
        self._zk0 = np.ascontiguousarray(
            np.transpose(fs["driver_vertical_acc_wk"], (1, 0, 2)).reshape(n, -1))
        self._zx0 = np.ascontiguousarray(
            np.transpose(fs["driver_longitudinal_acc_wd"], (1, 0, 2)).reshape(n, -1))
        fs_hz = 1.0 / dt
        self._wk = sos_state_space(discrete_weighting_sos("Wk", fs_hz))
        self._wd = sos_state_space(discrete_weighting_sos("Wd", fs_hz))
        # road terms (independent of the commands)
        U = RoadReader(sim.road, dt, n_phys + 2).heights(np.zeros(n, dtype=np.int64),
                                                         n_phys + 2)  # (n, N+2, 5)
        gi = self.group
        self._R = np.ascontiguousarray(np.einsum("bia,bra->bir", U[:, :n_phys], dm.b0[gi])
                                       + np.einsum("bia,bra->bir", U[:, 1:n_phys + 1],
                                                   dm.b1[gi]))
        ud = (U[:, 2:] - U[:, :n_phys]) * (0.5 / dt)
        self._YR = np.ascontiguousarray(np.einsum("bia,boa->bio", U[:, 1:n_phys + 1], ou[gi])
                                        + np.einsum("bia,boa->bio", ud, ov[gi]))
        self.passive_actions = np.broadcast_to(
            (2.0 * (self.cnom - self.c_min) / (self.c_max - self.c_min) - 1.0)[:, None, :],
            (n, self.n_steps, self.n_act)).copy()
        # work arrays of the sweeps
        nd = self.n_act
        self._X = np.empty((n, n_phys + 1, _N_STATES))
        self._C = np.empty((n, n_phys + 1, nd))
        self._W = np.empty((n, n_phys, 2))
        self._D = np.empty((n, n_phys, nd))
        self._sums = np.empty((n, 2 + nd))
        self._grad = np.empty((n, self.n_steps, nd))
        self._last_key: bytes | None = None
        self.passive_comfort = np.ones(n)
        self.run(self.passive_actions)
        pc = (self.w_z * self._sums[:, 0] + self.w_x * self._sums[:, 1]) / n_phys
        if np.any(pc <= 0.0):
            raise ValueError("the passive comfort cost is zero on some episode; nothing to "
                             "optimise")
        self.passive_comfort = pc

    def subset(self, episodes: ArrayLike) -> OracleProblem:
        """The problem restricted to some episodes (indices, in the given order)."""
        idx = np.asarray(episodes, dtype=np.intp).reshape(-1)
        if idx.size == 0 or idx.min() < 0 or idx.max() >= self.n_episodes:
            raise ValueError(f"episodes must be indices in [0, {self.n_episodes - 1}], got "
                             f"{idx.tolist()}")
        sub = copy.copy(self)
        sub.scenarios = [self.scenarios[i] for i in idx]
        sub.n_episodes = int(idx.size)
        for name in ("group", "cnom", "_x0", "_c0", "_zk0", "_zx0", "_R", "_YR",
                     "passive_actions", "passive_comfort"):
            setattr(sub, name, np.ascontiguousarray(getattr(self, name)[idx]))
        n, nd = sub.n_episodes, self.n_act
        sub._X = np.empty((n, self.n_samples + 1, _N_STATES))
        sub._C = np.empty((n, self.n_samples + 1, nd))
        sub._W = np.empty((n, self.n_samples, 2))
        sub._D = np.empty((n, self.n_samples, nd))
        sub._sums = np.empty((n, 2 + nd))
        sub._grad = np.empty((n, self.n_steps, nd))
        sub._last_key = None
        return sub

    @property
    def shape(self) -> tuple[int, int, int]:
        """(n_episodes, n_steps, n_act): the shape of an action array."""
        return (self.n_episodes, self.n_steps, self.n_act)

    def check_actions(self, actions: ArrayLike) -> FloatArray:
        """Actions as a C-contiguous float64 array of :attr:`shape`; ValueError for a wrong
        shape, a non-finite entry or an entry outside [−1, 1]."""
        a = np.asarray(actions, dtype=np.float64)
        if a.shape != self.shape:
            raise ValueError(f"actions must have shape (n_episodes, n_steps, n_act) = "
                             f"{self.shape}, got {a.shape}")
        if not np.all(np.isfinite(a)):
            bad = tuple(int(v) for v in np.argwhere(~np.isfinite(a))[0])
            raise ValueError(f"action {a[bad]!r} at (episode, step, damper) = {bad} is not a "
                             "finite number; actions must lie in [-1, 1]")
        if a.min() < -1.0 or a.max() > 1.0:
            bad = tuple(int(v) for v in np.argwhere(np.abs(a) > 1.0)[0])
            raise ValueError(f"action {a[bad]!r} at (episode, step, damper) = {bad} is "
                             "outside [-1, 1]")
        return np.ascontiguousarray(a)

    def _mats(self) -> tuple[Any, ...]:
        Ak, Bk, Ck, Dk = self._wk
        Ax, Bx, Cx, Dx = self._wd
        return (self.group, self._Phi, self._G, self._Gam, self._S, self._Ox, self._Of,
                self.cnom, self._alpha, self._beta, self.c_min, self.c_max, self._half,
                1.0 / self.dt_s, Ak, Bk, Ck, Dk, Ax, Bx, Cx, Dx,
                1.0 / (self.margin * self.stroke_limit_m))

    def run(self, actions: ArrayLike) -> FloatArray:
        """Forward sweep; returns the sums (n_episodes, 2 + n_act): Σ a_wz², Σ a_wx² and
        per damper Σ ((|Δ|/(m·limit) − 1)₊)² over the episode's physics samples."""
        a = self.check_actions(actions)
        key = a.tobytes()
        if key != self._last_key:
            (grp, _Phi, G, Gam, S, Ox, Of, cnom, al, be, cmin, cmax, half, inv_dt,
             Ak, Bk, Ck, Dk, Ax, Bx, Cx, Dx, inv_lim) = self._mats()
            _forward(a, self.n_sub, self._x0, self._c0, self._zk0, self._zx0, self._R,
                     self._YR, grp, self._PhiT, G, Gam, S, Ox, Of, cnom, al, be, cmin, cmax, half,
                     inv_dt, Ak, Bk, Ck, Dk, Ax, Bx, Cx, Dx, inv_lim, self._X, self._C,
                     self._W, self._D, self._sums)
            self._last_key = key
        return self._sums.copy()

    def simulate(self, actions: ArrayLike) -> dict[str, FloatArray]:
        """The physics samples of a forward sweep: ``driver_vertical_acc_wk``,
        ``driver_longitudinal_acc_wd`` (m/s²) and ``<element>_stroke`` (m), each
        (n_episodes, n_samples), and the final ``state`` (n_episodes, 30)."""
        self.run(actions)
        out = {"driver_vertical_acc_wk": self._W[:, :, 0].copy(),
               "driver_longitudinal_acc_wd": self._W[:, :, 1].copy(),
               "state": self._X[:, -1].copy()}
        for j, d in enumerate(self.task.dampers):
            out[f"{d.element}_stroke"] = self._D[:, :, j].copy()
        return out

    def episode_objectives(self, actions: ArrayLike) -> FloatArray:
        """J_b of every episode (module docstring), (n_episodes,)."""
        s = self.run(actions)
        n = self.n_samples
        comfort = (self.w_z * s[:, 0] + self.w_x * s[:, 1]) / n / self.passive_comfort
        return comfort + self.penalty * s[:, 2:].sum(axis=1) / n

    def comfort_ratio(self, actions: ArrayLike) -> FloatArray:
        """Comfort cost relative to passive, (n_episodes,) (the target metric's square)."""
        s = self.run(actions)
        return (self.w_z * s[:, 0] + self.w_x * s[:, 1]) / self.n_samples / self.passive_comfort

    def objective_and_gradient(self, actions: ArrayLike, episodes: ArrayLike | None = None
                               ) -> tuple[float, FloatArray]:
        """Σ_b J_b over ``episodes`` (default all) and its gradient with respect to the
        actions, an array of :attr:`shape` (zero for the other episodes)."""
        a = self.check_actions(actions)
        J = self.episode_objectives(a)
        n = self.n_samples
        sel = np.ones(self.n_episodes) if episodes is None else np.zeros(self.n_episodes)
        if episodes is not None:
            sel[np.asarray(episodes, dtype=np.intp)] = 1.0
        kz = sel * self.w_z / (n * self.passive_comfort)
        kx = sel * self.w_x / (n * self.passive_comfort)
        kp = sel * self.penalty / n
        (grp, Phi, G, Gam, S, Ox, Of, cnom, al, be, cmin, cmax, half, inv_dt,
         Ak, Bk, Ck, Dk, Ax, Bx, Cx, Dx, inv_lim) = self._mats()
        _backward(a, self.n_sub, grp, Phi, G, Gam, S, Ox, Of, cnom, al, be, cmin, cmax, half,
                  inv_dt, Ak, Bk, Ck, Dk, Ax, Bx, Cx, Dx, inv_lim, self._X, self._C, self._W,
                  self._D, kz, kx, kp, self._grad)
        return float(np.dot(sel, J)), self._grad.copy()


# ---------------------------------------------------------------------- optimisation
@dataclass(frozen=True)
class OptimizeReport:
    """What :func:`optimize_episodes` did.

    Attributes:
        objective_before, objective_after: J_b per episode at the start and the end.
        comfort_ratio_after: comfort cost / passive per episode at the end.
        iterations, evaluations: L-BFGS-B iterations and objective evaluations.
        wall_s: wall-clock time (s).
        message: the optimiser's final message.
        penalty, margin: the stroke penalty's weight and start.
    """

    objective_before: FloatArray
    objective_after: FloatArray
    comfort_ratio_after: FloatArray
    iterations: int
    evaluations: int
    wall_s: float
    message: str
    penalty: float
    margin: float

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready summary."""
        return to_jsonable({f.name: getattr(self, f.name) for f in dataclasses.fields(self)})


def optimize_episodes(task: RideTask | str, scenarios: Scenarios,
                      init_actions: ArrayLike | None = None, *, maxiter: int = 200,
                      margin: float = 0.9, penalty: float = 100.0,
                      problem: OracleProblem | None = None,
                      episodes: ArrayLike | None = None,
                      progress: Callable[[int, float], None] | None = None,
                      precondition: bool = False
                      ) -> tuple[NDArray[np.float32], OptimizeReport]:
    """Optimise the actions of every episode (L-BFGS-B, bounds [−1, 1], analytic gradient).

    Args:
        task, scenarios: the episodes (as :func:`ride_env_agents.evaluation.rollout` takes them).
        init_actions: (n_episodes, n_steps, n_act) start (e.g. a classical controller's
            recorded actions, :func:`record_actions`); default: passive.
        maxiter: L-BFGS-B iterations.
        margin, penalty: the stroke penalty (module docstring).
        problem: a prepared :class:`OracleProblem` of the same task and scenarios (its
            margin and penalty are set to these).
        episodes: optimise only these episodes (indices); the others keep their start.
        progress: called with (iteration, objective) after every iteration.
        precondition: optimise each damper's commands in units scaled by
            ``s_j = max_k r_k / r_j``, ``r_j`` the RMS of the objective's gradient with
            respect to damper j's commands at the start (bounds ``±1/s_j``), so every
            damper's scaled gradient has the same RMS: the dampers' sensitivities differ by
            up to ~30x (AllDampers: seat against axles), which L-BFGS-B's scalar initial
            Hessian cannot see; the scaled problem reaches in ~100 iterations what the
            unscaled one reaches in 300 (docs/BENCHMARKS.md, issue 25). No effect with one
            damper (the same actions to the bit).

    Returns:
        The actions (n_episodes, n_steps, n_act) float32 (what the replay uses) and an
        :class:`OptimizeReport` (objectives of the float32 actions).
    """
    from scipy.optimize import Bounds, minimize

    if int(maxiter) < 0:
        raise ValueError(f"maxiter must be >= 0, got {maxiter!r}")
    t0 = time.perf_counter()
    if problem is None:
        problem = OracleProblem(task, scenarios, margin=margin, penalty=penalty)
    else:
        if not (math.isfinite(margin) and 0.0 < margin <= 1.0 and math.isfinite(penalty)
                and penalty >= 0.0):
            raise ValueError(f"need 0 < margin <= 1 and penalty >= 0, got {margin!r}, "
                             f"{penalty!r}")
        problem.margin, problem.penalty = float(margin), float(penalty)
        problem._last_key = None  # the stored sums depend on the margin
    a0 = (problem.passive_actions if init_actions is None
          else problem.check_actions(init_actions)).copy()
    sel = (np.arange(problem.n_episodes) if episodes is None
           else np.unique(np.asarray(episodes, dtype=np.intp)))
    before = problem.episode_objectives(a0)
    sub = problem if episodes is None else problem.subset(sel)
    shape_sel = sub.shape

    scale = np.ones(shape_sel)
    if precondition and problem.n_act > 1 and int(maxiter) > 0:
        _, g0 = sub.objective_and_gradient(a0[sel])
        rms = np.sqrt(np.mean(g0 ** 2, axis=(0, 1)))
        if np.all(rms > 0.0) and np.all(np.isfinite(rms)):
            scale = np.broadcast_to(rms.max() / rms, shape_sel).copy()
    sf = scale.ravel()

    def fun(z: FloatArray) -> tuple[float, FloatArray]:
        f, g = sub.objective_and_gradient(np.clip(z * sf, -1.0, 1.0).reshape(shape_sel))
        return f, g.ravel() * sf

    it = [0]

    def callback(z: FloatArray) -> None:
        it[0] += 1
        if progress is not None:
            progress(it[0], float(sub.episode_objectives(
                np.clip(z * sf, -1.0, 1.0).reshape(shape_sel)).sum()))

    z0 = a0[sel].ravel() / sf
    if int(maxiter) > 0:
        res = minimize(fun, z0, jac=True, method="L-BFGS-B", bounds=Bounds(-1.0 / sf, 1.0 / sf),
                       callback=callback,
                       options={"maxiter": int(maxiter), "maxfun": 2 * int(maxiter) + 20,
                                "ftol": 1e-13, "gtol": 1e-12, "maxcor": 20})
        z, nit, nfev, msg = res.x, int(res.nit), int(res.nfev), str(res.message)
    else:
        z, nit, nfev, msg = z0, 0, 0, "no iterations"
    out = a0.copy()
    out[sel] = np.clip(z * sf, -1.0, 1.0).reshape(shape_sel)
    a32 = out.astype(np.float32)
    a64 = a32.astype(np.float64)
    after = problem.episode_objectives(a64)
    ratio = problem.comfort_ratio(a64)
    rep = OptimizeReport(before, after, ratio, nit, nfev, time.perf_counter() - t0, msg,
                         problem.penalty, problem.margin)
    return a32, rep


# ---------------------------------------------------------------------- replay and recording
class ReplayController:
    """Open-loop replay of fixed actions: member b at its control step k gets
    ``actions[b, k]`` (members in scenario order), whatever the observation.

    Args:
        actions: (n_episodes, n_steps, n_act) actions in [−1, 1].
    """

    def __init__(self, actions: ArrayLike) -> None:
        a = np.asarray(actions)
        if a.ndim != 3 or a.shape[0] < 1 or a.shape[1] < 1 or a.shape[2] < 1:
            raise ValueError(f"actions must have shape (n_episodes, n_steps, n_act), got "
                             f"{a.shape}")
        if not np.all(np.isfinite(a)) or np.abs(a).max() > 1.0:
            raise ValueError("actions must be finite and lie in [-1, 1]")
        self.actions = a
        self.steps = np.zeros(a.shape[0], dtype=np.int64)

    def __call__(self, obs: ArrayLike, config_index: ArrayLike | None = None) -> FloatArray:
        n = np.shape(obs)[0]
        if n != self.actions.shape[0]:
            raise ValueError(f"replay of {self.actions.shape[0]} episodes got observations of "
                             f"{n} environments")
        if int(self.steps.max()) >= self.actions.shape[1]:
            raise ValueError(f"replay has {self.actions.shape[1]} control steps per episode; "
                             "the episode is longer")
        a = self.actions[np.arange(n), self.steps].astype(np.float64)
        self.steps += 1
        return a

    def reset(self, mask: ArrayLike | None = None) -> None:
        """Restart the replay of all members (or of the members where ``mask`` is True)."""
        if mask is None:
            self.steps[:] = 0
        else:
            self.steps[np.asarray(mask, dtype=bool)] = 0


def replay_spec(actions: ArrayLike, label: str = "replay", kind: str = "reference",
                params: Mapping[str, Any] | None = None) -> ControllerSpec:
    """A :class:`ControllerSpec` replaying ``actions`` (see :class:`ReplayController`)."""
    a = np.asarray(actions)
    ReplayController(a)  # validate now

    def build(core: RideBatch) -> ReplayController:
        if core.n != a.shape[0] or core.n_act != a.shape[2]:
            raise ValueError(f"the replay holds {a.shape[0]} episodes x {a.shape[2]} dampers; "
                             f"the batch has {core.n} x {core.n_act}")
        if core.task.episode_steps > a.shape[1]:
            raise ValueError(f"the replay holds {a.shape[1]} control steps; the episode has "
                             f"{core.task.episode_steps}")
        return ReplayController(a)

    return ControllerSpec(label, build, full_state=True, kind=kind, params=dict(params or {}))


class _Recorder:
    """Wraps a controller and logs its actions as the environment applies them."""

    def __init__(self, inner: Any, n: int, n_act: int, log: list[FloatArray]) -> None:
        self.inner, self.n, self.n_act, self.log = inner, n, n_act, log

    def __call__(self, obs: ArrayLike, config_index: ArrayLike | None = None) -> FloatArray:
        a = np.array(self.inner(obs, config_index), dtype=np.float64).reshape(self.n,
                                                                            self.n_act)
        np.clip(a, -1.0, 1.0, out=a)
        self.log.append(a.copy())
        return a

    def reset(self, mask: ArrayLike | None = None) -> None:
        self.inner.reset(mask)


def record_actions(task: RideTask | str, spec: ControllerSpec, scenarios: Scenarios
                   ) -> tuple[FloatArray, Rollout]:
    """Roll a controller out on the scenarios and log its (clipped) actions.

    Returns the actions (n_episodes, n_steps, n_act) float64 — replayed open loop they
    reproduce the run exactly — and the :class:`~ride_env_agents.evaluation.Rollout`.
    """
    log: list[FloatArray] = []

    def build(core: RideBatch) -> _Recorder:
        return _Recorder(spec.build(core), core.n, core.n_act, log)

    r = rollout(task, dataclasses.replace(spec, build=build), scenarios)
    return np.stack(log, axis=1), r


# ---------------------------------------------------------------------- cache
def default_cache_dir() -> Path:
    """``agents/oracle`` of the repository."""
    return Path(__file__).resolve().parent / "oracle"


def validation_cache_dir() -> Path:
    """``agents/oracle/validation``: the ceilings of the validation episodes
    (``scripts/compute_oracle.py --split validation``), the reference of training curves."""
    return default_cache_dir() / "validation"


#: Significant digits of every float in a cache key: far below any physical tolerance and far
#: above round-off, so the same vehicle gives the same key on every platform and version.
_KEY_DIGITS = 12

#: Config sections and fields that do not enter the ride model (the quasi-static roll model's
#: parameters; names and prose), left out of the key.
_KEY_SKIP = frozenset({"rollover", "name", "description", "unit", "provenance", "source",
                       "range"})


def _canonical(value: Any) -> Any:
    """Plain JSON types with every float as a decimal string of :data:`_KEY_DIGITS`
    significant digits (``-0.0`` as ``0``); mappings without the :data:`_KEY_SKIP` keys."""
    if isinstance(value, Mapping):
        return {str(k): _canonical(v) for k, v in value.items() if k not in _KEY_SKIP}
    if isinstance(value, (list, tuple)):
        return [_canonical(v) for v in value]
    if isinstance(value, (bool, np.bool_)):
        return bool(value)
    if isinstance(value, (int, np.integer)):
        return int(value)
    if isinstance(value, (float, np.floating)):
        x = float(value)
        if not np.isfinite(x):
            raise ValueError(f"a cache key cannot hold the non-finite value {x!r}")
        return format(x + 0.0, f".{_KEY_DIGITS}g")  # + 0.0: -0.0 -> 0.0
    if value is None or isinstance(value, str):
        return value
    raise TypeError(f"a cache key cannot hold {type(value).__name__} values")


def vehicle_fields(task: RideTask | str) -> dict[str, Any]:
    """What defines the task's vehicle, canonicalised (:func:`_canonical`): every resolved
    value of its config (the task's overrides applied; ``options.trailer_load`` is the
    scenarios' to choose) and the catalogue entries of the tire types it fits."""
    from ride_env.config import load_config, load_tire_catalogue, to_raw

    task = _as_task(task)
    cfg = load_config(task.config, overrides=dict(task.overrides) or None)
    raw = to_raw(cfg)
    raw["options"].pop("trailer_load", None)
    cat = load_tire_catalogue()
    types = sorted({raw["tires"][g]["type"] for g in ("steer", "drive", "trailer")})
    return {"config": _canonical(raw),
            "tires": {t: _canonical(to_raw(cat.tires[t])) for t in types},
            "tire_law": cat.law}


def cache_key(task: RideTask | str, scenarios: Scenarios) -> str:
    """sha256 of what defines the ceiling's physics, stable across platforms and versions.

    The key holds the cache format (:data:`_CACHE_VERSION`), the task's physics-relevant
    fields (dampers, rates, episode, events, target metric), the scenarios and the vehicle
    (:func:`vehicle_fields`: every resolved config value), with floats canonicalised to
    :data:`_KEY_DIGITS` significant digits. No computed matrix enters it: a key that hashed
    the model's float bytes changed with the BLAS and numpy builds (issue 22). What the key
    cannot see (a changed model equation) the replay check catches
    (:func:`verify_replay`).
    """
    task = _as_task(task)
    fields = {
        "version": _CACHE_VERSION,
        "vehicle": vehicle_fields(task),  # the config's name and overrides are in its values
        "dampers": [dataclasses.asdict(d) for d in task.dampers],
        "control_hz": task.control_hz, "physics_hz": task.physics_hz,
        "episode_s": task.episode_s, "warmup_s": task.warmup_s,
        "events": [repr(ev) for ev in task.events],
        "target_metric": task.target_metric,
        "scenarios": [[s, sorted(o.items())] for s, o in _scenario_list(scenarios)],
    }
    from ride_env.envs.tasks import resolve_vehicles

    fleet = resolve_vehicles(task)
    if fleet:  # a fleet task: its vehicles' overrides (the scenarios' "vehicle" picks one)
        fields["fleet"] = [sorted(v.items()) for v in fleet]
    if any(set(o) != {"road", "speed_m_s", "trailer_load"} for _, o in _scenario_list(scenarios)):
        # some episode draws its road, speed or load from the task's ranges
        fields["draws"] = [list(task.roads), list(task.speed_range_m_s), list(task.loads)]
    blob = json.dumps(_canonical(to_jsonable(fields)), sort_keys=True, separators=(",", ":"),
                      ensure_ascii=True)
    return hashlib.sha256(blob.encode("ascii")).hexdigest()


#: Largest relative difference between a replay's per-episode target metric and the one stored
#: with the cache that still counts as the same physics: round-off of another BLAS or numpy
#: is ~1e-12; any change of the vehicle or the model that matters is far above 1e-6.
REPLAY_RTOL = 1e-6


def stored_replay(path: str | Path) -> FloatArray | None:
    """The per-episode target metric of the replay stored beside a cache file (its JSON's
    ``replay.oracle``), or None when the metadata has none."""
    meta = Path(path).with_suffix(".json")
    try:
        info = json.loads(meta.read_text(encoding="utf-8"))
        values = info["replay"]["oracle"]
    except (OSError, ValueError, KeyError, TypeError):
        return None
    if isinstance(values, str):  # older metadata stored long lists as their repr
        try:
            values = json.loads(values)
        except ValueError:
            return None
    arr = np.asarray(values, dtype=float)
    return arr if arr.ndim == 1 and np.all(np.isfinite(arr)) else None


def verify_replay(path: str | Path, replayed: ArrayLike,
                  rtol: float = REPLAY_RTOL) -> str | None:
    """None when the replayed per-episode target metric matches the one stored with the
    cache (relative difference at most ``rtol``), else a one-line reason."""
    want = stored_replay(path)
    got = np.asarray(replayed, dtype=float)
    if want is None:
        return f"{Path(path).with_suffix('.json').name} stores no replay to check against"
    if want.shape != got.shape:
        return f"the replay has {got.size} episodes, the cache's metadata {want.size}"
    rel = np.abs(got - want) / np.maximum(np.abs(want), 1e-300)
    worst = int(np.argmax(rel))
    if rel[worst] > rtol:
        return (f"episode {worst}: the replay gives {got[worst]:.9g}, the cache's metadata "
                f"{want[worst]:.9g} (relative difference {rel[worst]:.1e} > {rtol:.0e}): the "
                "model changed since the ceiling was computed")
    return None


def _paths(task_name: str, cache_dir: str | Path | None) -> tuple[Path, Path]:
    d = Path(cache_dir) if cache_dir is not None else default_cache_dir()
    return d / f"{task_name}.npz", d / f"{task_name}.json"


def save_oracle(task: RideTask | str, scenarios: Scenarios, actions: ArrayLike,
                metadata: Mapping[str, Any] | None = None,
                cache_dir: str | Path | None = None, key: str | None = None
                ) -> tuple[Path, Path]:
    """Write the cache (``<Task>.npz`` with the float32 actions and the key, and
    ``<Task>.json`` with the metadata), atomically. Returns the two paths."""
    task = _as_task(task)
    scen = _scenario_list(scenarios)
    a = np.asarray(actions, dtype=np.float32)
    want = (len(scen), task.episode_steps, len(task.dampers))
    if a.shape != want:
        raise ValueError(f"actions must have shape {want}, got {a.shape}")
    key = key or cache_key(task, scen)
    npz, meta = _paths(task.name, cache_dir)
    npz.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=npz.parent, prefix=f".{npz.name}.", suffix=".tmp.npz")
    os.close(fd)
    try:
        np.savez_compressed(tmp, actions=a, key=np.array(key))
        umask = os.umask(0)
        os.umask(umask)
        os.chmod(tmp, 0o666 & ~umask)  # mkstemp creates 0600
        os.replace(tmp, npz)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise
    info = {"key": key, "task": task.name, "seeds": [s for s, _ in scen],
            "options": [o for _, o in scen], **dict(metadata or {})}
    atomic_write_json(meta, info)
    return npz, meta


def load_oracle(task: RideTask | str, scenarios: Scenarios,
                cache_dir: str | Path | None = None) -> NDArray[np.float32] | None:
    """The cached actions for exactly these task physics and scenarios, else None."""
    found = find_oracle(task, scenarios, cache_dir)
    return None if found is None else found[0]


def find_oracle(task: RideTask | str, scenarios: Scenarios,
                cache_dir: str | Path | None = None
                ) -> tuple[NDArray[np.float32], Path] | None:
    """The cached actions and their file for exactly these task physics and scenarios
    (the task's own file, else any in the folder with the same key), else None."""
    task = _as_task(task)
    scen = _scenario_list(scenarios)
    npz, _ = _paths(task.name, cache_dir)
    # the task's own file first, then any other: the key holds the physics, not the name
    # (a preview task shares the ceiling of the task with the same vehicle and episodes)
    others = sorted(p for p in npz.parent.glob("*.npz") if p != npz) if npz.parent.is_dir() \
        else []
    key = None
    for path in ([npz] if npz.exists() else []) + others:
        with np.load(path, allow_pickle=False) as data:
            if "key" not in data or "actions" not in data:
                continue
            stored = str(data["key"])
            key = cache_key(task, scen) if key is None else key
            if stored != key:
                continue
            actions = np.array(data["actions"], dtype=np.float32)
        if actions.shape == (len(scen), task.episode_steps, len(task.dampers)):
            return actions, path
    return None


def rekey_oracle(task: RideTask | str, scenarios: Scenarios,
                 cache_dir: str | Path | None = None) -> str:
    """Give the task's cache file the current :func:`cache_key` if its replay proves it holds
    the same physics: the stored actions are replayed through
    :func:`ride_env_agents.evaluation.rollout` and must reproduce the per-episode target metric
    stored in the metadata (:func:`verify_replay`). For caches keyed by an older scheme or
    on another platform; the actions are not changed. Returns a one-line report; raises
    ValueError when the file is missing, is for other scenarios, or its replay differs.
    """
    task = _as_task(task)
    scen = _scenario_list(scenarios)
    npz, meta_path = _paths(task.name, cache_dir)
    if not npz.exists():
        raise ValueError(f"{task.name}: no cache file {npz}")
    key = cache_key(task, scen)
    with np.load(npz, allow_pickle=False) as data:
        if "key" not in data or "actions" not in data:
            raise ValueError(f"{npz}: not an oracle cache (no 'key' or 'actions')")
        stored, actions = str(data["key"]), np.array(data["actions"], dtype=np.float32)
    if stored == key:
        return f"{task.name}: {npz.name} already has the current key"
    info = json.loads(meta_path.read_text(encoding="utf-8"))
    if info.get("seeds") != [s for s, _ in scen] or info.get("options") != [o for _, o in scen]:
        raise ValueError(f"{meta_path}: its seeds and options are not these scenarios")
    replay = rollout(task, replay_spec(actions, ORACLE_LABEL, ORACLE_KIND), scen)
    why = verify_replay(npz, replay.metrics[task.target_metric])
    if why is not None:
        raise ValueError(f"{task.name}: not re-keyed: {why}")
    meta = {k: v for k, v in info.items() if k not in ("key", "task", "seeds", "options")}
    meta["rekeyed"] = {"from_key": stored, "date": time.strftime("%Y-%m-%d"),
                       "replay_rtol": REPLAY_RTOL}
    save_oracle(task, scen, actions, meta, cache_dir, key=key)
    return f"{task.name}: re-keyed {npz.name} ({stored[:8]}... -> {key[:8]}...), replay verified"


def oracle_spec(task_name: RideTask | str, scenarios: Scenarios,
                cache_dir: str | Path | None = None) -> ControllerSpec | None:
    """The oracle as a :class:`ControllerSpec` (kind ``"oracle"``, label
    ``"oracle (clairvoyant)"``, ``full_state=True``) replaying the cached actions, or None
    when no cache exists for exactly this task's physics and these scenarios (in order:
    batch member b replays episode b)."""
    task = _as_task(task_name)
    found = find_oracle(task, scenarios, cache_dir)
    if found is None:
        return None
    actions, npz = found
    return replay_spec(actions, ORACLE_LABEL, ORACLE_KIND, {"cache": str(npz)})


def ceiling_reference(task: RideTask | str, scenarios: Scenarios,
                      cache_dir: str | Path | None = None) -> dict[str, Any] | None:
    """The references of the normalised score on these episodes: ``{"passive": (n,),
    "oracle": (n,), "cache": path}``, the task's target metric per episode of the passive
    vehicle and of the clairvoyant ceiling, or None when no ceiling is cached for exactly
    this task's physics and these scenarios.

    The cached actions are replayed (one :func:`rollout` of the episodes) and checked
    against the metrics stored with them (:func:`verify_replay`); a mismatch (the model
    changed since the ceiling was computed) is an error, not a silent reference. The
    passive values are those stored by :func:`compute_oracle` on the same episodes."""
    task = _as_task(task)
    scen = _scenario_list(scenarios)
    found = find_oracle(task, scen, cache_dir)
    if found is None:
        return None
    actions, npz = found
    r = rollout(task, replay_spec(actions), scen)
    oracle = np.asarray(r.metrics[task.target_metric], dtype=float)
    why = verify_replay(npz, oracle)
    if why is not None:
        raise ValueError(f"the ceiling cached in {npz} does not replay: {why}")
    try:
        info = json.loads(npz.with_suffix(".json").read_text(encoding="utf-8"))
        passive = np.asarray(info["replay"]["passive"], dtype=float)
    except (OSError, ValueError, KeyError, TypeError) as exc:
        raise ValueError(f"{npz.with_suffix('.json')} stores no passive replay: {exc}") from None
    if passive.shape != oracle.shape or not np.all(np.isfinite(passive)):
        raise ValueError(f"{npz.with_suffix('.json')}: its passive replay has "
                         f"{passive.size} values for {oracle.size} episodes")
    return {"passive": passive, "oracle": oracle, "cache": str(npz)}


# ---------------------------------------------------------------------- the whole procedure
def _target(r: Rollout, task: RideTask) -> FloatArray:
    return np.asarray(r.metrics[task.target_metric], dtype=float)


def compute_oracle(task: RideTask | str, scenarios: Scenarios, *,
                   init: Sequence[str] = ("clipped_lqr",), maxiter: int = 200,
                   margin: float = 0.9, penalty: float = 100.0, max_retries: int = 3,
                   tuned: Mapping[str, Any] | None = None,
                   progress: Callable[[int, float], None] | None = None,
                   log: Callable[[str], None] | None = None,
                   precondition: bool = False) -> dict[str, Any]:
    """Record the init controllers, pick the best per episode (by J_b), optimise, replay
    through :func:`ride_env_agents.evaluation.rollout`; episodes whose replay breaks the stroke
    limit (any damper beyond its usable stroke more than
    :data:`STROKE_EXCEEDANCE_LIMIT` of the samples) are re-optimised with a 10× penalty
    (up to ``max_retries`` times).

    Args:
        init: controller families of :mod:`ride_env_agents.tuning` (tuned parameters; ``passive``
            is the nominal vehicle) to start from.
        tuned: tuned parameters (default: ``configs/baselines/tuned.yaml``).
        precondition: scale each damper's commands (:func:`optimize_episodes`).

    Returns a dict: ``actions`` (float32), ``report`` (the last :class:`OptimizeReport`),
    per-episode ``passive``, ``init`` (the chosen starts' metric), ``oracle`` target
    metrics from the replays, ``init_family`` per episode, ``init_means`` per family,
    ``exceedance`` (replayed, per episode), ``penalty`` per episode, ``iterations``.
    """
    from ride_env_agents.tuning import load_tuned, make_spec

    say = log or (lambda s: None)
    task = _as_task(task)
    scen = _scenario_list(scenarios)
    t0 = time.perf_counter()
    tuned = load_tuned() if tuned is None else tuned
    entry = tuned.get(task.name, {}).get("controllers", {})
    problem = OracleProblem(task, scen, margin=margin, penalty=penalty)
    # the passive reference: on a fleet each vehicle's own (worn) dampers, as the problem's
    # objective and the benchmark's passive rows have it
    passive = record_actions(task, vehicle_passive_spec() if task.vehicles else _passive_spec(),
                             scen)[1]
    cands: list[tuple[str, FloatArray, Rollout]] = []
    for fam in init:
        params = None if fam == "passive" else entry.get(fam, {}).get("params")
        if fam not in ("passive",) and params is None:
            say(f"{task.name}: no tuned parameters for {fam!r}; its defaults are used")
        a, r = record_actions(task, make_spec(fam, params), scen)
        cands.append((fam, a, r))
        say(f"{task.name}: init {fam}: {task.target_metric} mean {_target(r, task).mean():.4f}")
    if not cands:
        cands.append(("passive", problem.passive_actions.copy(), passive))
    J = np.stack([problem.episode_objectives(a) for _, a, _ in cands])  # (n_fam, n_ep)
    best = J.argmin(axis=0)
    a0 = np.stack([cands[f][1][b] for b, f in enumerate(best)])
    init_metric = np.array([_target(cands[f][2], task)[b] for b, f in enumerate(best)])
    actions, rep = optimize_episodes(task, scen, a0, maxiter=maxiter, margin=margin,
                                     penalty=penalty, problem=problem, progress=progress,
                                     precondition=precondition)
    iterations = rep.iterations
    pen = np.full(len(scen), float(penalty))
    for attempt in range(max_retries + 1):
        replay = rollout(task, replay_spec(actions, ORACLE_LABEL, ORACLE_KIND), scen)
        exc = np.asarray(replay.metrics[EXCEEDANCE.key], dtype=float)
        bad = np.flatnonzero(exc > STROKE_EXCEEDANCE_LIMIT)
        if bad.size == 0 or attempt == max_retries:
            break
        say(f"{task.name}: episodes {bad.tolist()} exceed the stroke limit "
            f"(max {exc.max():.4f}); re-optimising them with a 10x penalty")
        pen[bad] *= 10.0
        new, rep2 = optimize_episodes(task, scen, actions, maxiter=max(maxiter // 2, 10),
                                      margin=margin, penalty=float(pen[bad].max()),
                                      problem=problem, episodes=bad, progress=progress,
                                      precondition=precondition)
        actions = new
        iterations += rep2.iterations
    problem.margin, problem.penalty = margin, penalty
    problem._last_key = None
    final_J = problem.episode_objectives(actions.astype(np.float64))
    return {"actions": actions, "report": rep, "passive": _target(passive, task),
            "init": init_metric, "init_family": [cands[f][0] for f in best],
            "init_means": {fam: float(_target(r, task).mean()) for fam, _, r in cands},
            "oracle": _target(replay, task), "exceedance": exc, "replay": replay,
            "penalty": pen, "iterations": iterations, "objective_init": J.min(axis=0),
            "objective_final": final_J, "wall_s": time.perf_counter() - t0}


def _passive_spec() -> ControllerSpec:
    from ride_env_agents.tuning import make_spec

    return make_spec("passive", label="passive")

