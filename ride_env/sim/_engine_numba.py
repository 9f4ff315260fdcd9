"""The compiled parts of :mod:`ride_env.sim.engine` (numba, optional at run time).

* :func:`recursion`: part 2 of a lifted block (the lagged coefficients, the implicit force
  of every step, the deflections, the deflection rates and the sample forces ``h``), with
  the members on the last axis so the loops vectorise; the arithmetic of
  :func:`ride_env.sim.engine._recursion_numpy`;
* :func:`cascades`: the ISO weighting cascades, sosfilt's arithmetic;
* :func:`advance_members`: a whole block of a small batch in one call (single envs),
  with :func:`recursion_member`, the recursion's scalar form for one member;
* ``advance_chunks``: a whole block of a larger batch in chunks of members, and
  ``advance_chunks_threaded``, the same with the chunks spread over numba's threads;
* :func:`road_heights`: the road under every axle, :meth:`RoadInput.heights_at`'s
  arithmetic. ``cache=True`` keeps the compiled code next to
this module, so only the first use on a machine pays the compile.
"""

from __future__ import annotations

import numba
import numpy as np
from llvmlite import binding as _llvm
from llvmlite import ir
from numba import types
from numba.core import cgutils
from numba.extending import intrinsic

#: LLVM's prefetch intrinsic (opaque pointers from LLVM 15 on)
_PREFETCH_NAME = "llvm.prefetch.p0" if _llvm.llvm_version_info[0] >= 15 else "llvm.prefetch.p0i8"

__all__ = ["advance_chunks", "advance_chunks_threaded", "advance_members", "cascades",
           "recursion", "recursion_member", "road_heights", "road_window"]


@numba.njit(cache=True, error_model="numpy")
def recursion(P1T, E, KV, S, cnom, alpha, beta, inv_dt, cT, cmdT, m):  # pragma: no cover
    """Part 2 for the members of one group, members last (the loops over them vectorise).

    The arguments and results of :func:`ride_env.sim.engine._recursion_numpy`: P1T
    (nd + 2 m nd, n); E, KV (m, nd, nd), S (nd, nd), cnom (nd,) the group's matrices; cT
    (nd, n) updated in place; cmdT (mc, nd, n). The force solve is Gaussian elimination
    without pivoting: the caller guarantees ``I + diag(δ) S`` diagonally dominant by a wide
    margin (:attr:`BlockPlan.dominant`), where partial pivoting would never swap.
    Returns F, H, Δ, vel, c at the samples, each (m, nd, n).
    """
    nd, n = cT.shape
    mc = cmdT.shape[0]
    F = np.empty((m, nd, n))
    H = np.empty((m, nd, n))
    Dl = np.empty((m, nd, n))
    Vl = np.empty((m, nd, n))
    Cl = np.empty((m, nd, n))
    if nd == 4:
        _recursion4(P1T, E, KV, S, cnom, alpha, beta, inv_dt, cT, cmdT, m, F, H, Dl, Vl, Cl)
        return F, H, Dl, Vl, Cl
    r = np.empty((nd, n))
    dl = np.empty((nd, n))
    A = np.empty((nd, nd, n))
    rhs = np.empty((nd, n))
    tmp = np.empty(n)
    delta = np.empty((nd, n))
    for k in range(nd):
        for b in range(n):
            delta[k, b] = P1T[k, b]
    for i in range(m):
        ci = i if i < mc else mc - 1
        for k in range(nd):
            for b in range(n):
                r[k, b] = P1T[nd + i * nd + k, b]
            for j in range(i):
                for l in range(nd):
                    e = E[i - j, k, l]
                    for b in range(n):
                        r[k, b] += e * F[j, l, b]
        for k in range(nd):
            bk, ak, nk = beta[k], alpha[k], cnom[k]
            for b in range(n):
                cc = cmdT[ci, k, b]
                diff = cT[k, b] - cc
                c_bar = cc + diff * bk
                cT[k, b] = cc + diff * ak
                dl[k, b] = (c_bar - nk) * inv_dt
        if nd == 1:
            s00 = S[0, 0]
            for b in range(n):
                F[i, 0, b] = -dl[0, b] * r[0, b] / (1.0 + dl[0, b] * s00)
        else:
            for k in range(nd):
                for l in range(nd):
                    skl = S[k, l]
                    for b in range(n):
                        A[k, l, b] = dl[k, b] * skl
                for b in range(n):
                    A[k, k, b] += 1.0
                    rhs[k, b] = -dl[k, b] * r[k, b]
            for p in range(nd):
                for q in range(p + 1, nd):
                    for b in range(n):
                        tmp[b] = A[q, p, b] / A[p, p, b]
                    for c in range(p, nd):
                        for b in range(n):
                            A[q, c, b] -= tmp[b] * A[p, c, b]
                    for b in range(n):
                        rhs[q, b] -= tmp[b] * rhs[p, b]
            for p in range(nd - 1, -1, -1):
                for b in range(n):
                    tmp[b] = rhs[p, b]
                for c in range(p + 1, nd):
                    for b in range(n):
                        tmp[b] -= A[p, c, b] * F[i, c, b]
                for b in range(n):
                    F[i, p, b] = tmp[b] / A[p, p, b]
        for k in range(nd):
            for b in range(n):
                tmp[b] = 0.0
            for l in range(nd):
                skl = S[k, l]
                for b in range(n):
                    tmp[b] += skl * F[i, l, b]
            for b in range(n):
                delta[k, b] = delta[k, b] + r[k, b] + tmp[b]
                Dl[i, k, b] = delta[k, b]
                Vl[i, k, b] = P1T[nd + (m + i) * nd + k, b]
            for j in range(i + 1):
                for l in range(nd):
                    e = KV[i - j, k, l]
                    for b in range(n):
                        Vl[i, k, b] += e * F[j, l, b]
            nk = cnom[k]
            for b in range(n):
                Cl[i, k, b] = cT[k, b]
                H[i, k, b] = -(cT[k, b] - nk) * Vl[i, k, b]
    return F, H, Dl, Vl, Cl


