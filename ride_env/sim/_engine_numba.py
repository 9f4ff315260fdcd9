"""The force recursion of :mod:`ride_env.sim.engine` compiled with numba (optional).

Part 2 of a lifted block, per member: the lagged coefficients, the implicit force of every
step (closed form for one damper, Gaussian elimination with partial pivoting otherwise),
the deflections, the deflection rates and the sample forces ``h``. The same arithmetic as
:func:`ride_env.sim.engine._recursion_numpy`. ``cache=True`` keeps the compiled code next to
this module, so only the first use on a machine pays the compile.
"""

from __future__ import annotations

import numba
import numpy as np

__all__ = ["cascades", "recursion", "solve_small"]


@numba.njit(cache=True)
def solve_small(A: np.ndarray, b: np.ndarray, n: int, f: np.ndarray) -> None:  # pragma: no cover
    """Solve A f = b (n small) by Gaussian elimination with partial pivoting; A, b are
    overwritten, the solution is written into f."""
    for k in range(n):
        p = k
        best = abs(A[k, k])
        for i in range(k + 1, n):
            if abs(A[i, k]) > best:
                best = abs(A[i, k])
                p = i
        if p != k:
            for j in range(n):
                t = A[k, j]
                A[k, j] = A[p, j]
                A[p, j] = t
            t = b[k]
            b[k] = b[p]
            b[p] = t
        for i in range(k + 1, n):
            fac = A[i, k] / A[k, k]
            for j in range(k, n):
                A[i, j] -= fac * A[k, j]
            b[i] -= fac * b[k]
    for i in range(n - 1, -1, -1):
        s = b[i]
        for j in range(i + 1, n):
            s -= A[i, j] * f[j]
        f[i] = s / A[i, i]


@numba.njit(cache=True)
def recursion(P1, E, KV, S, group, cnom, alpha, beta, inv_dt, c, cmds, m):  # pragma: no cover
    """Part 2 of a block for every member; ``c`` (n, nd) is updated in place.

    P1 (n, nd + 2 m nd): ``[Δ_0 | D | Vp]``; E, KV (G, m, nd, nd); S (G, nd, nd); group (n,);
    cnom (G, nd); alpha, beta (nd,); cmds (mc, n, nd), step i uses ``cmds[min(i, mc − 1)]``.
    Returns F, H (n, m nd) and Δ, vel, c at the samples (n, nd, m).
    """
    n = P1.shape[0]
    nd = c.shape[1]
    mc = cmds.shape[0]
    F = np.empty((n, m * nd))
    H = np.empty((n, m * nd))
    Dl = np.empty((n, nd, m))
    Vl = np.empty((n, nd, m))
    Cl = np.empty((n, nd, m))
    r = np.empty(nd)
    dl = np.empty(nd)
    delta = np.empty(nd)
    f = np.empty(nd)
    A = np.empty((nd, nd))
    rhs = np.empty(nd)
    for b in range(n):
        g = group[b]
        for k in range(nd):
            delta[k] = P1[b, k]
        for i in range(m):
            ci = i if i < mc else mc - 1
            for k in range(nd):
                s = P1[b, nd + i * nd + k]
                for j in range(i):
                    for l in range(nd):
                        s += E[g, i - j, k, l] * F[b, j * nd + l]
                r[k] = s
                cc = cmds[ci, b, k]
                diff = c[b, k] - cc
                c_bar = cc + diff * beta[k]
                c[b, k] = cc + diff * alpha[k]
                dl[k] = (c_bar - cnom[g, k]) * inv_dt
            if nd == 1:
                f[0] = -dl[0] * r[0] / (1.0 + dl[0] * S[g, 0, 0])
            else:
                for k in range(nd):
                    for l in range(nd):
                        A[k, l] = dl[k] * S[g, k, l]
                    A[k, k] += 1.0
                    rhs[k] = -dl[k] * r[k]
                solve_small(A, rhs, nd, f)
            for k in range(nd):
                F[b, i * nd + k] = f[k]
            for k in range(nd):
                s = 0.0
                for l in range(nd):
                    s += S[g, k, l] * f[l]
                delta[k] = delta[k] + r[k] + s
                v = P1[b, nd + m * nd + i * nd + k]
                for j in range(i + 1):
                    for l in range(nd):
                        v += KV[g, i - j, k, l] * F[b, j * nd + l]
                H[b, i * nd + k] = -(c[b, k] - cnom[g, k]) * v
                Dl[b, k, i] = delta[k]
                Vl[b, k, i] = v
                Cl[b, k, i] = c[b, k]
    return F, H, Dl, Vl, Cl


@numba.njit(cache=True)
def cascades(src, sos, z, sum_sq):  # pragma: no cover - compiled
    """The ISO weighting cascades of a block, sample by sample, in sosfilt's arithmetic.

    src (n, n_iso, m) inputs; sos (n_iso, n_sections, 6) (identity padding sections);
    z (n_iso, n_sections, n, 2) states and sum_sq (n, n_iso) running sums, updated.
    Returns the weighted samples (n, n_iso, m).
    """
    n, n_iso, m = src.shape
    n_sec = sos.shape[1]
    w = np.empty((n, n_iso, m))
    for b in range(n):
        for q in range(n_iso):
            acc = 0.0
            for i in range(m):
                y = src[b, q, i]
                for k in range(n_sec):
                    out = sos[q, k, 0] * y + z[q, k, b, 0]
                    z[q, k, b, 0] = sos[q, k, 1] * y - sos[q, k, 4] * out + z[q, k, b, 1]
                    z[q, k, b, 1] = sos[q, k, 2] * y - sos[q, k, 5] * out
                    y = out
                w[b, q, i] = y
                acc += y * y
            sum_sq[b, q] += acc
    return w
