"""The environments' per-step bookkeeping compiled with numba (optional at run time).

:func:`in_unit_box` and :func:`coefficients` check actions and map them to damper
coefficients (numpy's broadcasting over 4-wide rows costs more than the arithmetic).
:func:`bookkeeping` is the arithmetic of the numpy path of
:meth:`ride_env.envs.core.RideBatch.step` (reward, stroke penalty, the observation vector
from its sources, the running weighted RMS) in one call: for a single environment the
numpy path's two dozen small array operations cost more than the physics.
"""

from __future__ import annotations

import numba
import numpy as np

__all__ = ["OBS_SOURCES", "bookkeeping", "coefficients", "in_unit_box"]

#: Sources of observation entries (code: meaning, index): 0 state x[i]; 1 recorded model
#: output i at the last sample; 2 damper stroke i; 3 damper stroke rate i (last sample);
#: 4 road height under axle i at the last sample; 5 its backward-difference rate;
#: 6 ISO filter state (flat index (q·n_sections + section)·2 + j); 7 extra column i
#: (preview); 8 speed; 9 previous action i.
OBS_SOURCES = ("state", "output", "stroke", "stroke_rate", "road", "road_rate",
               "filter", "extra", "speed", "prev_action")


@numba.njit(cache=True, inline="always")
def _scaled(v, inv_scale, clip_bound):
    """One observation entry: scaled, and clipped to ±``clip_bound`` when that is > 0."""
    v *= inv_scale
    if clip_bound > 0.0:
        if v > clip_bound:
            v = clip_bound
        elif v < -clip_bound:
            v = -clip_bound
    return v


@numba.njit(cache=True, error_model="numpy")
def bookkeeping(w, stroke, stroke_rate, y, x, z, u, dt, speed, prev, extra, src, idx,
                inv_scale, weights, comfort_scale, inv_limit, penalty_scale, sum_sq, count,
                clip_bound, obs, comfort, penalty, reward, over, rms, usable,
                cost):  # pragma: no cover
    """One step's reward terms, observations (scaled; clipped to ±clip_bound unless it is
    0) and running RMS (m/s², driver Wk, driver Wd, trailer Wk), written into obs (n,
    obs_dim), comfort, penalty, reward (n,) (the negated comfort cost, the negated stroke
    penalty and their sum, as the reward is), over (n,) bool, rms (n, 3), cost (n, nd)
    (each damper's fraction of the m samples with |stroke| above ``usable`` (nd,), m).

    w (n, n_iso, m) weighted samples; stroke, stroke_rate (n, nd, m); y (n, n_out, n_s);
    x (n, 30); z (n_iso, n_sections, n, 2); u (n, m + 2, 5); speed (n,); prev (n, nd);
    extra (n, n_extra); src, idx (obs_dim,) the observation plan (:data:`OBS_SOURCES`);
    weights (2,) of the comfort term; inv_limit (nd,) 1 / (penalty start × stroke limit).
    """
    n, _, m = w.shape
    nd = stroke.shape[1]
    n_s = y.shape[2]
    n_sec = z.shape[1]
    # a leading run of state entries x[b, j] (full-state observations): one plain loop
    n_lead = 0
    while (n_lead < src.shape[0] and n_lead < x.shape[1] and src[n_lead] == 0
           and idx[n_lead] == n_lead):
        n_lead += 1
    for b in range(n):
        acc = 0.0
        for q in range(2):
            sq = 0.0
            for i in range(m):
                sq += w[b, q, i] * weights[q] * w[b, q, i]
            acc += sq
        cost_c = acc * comfort_scale
        pen = 0.0
        anyover = False
        for k in range(nd):
            lim = usable[k]
            n_beyond = 0
            for i in range(m):
                v = abs(stroke[b, k, i])
                if v > lim:
                    n_beyond += 1
                e = v * inv_limit[k] - 1.0
                if e > 0.0:
                    pen += e * e
                    anyover = True
            cost[b, k] = n_beyond / m
        cost_s = pen * penalty_scale
        comfort[b] = -cost_c
        penalty[b] = -cost_s
        reward[b] = -cost_c - cost_s
        over[b] = anyover
        for q in range(3):
            rms[b, q] = np.sqrt(sum_sq[b, q] / max(count[b], 1))
        for j in range(n_lead):
            obs[b, j] = _scaled(x[b, j], inv_scale[j], clip_bound)
        for j in range(n_lead, src.shape[0]):
            s = src[j]
            i = idx[j]
            if s == 0:
                v = x[b, i]
            elif s == 1:
                v = y[b, i, n_s - 1]
            elif s == 2:
                v = stroke[b, i, m - 1]
            elif s == 3:
                v = stroke_rate[b, i, m - 1]
            elif s == 4:
                v = u[b, m, i]
            elif s == 5:
                v = (u[b, m, i] - u[b, m - 1, i]) / dt
            elif s == 6:
                q = i // (2 * n_sec)
                sec = (i // 2) % n_sec
                v = z[q, sec, b, i % 2]
            elif s == 7:
                v = extra[b, i]
            elif s == 8:
                v = speed[b]
            else:
                v = prev[b, i]
            obs[b, j] = _scaled(v, inv_scale[j], clip_bound)


@numba.njit(cache=True)
def in_unit_box(a):  # pragma: no cover - compiled
    """Every entry of a (n, n_act) in [−1, 1] (False for NaN: the caller's checks then
    name it)."""
    for b in range(a.shape[0]):
        for k in range(a.shape[1]):
            v = a[b, k]
            if not (-1.0 <= v <= 1.0):
                return False
    return True


@numba.njit(cache=True)
def coefficients(a, c_min, half_span, c_max):  # pragma: no cover - compiled
    """The damper coefficients (N s/m) of actions a (n, n_act) in [−1, 1]:
    ``c_min + (a + 1) half_span``, then held inside [c_min, c_max] despite rounding (the
    numpy path's arithmetic and clip, element by element)."""
    n, na = a.shape
    c = np.empty((n, na))
    for b in range(n):
        for k in range(na):
            v = c_min[k] + (a[b, k] + 1.0) * half_span[k]
            if v < c_min[k]:
                v = c_min[k]
            if v > c_max[k]:
                v = c_max[k]
            c[b, k] = v
    return c