@numba.njit(cache=True, error_model="numpy", inline="always")
def _rows4(r, e, f, n):  # pragma: no cover - compiled
    """``r[k] += e[k, l] f[l]`` for four rows, l = 0 .. 3 in order (each member's four
    forces loaded once, the four sums kept in registers)."""
    e00, e01, e02, e03 = e[0, 0], e[0, 1], e[0, 2], e[0, 3]
    e10, e11, e12, e13 = e[1, 0], e[1, 1], e[1, 2], e[1, 3]
    e20, e21, e22, e23 = e[2, 0], e[2, 1], e[2, 2], e[2, 3]
    e30, e31, e32, e33 = e[3, 0], e[3, 1], e[3, 2], e[3, 3]
    f0, f1, f2, f3 = f[0], f[1], f[2], f[3]
    r0, r1, r2, r3 = r[0], r[1], r[2], r[3]
    for b in range(n):
        x0, x1, x2, x3 = f0[b], f1[b], f2[b], f3[b]
        r0[b] = (((r0[b] + e00 * x0) + e01 * x1) + e02 * x2) + e03 * x3
        r1[b] = (((r1[b] + e10 * x0) + e11 * x1) + e12 * x2) + e13 * x3
        r2[b] = (((r2[b] + e20 * x0) + e21 * x1) + e22 * x2) + e23 * x3
        r3[b] = (((r3[b] + e30 * x0) + e31 * x1) + e32 * x2) + e33 * x3


@numba.njit(cache=True, error_model="numpy", inline="always")
def _rows4x2(r, e, f, g, h, n):  # pragma: no cover - compiled
    """:func:`_rows4` with ``e, f`` then ``g, h`` (the same sums in the same order, each
    row loaded and stored once for eight forces)."""
    e00, e01, e02, e03 = e[0, 0], e[0, 1], e[0, 2], e[0, 3]
    e10, e11, e12, e13 = e[1, 0], e[1, 1], e[1, 2], e[1, 3]
    e20, e21, e22, e23 = e[2, 0], e[2, 1], e[2, 2], e[2, 3]
    e30, e31, e32, e33 = e[3, 0], e[3, 1], e[3, 2], e[3, 3]
    g00, g01, g02, g03 = g[0, 0], g[0, 1], g[0, 2], g[0, 3]
    g10, g11, g12, g13 = g[1, 0], g[1, 1], g[1, 2], g[1, 3]
    g20, g21, g22, g23 = g[2, 0], g[2, 1], g[2, 2], g[2, 3]
    g30, g31, g32, g33 = g[3, 0], g[3, 1], g[3, 2], g[3, 3]
    f0, f1, f2, f3 = f[0], f[1], f[2], f[3]
    h0, h1, h2, h3 = h[0], h[1], h[2], h[3]
    r0, r1, r2, r3 = r[0], r[1], r[2], r[3]
    for b in range(n):
        x0, x1, x2, x3 = f0[b], f1[b], f2[b], f3[b]
        y0, y1, y2, y3 = h0[b], h1[b], h2[b], h3[b]
        r0[b] = ((((((r0[b] + e00 * x0) + e01 * x1) + e02 * x2) + e03 * x3) + g00 * y0)
                 + g01 * y1 + g02 * y2 + g03 * y3)
        r1[b] = ((((((r1[b] + e10 * x0) + e11 * x1) + e12 * x2) + e13 * x3) + g10 * y0)
                 + g11 * y1 + g12 * y2 + g13 * y3)
        r2[b] = ((((((r2[b] + e20 * x0) + e21 * x1) + e22 * x2) + e23 * x3) + g20 * y0)
                 + g21 * y1 + g22 * y2 + g23 * y3)
        r3[b] = ((((((r3[b] + e30 * x0) + e31 * x1) + e32 * x2) + e33 * x3) + g30 * y0)
                 + g31 * y1 + g32 * y2 + g33 * y3)


