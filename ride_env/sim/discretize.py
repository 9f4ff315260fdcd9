"""Exact discretisation of the continuous model: ZOH on the state, FOH on the road.

The continuous model in first-order form (x = [X, Ẋ], 30 states) is

    ẋ = A x + B_u u + B_du u̇ + B_f f,

with u the road heights under the five axles and f optional force inputs (each acting
along an element's deflection vector g, B_f = [0; M⁻¹ g]). Over one step
``[t_k, t_k + dt]`` the road is taken piecewise linear between its samples (first-order
hold), so ``u̇ = (u_{k+1} − u_k)/dt`` is constant, and the forces are held constant.
With the augmented matrix (python-control's ``forced_response`` and scipy's
``cont2discrete(method="foh")`` use the same idea)

    Z = [[A, B_u, B_du, B_f],
         [0, 0,   I,    0  ],
         [0, 0,   0,    0  ],
         [0, 0,   0,    0  ]],   E = expm(Z dt),

the exact solution is ``x_{k+1} = Φ x_k + B0 u_k + B1 u_{k+1} + Γ_f f_k`` with
``Φ = E_xx``, ``B1 = E_xs / dt``, ``B0 = E_xu − B1`` and ``Γ_f = E_xf``. A piecewise-linear
road is therefore integrated exactly, whatever the step: the penalty springs of "rigid"
elements (modes of 5–16 kHz) are inside Φ and never restrict dt.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.linalg
from numpy.typing import NDArray

from ride_env.model import N_AXLES, N_DOF, VehicleModel

__all__ = ["DiscreteModel", "discretize", "output_matrices", "unique_members"]

FloatArray = NDArray[np.float64]
N_STATES = 2 * N_DOF


@dataclass(frozen=True)
class DiscreteModel:
    """Exact discrete-time matrices of a batch of configurations at step ``dt_s``.

    ``x_{k+1} = Φ x_k + B0 u_k + B1 u_{k+1} + Γ_f f_k`` (x: 30 states, u: road heights
    (m) under the 5 axles, f: forces (N) along the given deflection vectors).

    Attributes:
        dt_s: step (s).
        phi: (n, 30, 30) state transition Φ = e^{A dt}.
        b0, b1: (n, 30, 5) road input matrices (per metre of road height).
        gamma_f: (n, 30, n_f) force input matrix (per newton), n_f may be 0.
    """

    dt_s: float
    phi: FloatArray
    b0: FloatArray
    b1: FloatArray
    gamma_f: FloatArray


def discretize(model: VehicleModel, dt_s: float, force_g: FloatArray | None = None
               ) -> DiscreteModel:
    """Exact ZOH/FOH discretisation of every batch member (see module docstring).

    Args:
        model: batched vehicle model.
        dt_s: physics step (s), > 0.
        force_g: optional (n_batch, n_f, 15) deflection vectors g of force inputs: force
            input j (N) adds the generalised force ``g_j f_j`` to the right-hand side of
            M Ẍ + C Ẋ + K X = ... (a positive f_j acts like a negative spring force, i.e.
            it drives the deflection Δ_j = g_j·X up).
    """
    dt = float(dt_s)
    if not (np.isfinite(dt) and dt > 0.0):
        raise ValueError(f"dt_s must be finite and > 0 s, got {dt_s!r}")
    A, bu, bdu = model.state_space()
    ns, nd = 2 * model.n_dof, model.n_dof  # 30, 15 (more with frames.n_modes > 1)
    n = model.n_batch
    size = ns + 2 * N_AXLES
    Z = np.zeros((n, size, size))
    Z[:, :ns, :ns] = A
    iu = slice(ns, ns + N_AXLES)
    is_ = slice(ns + N_AXLES, ns + 2 * N_AXLES)
    Z[:, :ns, iu] = bu
    Z[:, :ns, is_] = bdu
    Z[:, iu, is_] = np.eye(N_AXLES)
    E = scipy.linalg.expm(Z * dt)
    phi = E[:, :ns, :ns].copy()
    b1 = E[:, :ns, is_] / dt
    b0 = E[:, :ns, iu] - b1
    nf = 0 if force_g is None else int(force_g.shape[1])
    gf = np.zeros((n, ns, nf))
    if nf:
        # a separate exponential, so that Φ, B0, B1 are bit-identical with and without
        # force inputs (passive equivalence of the semi-active simulation)
        assert force_g is not None
        minv = np.linalg.inv(model.M)
        Zf = np.zeros((n, ns + nf, ns + nf))
        Zf[:, :ns, :ns] = A
        Zf[:, nd:ns, ns:] = minv @ np.swapaxes(force_g, 1, 2)
        gf = scipy.linalg.expm(Zf * dt)[:, :ns, ns:].copy()
    return DiscreteModel(dt_s=dt, phi=phi, b0=b0, b1=b1, gamma_f=gf)


def unique_members(model: VehicleModel) -> tuple[NDArray[np.intp], NDArray[np.intp]]:
    """Indices of the distinct configurations of a batch and the member → distinct map.

    Two members are the same configuration when M, C, K, A_r and B_r are bit-identical.
    Returns ``(first, inverse)``: ``first[g]`` is a member index of distinct configuration
    g, and ``inverse[b]`` the distinct configuration of member b.
    """
    n = model.n_batch
    key = np.concatenate([a.reshape(n, -1) for a in (model.M, model.C, model.K, model.Ar,
                                                      model.Br)], axis=1)
    _, first, inverse = np.unique(key, axis=0, return_index=True, return_inverse=True)
    order = np.argsort(first)  # keep groups in order of first appearance
    rank = np.empty_like(order)
    rank[order] = np.arange(order.size)
    return first[order], rank[inverse.reshape(-1)]


def output_matrices(model: VehicleModel, names: list[str] | tuple[str, ...],
                    force_g: FloatArray | None = None
                    ) -> tuple[FloatArray, FloatArray, FloatArray, FloatArray]:
    """Linear maps of model outputs onto state, road and force inputs.

    ``y = Ox x + Ou u + Ov u̇ + Of f`` for the outputs ``names`` of
    :meth:`VehicleModel.outputs` (x = [X, Ẋ], u the road heights (m) under the five axles,
    f the forces (N) along ``force_g`` as in :func:`discretize`), with Ẍ substituted from
    the equations of motion M Ẍ = −C Ẋ − K X + B_r u + A_r u̇ + Σ g_j f_j.

    Returns Ox (n, ny, 30), Ou (n, ny, 5), Ov (n, ny, 5), Of (n, ny, n_f).
    """
    n = model.n_batch
    ny = len(names)
    nf = 0 if force_g is None else int(force_g.shape[1])
    specs = model.outputs(list(names)) if ny else []
    minv = np.linalg.inv(model.M)
    ox = np.zeros((n, ny, 2 * model.n_dof))
    ou = np.zeros((n, ny, N_AXLES))
    ov = np.zeros((n, ny, N_AXLES))
    of = np.zeros((n, ny, nf))
    for i, s in enumerate(specs):
        cam = np.einsum("bi,bij->bj", s.ca, minv)  # (n, 15)
        ox[:, i, :model.n_dof] = s.cx - np.einsum("bj,bjk->bk", cam, model.K)
        ox[:, i, model.n_dof:] = s.cv - np.einsum("bj,bjk->bk", cam, model.C)
        ou[:, i] = s.du + np.einsum("bj,bjn->bn", cam, model.Br)
        ov[:, i] = s.dv + np.einsum("bj,bjn->bn", cam, model.Ar)
        if nf:
            assert force_g is not None
            of[:, i] = np.einsum("bj,bdj->bd", cam, force_g)
    return ox, ou, ov, of