@numba.njit(cache=True, error_model="numpy")
def _recursion4(P1T, E, KV, S, cnom, alpha, beta, inv_dt, cT, cmdT, m, F, H, Dl, Vl,
                Cl):  # pragma: no cover - compiled
    """:func:`recursion` for four dampers, the four rows of every member register-blocked:
    each loop over the members updates all four rows at once (one load of each force for
    four multiply-adds), the force solve one straight-line body per member. The same
    operations in the same order as the general loops (bit for bit)."""
    n = cT.shape[1]
    mc = cmdT.shape[0]
    r = np.empty((4, n))
    dl = np.empty((4, n))
    delta = np.empty((4, n))
    s00, s01, s02, s03 = S[0, 0], S[0, 1], S[0, 2], S[0, 3]
    s10, s11, s12, s13 = S[1, 0], S[1, 1], S[1, 2], S[1, 3]
    s20, s21, s22, s23 = S[2, 0], S[2, 1], S[2, 2], S[2, 3]
    s30, s31, s32, s33 = S[3, 0], S[3, 1], S[3, 2], S[3, 3]
    for k in range(4):
        for b in range(n):
            delta[k, b] = P1T[k, b]
    for i in range(m):
        ci = i if i < mc else mc - 1
        o = 4 + i * 4
        for b in range(n):
            r[0, b] = P1T[o, b]
            r[1, b] = P1T[o + 1, b]
            r[2, b] = P1T[o + 2, b]
            r[3, b] = P1T[o + 3, b]
        j = 0
        while j + 1 < i:
            _rows4x2(r, E[i - j], F[j], E[i - j - 1], F[j + 1], n)
            j += 2
        if j < i:
            _rows4(r, E[i - j], F[j], n)
        for k in range(4):
            bk, ak, nk = beta[k], alpha[k], cnom[k]
            for b in range(n):
                cc = cmdT[ci, k, b]
                diff = cT[k, b] - cc
                c_bar = cc + diff * bk
                cT[k, b] = cc + diff * ak
                dl[k, b] = (c_bar - nk) * inv_dt
        for b in range(n):
            d0, d1, d2, d3 = dl[0, b], dl[1, b], dl[2, b], dl[3, b]
            a00 = d0 * s00 + 1.0
            a01 = d0 * s01
            a02 = d0 * s02
            a03 = d0 * s03
            a10 = d1 * s10
            a11 = d1 * s11 + 1.0
            a12 = d1 * s12
            a13 = d1 * s13
            a20 = d2 * s20
            a21 = d2 * s21
            a22 = d2 * s22 + 1.0
            a23 = d2 * s23
            a30 = d3 * s30
            a31 = d3 * s31
            a32 = d3 * s32
            a33 = d3 * s33 + 1.0
            q0 = -d0 * r[0, b]
            q1 = -d1 * r[1, b]
            q2 = -d2 * r[2, b]
            q3 = -d3 * r[3, b]
            # p = 0
            t = a10 / a00
            a11 -= t * a01
            a12 -= t * a02
            a13 -= t * a03
            q1 -= t * q0
            t = a20 / a00
            a21 -= t * a01
            a22 -= t * a02
            a23 -= t * a03
            q2 -= t * q0
            t = a30 / a00
            a31 -= t * a01
            a32 -= t * a02
            a33 -= t * a03
            q3 -= t * q0
            # p = 1
            t = a21 / a11
            a22 -= t * a12
            a23 -= t * a13
            q2 -= t * q1
            t = a31 / a11
            a32 -= t * a12
            a33 -= t * a13
            q3 -= t * q1
            # p = 2
            t = a32 / a22
            a33 -= t * a23
            q3 -= t * q2
            f3 = q3 / a33
            f2 = (q2 - a23 * f3) / a22
            f1 = ((q1 - a12 * f2) - a13 * f3) / a11
            f0 = (((q0 - a01 * f1) - a02 * f2) - a03 * f3) / a00
            F[i, 0, b] = f0
            F[i, 1, b] = f1
            F[i, 2, b] = f2
            F[i, 3, b] = f3
        for b in range(n):
            f0, f1, f2, f3 = F[i, 0, b], F[i, 1, b], F[i, 2, b], F[i, 3, b]
            delta[0, b] = delta[0, b] + r[0, b] + ((((0.0 + s00 * f0) + s01 * f1) + s02 * f2)
                                                   + s03 * f3)
            delta[1, b] = delta[1, b] + r[1, b] + ((((0.0 + s10 * f0) + s11 * f1) + s12 * f2)
                                                   + s13 * f3)
            delta[2, b] = delta[2, b] + r[2, b] + ((((0.0 + s20 * f0) + s21 * f1) + s22 * f2)
                                                   + s23 * f3)
            delta[3, b] = delta[3, b] + r[3, b] + ((((0.0 + s30 * f0) + s31 * f1) + s32 * f2)
                                                   + s33 * f3)
            Dl[i, 0, b] = delta[0, b]
            Dl[i, 1, b] = delta[1, b]
            Dl[i, 2, b] = delta[2, b]
            Dl[i, 3, b] = delta[3, b]
        ov = 4 + (m + i) * 4
        for b in range(n):
            r[0, b] = P1T[ov, b]
            r[1, b] = P1T[ov + 1, b]
            r[2, b] = P1T[ov + 2, b]
            r[3, b] = P1T[ov + 3, b]
        j = 0
        while j + 1 < i + 1:
            _rows4x2(r, KV[i - j], F[j], KV[i - j - 1], F[j + 1], n)
            j += 2
        if j < i + 1:
            _rows4(r, KV[i - j], F[j], n)
        for k in range(4):
            nk = cnom[k]
            for b in range(n):
                v = r[k, b]
                Vl[i, k, b] = v
                Cl[i, k, b] = cT[k, b]
                H[i, k, b] = -(cT[k, b] - nk) * v


@numba.njit(cache=True, error_model="numpy")
def cascades(src, sos, z, sum_sq):  # pragma: no cover - compiled
    """The ISO weighting cascades of a block, sample by sample, in sosfilt's arithmetic.

    src (n, n_iso, m) inputs; sos (n_iso, n_sections, 6) (identity padding sections);
    z (n_iso, n_sections, n, 2) states and sum_sq (n, n_iso) running sums, updated.
    Returns the weighted samples (n, n_iso, m).
    """
    n, n_iso, m = src.shape
    w = np.empty((n, n_iso, m))
    for b in range(n):
        for q in range(n_iso):
            sum_sq[b, q] += _cascade_one(sos, z, q, b, src[b, q], w[b, q])
    return w


@numba.njit(cache=True, error_model="numpy", inline="always")
def _cascade_one(sos, z, q, b, x, w):  # pragma: no cover - compiled
    """Cascade q of member b over the samples x (m,) into w (m,), sosfilt's arithmetic on
    the states z[q, :, b]; returns the sum of the squared outputs."""
    acc = 0.0
    for i in range(x.shape[0]):
        y = x[i]
        for k in range(sos.shape[1]):
            out = sos[q, k, 0] * y + z[q, k, b, 0]
            z[q, k, b, 0] = sos[q, k, 1] * y - sos[q, k, 4] * out + z[q, k, b, 1]
            z[q, k, b, 1] = sos[q, k, 2] * y - sos[q, k, 5] * out
            y = out
        w[i] = y
        acc += y * y
    return acc


@intrinsic
def _prefetch(typingctx, arr, i, j):  # pragma: no cover - compiled
    """Prefetch the cache line of ``arr[i, j]`` (a 2-D array) for reading (a hint only:
    no effect on any result)."""
    sig = types.void(arr, i, j)

    def codegen(context, builder, signature, args):  # type: ignore[no-untyped-def]
        aryty = signature.args[0]
        ary = context.make_array(aryty)(context, builder, args[0])
        ptr = cgutils.get_item_pointer(context, builder, aryty, ary, [args[1], args[2]],
                                       wraparound=False)
        i8p = ir.IntType(8).as_pointer()
        i32 = ir.IntType(32)
        fnty = ir.FunctionType(ir.VoidType(), [i8p, i32, i32, i32])
        fn = cgutils.get_or_insert_function(builder.module, fnty, _PREFETCH_NAME)
        builder.call(fn, [builder.bitcast(ptr, i8p), i32(0), i32(3), i32(1)])
        return context.get_dummy_value()

    return sig, codegen


#: members ahead whose road lines :func:`road_heights` prefetches
ROAD_PREFETCH_AHEAD = 4


@numba.njit(cache=True, error_model="numpy")
def _prefetch_lines(z, axle_dist, bp, x0, inv_d, span, nxp, per):  # pragma: no cover
    """The prefetches of :func:`_road_prefetch` (few arguments: a cheap call)."""
    for a in range(axle_dist.shape[1]):
        i0 = np.int64(np.floor(x0 - axle_dist[bp, a] * inv_d))
        if per and not (0 <= i0 < nxp):
            i0 = i0 % nxp  # (rare: the block near a wrap)
        for o in range(0, span + 8, 8):
            ii = i0 + o
            if per and ii >= nxp:
                ii -= nxp
            if 0 <= ii < nxp:
                _prefetch(z, bp, ii)


@numba.njit(cache=True, error_model="numpy", inline="always")
def _road_prefetch(z, x_first, dx, n_x, periodic, x_start, speed, axle_dist, k0, n_steps,
                   dt, bp):  # pragma: no cover - compiled
    """Prefetch the profile lines member bp will read (approximate positions, a
    reciprocal for the division: a hint, no effect on any result). Straight-line code
    inlined (its array references pair up and cancel), the loops in a call."""
    nxp = n_x[bp]
    inv_d = 1.0 / dx[bp]
    x0 = (x_start[bp] + speed[bp] * (k0[bp] * dt) - x_first[bp]) * inv_d
    span = np.int64(speed[bp] * dt * n_steps * inv_d) + 2
    if abs(x0) < 1e15 and 0 <= span < nxp:
        _prefetch_lines(z, axle_dist, bp, x0, inv_d, span, nxp, periodic[bp])


@numba.njit(cache=True, error_model="numpy")
def _road_member(z, x_first, dx, n_x, periodic, x_start, speed, axle_dist, k0, n_steps, dt,
                 b, s, x1, out):  # pragma: no cover - compiled
    """Member b's heights into out[b] (out (n, n_steps, 5); s (n_steps * 5,), x1
    (n_steps,) work arrays); False when its finite profile does not cover a position.

    The positions of all axles first (axle by axle: the divisions vectorise), one check
    that no axle wraps in this block (the positions are monotonic in j: the ends of each
    axle's run bound it), then the reads.
    """
    nx = n_x[b]
    fnx = float(nx)
    xs = x_start[b]
    sp = speed[b]
    xf = x_first[b]
    d = dx[b]
    kb = k0[b]
    n_ax = axle_dist.shape[1]
    for j in range(n_steps):
        t = (kb + j) * dt
        x1[j] = xs + sp * t
    for a in range(n_ax):
        ad = axle_dist[b, a]
        o = a * n_steps
        for j in range(n_steps):
            s[o + j] = ((x1[j] - ad) - xf) / d
    per = periodic[b]
    if per:
        lo = min(s[0], s[n_steps - 1])
        hi = max(s[0], s[n_steps - 1])
        for a in range(1, n_ax):
            o = a * n_steps
            lo = min(lo, min(s[o], s[o + n_steps - 1]))
            hi = max(hi, max(s[o], s[o + n_steps - 1]))
        if lo >= 0.0 and np.floor(hi) + 1.0 < fnx:
            # no wrap in this block: the arithmetic below with q = 0 (w = fl, i1 = i + 1);
            # unsigned indices (all >= 0 here): no negative-index wrap-around in the reads
            for a in range(n_ax):
                o = a * n_steps
                for j in range(n_steps):
                    sj = s[o + j]
                    fl = np.floor(sj)
                    i = np.uint64(np.int64(fl))
                    z0 = z[b, i]
                    out[b, j, a] = z0 + (sj - fl) * (z[b, i + np.uint64(1)] - z0)
            return True
    inv_nx = 1.0 / fnx
    for a in range(n_ax):
        o = a * n_steps
        if per:
            for j in range(n_steps):
                sj = s[o + j]
                fl = np.floor(sj)
                frac = sj - fl
                # fl mod nx without an integer division (exact: integers < 2^53)
                q = np.floor(fl * inv_nx)
                w = fl - q * fnx
                if w >= fnx:
                    w -= fnx
                elif w < 0.0:
                    w += fnx
                i = np.int64(w)
                i1 = i + 1
                if i1 >= nx:
                    i1 = 0
                z0 = z[b, i]
                out[b, j, a] = z0 + frac * (z[b, i1] - z0)
        else:
            for j in range(n_steps):
                sj = s[o + j]
                if sj < -1e-9 or sj > nx - 1 + 1e-9:
                    return False
                i = np.int64(np.floor(sj))
                if i < 0:
                    i = 0
                elif i > nx - 2:
                    i = nx - 2
                frac = sj - i
                z0 = z[b, i]
                out[b, j, a] = z0 + frac * (z[b, i + 1] - z0)
    return True


@numba.njit(cache=True, error_model="numpy")
def road_heights(z, x_first, dx, n_x, periodic, x_start, speed, axle_dist, k0, n_steps, dt,
                 out):  # pragma: no cover - compiled
    """Road heights under every axle at steps ``k0 + j`` (j < n_steps), interpolated on each
    member's grid exactly as :meth:`RoadInput.heights_at`, into out (n, n_steps, 5).

    The positions of one axle are computed in one loop (it vectorises), then read; the
    profile lines of the member :data:`ROAD_PREFETCH_AHEAD` ahead are prefetched (the
    profiles of a large batch do not fit in the caches).

    Returns -1, or the first member whose finite profile does not cover a position (the
    caller then raises the numpy path's error).
    """
    n = z.shape[0]
    s = np.empty(n_steps * axle_dist.shape[1])
    x1 = np.empty(n_steps)
    pf = ROAD_PREFETCH_AHEAD
    for b in range(n):
        if b + pf < n:
            _road_prefetch(z, x_first, dx, n_x, periodic, x_start, speed, axle_dist, k0,
                           n_steps, dt, b + pf)
        if not _road_member(z, x_first, dx, n_x, periodic, x_start, speed, axle_dist, k0,
                            n_steps, dt, b, s, x1, out):
            return b
    return -1


@numba.njit(cache=True, error_model="numpy")
def recursion_member(P1, E, KV, S, cnom, alpha, beta, inv_dt, c, cmd, m, F, H, Dl, Vl, Cl,
                     A, rhs, r, dl):  # pragma: no cover - compiled
    """:func:`recursion` for one member (scalar loops: no per-member loop overhead).

    P1 (nd + 2 m nd,); c (nd,) updated; cmd (mc, nd); results into F, H, Dl, Vl, Cl
    (m, nd); A (nd, nd), rhs, r, dl (nd,) work arrays.
    """
    nd = c.shape[0]
    mc = cmd.shape[0]
    for i in range(m):
        ci = i if i < mc else mc - 1
        for k in range(nd):
            s = P1[nd + i * nd + k]
            for j in range(i):
                for l in range(nd):
                    s += E[i - j, k, l] * F[j, l]
            r[k] = s
            cc = cmd[ci, k]
            diff = c[k] - cc
            c_bar = cc + diff * beta[k]
            c[k] = cc + diff * alpha[k]
            dl[k] = (c_bar - cnom[k]) * inv_dt
        if nd == 1:
            F[i, 0] = -dl[0] * r[0] / (1.0 + dl[0] * S[0, 0])
        else:
            for k in range(nd):
                for l in range(nd):
                    A[k, l] = dl[k] * S[k, l]
                A[k, k] += 1.0
                rhs[k] = -dl[k] * r[k]
            for p in range(nd):
                for q in range(p + 1, nd):
                    fac = A[q, p] / A[p, p]
                    for cc_ in range(p, nd):
                        A[q, cc_] -= fac * A[p, cc_]
                    rhs[q] -= fac * rhs[p]
            for p in range(nd - 1, -1, -1):
                t = rhs[p]
                for cc_ in range(p + 1, nd):
                    t -= A[p, cc_] * F[i, cc_]
                F[i, p] = t / A[p, p]
        for k in range(nd):
            sf = 0.0
            for l in range(nd):
                sf += S[k, l] * F[i, l]
            prev = P1[k] if i == 0 else Dl[i - 1, k]
            Dl[i, k] = prev + r[k] + sf
            v = P1[nd + (m + i) * nd + k]
            for j in range(i + 1):
                for l in range(nd):
                    v += KV[i - j, k, l] * F[j, l]
            Vl[i, k] = v
            Cl[i, k] = c[k]
            H[i, k] = -(c[k] - cnom[k]) * v


@numba.njit(cache=True, error_model="numpy")
def advance_members(M1, E, KV, S, cnom, alpha, beta, inv_dt, M3, group, x, c, cmds, U,
                    sos, z, sum_sq, m, n_iso, n_out, n_s, k_step, count):  # pragma: no cover
    """A whole block for a small batch, member by member, in one call (the products as
    loops, :func:`recursion_member`, the cascades): the arithmetic of
    :func:`ride_env.sim.engine.advance` without its per-call overhead.

    x (n, 30), c (n, nd), z (n_iso, n_sections, n, 2), sum_sq (n, n_iso) are updated, and
    the step indices k_step (n,) advanced by m, the sample counts count (n,) too when n_iso > 0;
    cmds (mc, n, nd); U (n, 5 (m + 2)); the plan's M1 (G, n_in, r1), M3 (G, r3, c3), E,
    KV, S and gm.cnom per group. Returns w (n, n_iso, m), y (n, n_out, n_s), and Δ, vel,
    c at the samples (n, nd, m). Only for plans whose solve is diagonally dominant
    (:attr:`BlockPlan.dominant`), as :func:`recursion`.
    """
    n = x.shape[0]
    nd = c.shape[1]
    ns = x.shape[1]
    nu = U.shape[1]
    n_in = ns + nu
    r1 = M1.shape[2]
    r3 = M3.shape[1]
    c3 = M3.shape[2]
    w = np.empty((n, n_iso, m))
    y = np.empty((n, n_out, n_s))
    Dl = np.empty((n, nd, m))
    Vl = np.empty((n, nd, m))
    Cl = np.empty((n, nd, m))
    v = np.empty(r3)
    out = np.empty(c3)
    P1 = np.empty(r1)
    F = np.empty((m, nd))
    H = np.empty((m, nd))
    D1 = np.empty((m, nd))
    V1 = np.empty((m, nd))
    C1 = np.empty((m, nd))
    A = np.empty((nd, nd))
    rhs = np.empty(nd)
    rr = np.empty(nd)
    dl = np.empty(nd)
    for b in range(n):
        g = group[b]
        for k in range(ns):
            v[k] = x[b, k]
        for k in range(nu):
            v[ns + k] = U[b, k]
        if nd > 0:
            # v @ M1 row by row (no dependency chain: the inner loop vectorises)
            for r in range(r1):
                P1[r] = 0.0
            for k in range(n_in):
                vk = v[k]
                for r in range(r1):
                    P1[r] += vk * M1[g, k, r]
            recursion_member(P1, E[g], KV[g], S[g], cnom[g], alpha, beta, inv_dt, c[b],
                             cmds[:, b], m, F, H, D1, V1, C1, A, rhs, rr, dl)
            for k in range(nd):
                for i in range(m):
                    v[n_in + i * nd + k] = F[i, k]
                    v[n_in + m * nd + i * nd + k] = H[i, k]
                    Dl[b, k, i] = D1[i, k]
                    Vl[b, k, i] = V1[i, k]
                    Cl[b, k, i] = C1[i, k]
        for j in range(c3):
            out[j] = 0.0
        for r in range(r3):
            vr = v[r]
            for j in range(c3):
                out[j] += vr * M3[g, r, j]
        for k in range(ns):
            x[b, k] = out[k]
        for q in range(n_iso):
            sum_sq[b, q] += _cascade_one(sos, z, q, b, out[ns + q * m:ns + (q + 1) * m],
                                         w[b, q])
        base = ns + n_iso * m
        for o_ in range(n_out):
            for i in range(n_s):
                y[b, o_, i] = out[base + o_ * n_s + i]
    for b in range(n):
        k_step[b] += m
        if n_iso > 0:
            count[b] += m
    return w, y, Dl, Vl, Cl


@numba.njit(cache=True, error_model="numpy")
def road_window(axle, n_t, k0, out):  # pragma: no cover - compiled
    """``out[b, j] = axle[b, (k0[b] + j) mod n_t[b]]``: a window of each member's periodic
    exact axle series (axle (n, n_t_max, 5), out (n, n_steps, 5)), read in place."""
    n, n_steps, n_ax = out.shape
    for b in range(n):
        period = n_t[b]
        k = k0[b] % period
        for j in range(n_steps):
            for a in range(n_ax):
                out[b, j, a] = axle[b, k, a]
            k += 1
            if k == period:
                k = 0


@numba.njit(cache=True, error_model="numpy", inline="always")
def _is_identity(sec):  # pragma: no cover - compiled
    """A padding section ``[1, 0, 0, 1, 0, 0]`` (output = input, state stays zero)."""
    return (sec[0] == 1.0 and sec[1] == 0.0 and sec[2] == 0.0 and sec[3] == 1.0
            and sec[4] == 0.0 and sec[5] == 0.0)


@numba.njit(cache=True, error_model="numpy")
def _section_rows(y, z0, z1, b0, b1, b2, a1, a2, n):  # pragma: no cover - compiled
    """One second-order section for the first n members of a row, sosfilt's arithmetic
    (as :func:`_cascade_one`): y (the section's input, replaced by its output), z0, z1
    its two states. One-dimensional rows: the loop vectorises."""
    for b in range(n):
        yi = y[b]
        out = b0 * yi + z0[b]
        z0[b] = b1 * yi - a1 * out + z1[b]
        z1[b] = b2 * yi - a2 * out
        y[b] = out


def _advance_chunks(M1T, E, KV, S, cnom, alpha, beta, inv_dt, M3T, ofw, ofy, order, starts,
                    x, c, cmds, U, sos, z, sum_sq, m, n_iso, n_out, n_s, chunk,
                    fused, road, k0):  # pragma: no cover - compiled
    """A whole block of a batch in one call, the members of each configuration group in
    chunks of at most ``chunk`` (members last inside a chunk, so the recursion and the
    cascades run across members and a chunk's data stays in cache between the stages).

    Per chunk: the inputs ``[x_0, U]`` gathered, part 1 by BLAS (``M1T @ Vᵀ``),
    :func:`recursion`, part 3 by BLAS with ``M3T`` (the plan's part-3 map without the rows
    of the sample forces ``h``, whose only effect is ``Of h_i`` on the outputs of their own
    sample: added here with ``ofw`` (G, n_iso, nd) for the weighted signals' inputs and
    ``ofy`` (G, n_out, nd) for the recorded outputs), then the cascades (sosfilt's
    arithmetic, the operations of :func:`_cascade_one` member by member) and the results
    scattered to the members.

    order (n,) the members sorted by group, group g being ``order[starts[g]:starts[g+1]]``;
    x (n, 30), c (n, nd), z (n_iso, n_sections, n, 2), sum_sq (n, n_iso) updated; cmds
    (mc, n, nd); U (n, m + 2, 5) the road heights at steps ``k .. k + m + 1``, or, when
    ``fused``, filled here chunk by chunk from the periodic grid profiles
    ``road = (z_m, x_first, dx, n_x, periodic, x_start, speed, axle_distance, dt)`` at
    the steps ``k0`` (:func:`road_heights`' arithmetic; the profile lines prefetched
    members ahead). Returns w (n, n_iso, m), y (n, n_out, n_s), and Δ, vel, c at the
    samples (n, nd, m). Only for dominant plans, as :func:`recursion`.
    """
    n, ns = x.shape
    nd = c.shape[1]
    n_st = U.shape[1]
    n_ax = U.shape[2]
    nu = n_st * n_ax
    n_in = ns + nu
    pf = ROAD_PREFETCH_AHEAD
    rz, rx0, rdx, rnx, rper, rxs, rsp, rad, rdt = road
    r3 = n_in + m * nd
    c3 = M3T.shape[1]
    mc = cmds.shape[0]
    n_sec = sos.shape[1]
    w = np.empty((n, n_iso, m))
    y = np.empty((n, n_out, n_s))
    Dl = np.empty((n, nd, m))
    Vl = np.empty((n, nd, m))
    Cl = np.empty((n, nd, m))
    base = ns + n_iso * m
    # the chunks: (group, first position in order) each, independent of one another
    n_ch = 0
    for gg in range(starts.shape[0] - 1):
        n_ch += (starts[gg + 1] - starts[gg] + chunk - 1) // chunk
    ch_g = np.empty(n_ch, np.int64)
    ch_s = np.empty(n_ch, np.int64)
    k_ch = 0
    for gg in range(starts.shape[0] - 1):
        for ss in range(starts[gg], starts[gg + 1], chunk):
            ch_g[k_ch] = gg
            ch_s[k_ch] = ss
            k_ch += 1
    for i_ch in numba.prange(n_ch):
        g = ch_g[i_ch]
        s0 = ch_s[i_ch]
        # the chunk's own work buffers (one allocation: a thread id would keep numba from
        # caching the compiled code)
        work = np.empty((r3 + c3 + nd + mc * nd + 2 * n_sec + 2) * chunk + nu + n_st)
        o_ = 0
        vbuf = work[o_:o_ + r3 * chunk]
        o_ += r3 * chunk
        obuf = work[o_:o_ + c3 * chunk]
        o_ += c3 * chunk
        cbuf = work[o_:o_ + nd * chunk]
        o_ += nd * chunk
        mbuf = work[o_:o_ + mc * nd * chunk]
        o_ += mc * nd * chunk
        zc = work[o_:o_ + 2 * n_sec * chunk].reshape(n_sec, 2, chunk)
        o_ += 2 * n_sec * chunk
        yv = work[o_:o_ + chunk]
        o_ += chunk
        acc = work[o_:o_ + chunk]
        o_ += chunk
        s_road = work[o_:o_ + nu]
        o_ += nu
        x_road = work[o_:o_ + n_st]
        nc = min(chunk, starts[g + 1] - s0)
        mem = order[s0:s0 + nc]
        VT = vbuf[:r3 * nc].reshape(r3, nc)
        for bb in range(nc):
            b = mem[bb]
            if fused:
                if s0 + bb + pf < n:
                    _road_prefetch(rz, rx0, rdx, rnx, rper, rxs, rsp, rad, k0, n_st, rdt,
                                   order[s0 + bb + pf])
                _road_member(rz, rx0, rdx, rnx, rper, rxs, rsp, rad, k0, n_st, rdt, b,
                             s_road, x_road, U)
            for k in range(ns):
                VT[k, bb] = x[b, k]
            for j in range(n_st):
                for a in range(n_ax):
                    VT[ns + j * n_ax + a, bb] = U[b, j, a]
        if nd > 0:
            P1T = np.dot(M1T[g], vbuf[:n_in * nc].reshape(n_in, nc))
            cT = cbuf[:nd * nc].reshape(nd, nc)
            cmdT = mbuf[:mc * nd * nc].reshape(mc, nd, nc)
            for bb in range(nc):
                b = mem[bb]
                for k in range(nd):
                    cT[k, bb] = c[b, k]
                    for i in range(mc):
                        cmdT[i, k, bb] = cmds[i, b, k]
            F, H, D3, V3, C3 = recursion(P1T, E[g], KV[g], S[g], cnom[g], alpha, beta,
                                         inv_dt, cT, cmdT, m)
            for i in range(m):
                for k in range(nd):
                    row = n_in + i * nd + k
                    for bb in range(nc):
                        VT[row, bb] = F[i, k, bb]
            for bb in range(nc):
                b = mem[bb]
                for k in range(nd):
                    c[b, k] = cT[k, bb]
                    for i in range(m):
                        Dl[b, k, i] = D3[i, k, bb]
                        Vl[b, k, i] = V3[i, k, bb]
                        Cl[b, k, i] = C3[i, k, bb]
        OT = obuf[:c3 * nc].reshape(c3, nc)
        np.dot(M3T[g], VT, OT)
        if nd > 0:
            # the sample forces: Of h_i on the outputs of sample i only
            for i in range(m):
                for k in range(nd):
                    for q in range(n_iso):
                        e = ofw[g, q, k]
                        row = ns + q * m + i
                        for bb in range(nc):
                            OT[row, bb] += e * H[i, k, bb]
                    if n_s == m or i == m - 1:
                        col = i if n_s == m else 0
                        for o in range(n_out):
                            e = ofy[g, o, k]
                            row = base + o * n_s + col
                            for bb in range(nc):
                                OT[row, bb] += e * H[i, k, bb]
        for bb in range(nc):
            b = mem[bb]
            for k in range(ns):
                x[b, k] = OT[k, bb]
            for o in range(n_out):
                for i in range(n_s):
                    y[b, o, i] = OT[base + o * n_s + i, bb]
        # the cascades across the chunk's members (each member's own arithmetic)
        for q in range(n_iso):
            # the padding sections (identity, zero state) are skipped: no effect
            n_sec_q = n_sec
            while n_sec_q > 0 and _is_identity(sos[q, n_sec_q - 1]):
                n_sec_q -= 1
            for k in range(n_sec):
                for bb in range(nc):
                    zc[k, 0, bb] = z[q, k, mem[bb], 0]
                    zc[k, 1, bb] = z[q, k, mem[bb], 1]
            for bb in range(nc):
                acc[bb] = 0.0
            for i in range(m):
                row = ns + q * m + i
                for bb in range(nc):
                    yv[bb] = OT[row, bb]
                for k in range(n_sec_q):
                    _section_rows(yv, zc[k, 0], zc[k, 1], sos[q, k, 0], sos[q, k, 1],
                                  sos[q, k, 2], sos[q, k, 4], sos[q, k, 5], nc)
                for bb in range(nc):
                    w[mem[bb], q, i] = yv[bb]
                    acc[bb] += yv[bb] * yv[bb]
            for bb in range(nc):
                b = mem[bb]
                sum_sq[b, q] += acc[bb]
                for k in range(n_sec):
                    z[q, k, b, 0] = zc[k, 0, bb]
                    z[q, k, b, 1] = zc[k, 1, bb]
    return w, y, Dl, Vl, Cl


#: :func:`_advance_chunks` compiled serially (``numba.prange`` is ``range`` here)
advance_chunks = numba.njit(cache=True, error_model="numpy")(_advance_chunks)
#: :func:`_advance_chunks` with its chunks spread over numba's threads (``parallel=True``;
#: every chunk's arithmetic is the serial one, so the results are the same bit for bit)
advance_chunks_threaded = numba.njit(cache=True, error_model="numpy",
                                     parallel=True)(_advance_chunks)
