"""Road input of the time-domain simulator: one profile per trajectory, read under every axle.

A :class:`RoadInput` holds, for each of ``n_batch`` trajectories, a road height profile on a
uniform grid, the forward speed and the distance of each axle behind axle 1. Axle ``n`` of
trajectory ``b`` at time ``t`` reads the same profile at

    x_n(t) = x_start_m[b] + speed_m_s[b] · t − axle_distance_m[b, n],

so an axle delay ``d_n / V`` is never rounded to a whole number of steps (MODEL.md, "Road
input"). Two ways of reading it:

* **exact axle series** (what :func:`random_road` makes, ``exact_delays=True``): the profile
  is a finite sum of harmonics, so the height under every axle at every physics step is
  that trigonometric sum evaluated at the axle's exact position (one inverse FFT per axle,
  with the delay as a phase shift). Stored as ``axle_z_m`` (n_batch, n_steps, 5) for the
  step ``axle_dt_s``; reading a block of steps is a contiguous copy.
* **grid interpolation** (any profile, :meth:`RoadInput.from_profile`): linear
  interpolation between grid points at each axle's position.

Periodic and finite profiles: a random road is one period of a periodic road (its
synthesis is periodic); a position outside the grid is wrapped into it, so warm-up before
``t = 0`` and the rear axles behind the start read the end of the period and no road runs
out. A finite profile (``periodic=False``) raises ``ValueError`` for positions outside its
grid — heights are never extrapolated.

The random-road band. :func:`random_road` puts road power only at spatial frequencies
``n ∈ [f_lo / V, f_hi / V]`` (cycles/m), the wavelengths that map to the frequency-domain
analysis band ``[f_lo, f_hi]`` Hz at the run's speed ``V`` (default 0.1–50 Hz, the band of
:func:`ride_env.analysis.ride_metrics`); compare with the frequency domain over the same
band (``ride_metrics(..., method="exact", f_lo_hz=f_lo, f_hi_hz=f_hi)``). The road's period
is ``T = N dt`` with ``N = round(max(duration_s, 1 / f_lo) / dt)`` steps, so a record of
``duration_s`` covers exactly one period and its mean squares are sums over the road's
harmonics with no cross terms (``docs/SIMULATOR.md``).
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any, Literal

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ride_env.model import N_AXLES, VehicleModel
from ride_env.road import (
    PSD,
    RoadEvent,
    RoadProfile,
    RoadPSD,
    TabulatedRoadPSD,
    generate_profile,
    road_psd,
    spatial_band_for,
)
from ride_env.sim.engine import compiled_helpers

__all__ = ["DEFAULT_BAND_HZ", "RoadInput", "RoadReader", "random_road"]

FloatArray = NDArray[np.float64]

#: Frequency band (Hz) of random roads; the frequency-domain analysis band of ride_metrics.
DEFAULT_BAND_HZ: tuple[float, float] = (0.1, 50.0)

_UNIFORM_RTOL = 1e-9


def _as_batch(value: ArrayLike, n: int, what: str, unit: str) -> FloatArray:
    arr = np.asarray(value, dtype=float)
    if arr.ndim == 0:
        arr = np.full(n, float(arr))
    if arr.shape != (n,):
        raise ValueError(f"{what} must be a scalar or have shape ({n},), got shape {arr.shape}")
    if not np.all(np.isfinite(arr)):
        raise ValueError(f"{what} must be finite ({unit}), got {arr}")
    return arr


@dataclass(frozen=True, eq=False)
class RoadInput:
    """Road profiles, speeds and axle distances of a batch of trajectories.

    Attributes:
        z_m: (n_batch, n_x) heights (m) on each trajectory's uniform grid; a member with a
            shorter grid is padded at the end (``n_x_member`` gives the used length).
        x_first_m: (n_batch,) position (m) of the first grid point.
        dx_m: (n_batch,) grid spacing (m).
        n_x_member: (n_batch,) number of grid points of each member.
        periodic: (n_batch,) bool; True: the grid is one period ``n_x · dx`` of the road.
        speed_m_s: (n_batch,) forward speed (m/s), > 0.
        axle_distance_m: (n_batch, 5) distance of each axle behind axle 1 (m).
        x_start_m: (n_batch,) position of axle 1 at t = 0 (m).
        band_hz: (n_batch, 2) temporal band (Hz) of the random part, NaN when unknown.
        names: a label per member (road name).
        harmonics: (n_batch, n_h) complex amplitudes of a periodic random road's harmonics
            ``k = 1 .. n_h`` (m; height = Σ Re(a_k e^{2πi k (x − x_first)/L})), or None.
        axle_z_m: (n_batch, n_t, 5) exact heights under each axle at steps k = 0 .. n_t − 1
            of ``axle_dt_s`` (periodic in k with period ``axle_n_t``), or None.
        axle_dt_s: the physics step (s) of ``axle_z_m``.
        axle_n_t: (n_batch,) period (steps) of each member's axle series.
    """

    z_m: FloatArray
    x_first_m: FloatArray
    dx_m: FloatArray
    n_x_member: NDArray[np.int64]
    periodic: NDArray[np.bool_]
    speed_m_s: FloatArray
    axle_distance_m: FloatArray
    x_start_m: FloatArray
    band_hz: FloatArray
    names: tuple[str, ...] = ()
    harmonics: NDArray[np.complex128] | None = field(default=None, repr=False)
    axle_z_m: FloatArray | None = field(default=None, repr=False)
    axle_dt_s: float | None = None
    axle_n_t: NDArray[np.int64] | None = None

    def __post_init__(self) -> None:
        z = np.asarray(self.z_m, dtype=float)
        if z.ndim != 2 or z.shape[1] < 2:
            raise ValueError(f"z_m must have shape (n_batch, n_x >= 2), got {z.shape}")
        n = z.shape[0]
        if np.any(self.speed_m_s <= 0.0):
            raise ValueError(f"speed_m_s must be > 0 m/s, got {self.speed_m_s}")
        if np.any(self.dx_m <= 0.0):
            raise ValueError(f"dx_m must be > 0 m, got {self.dx_m}")
        if self.axle_distance_m.shape != (n, N_AXLES):
            raise ValueError(f"axle_distance_m must have shape ({n}, {N_AXLES}), got "
                             f"{self.axle_distance_m.shape}")
        for name in ("x_first_m", "dx_m", "n_x_member", "periodic", "speed_m_s", "x_start_m"):
            if np.shape(getattr(self, name)) != (n,):
                raise ValueError(f"{name} must have shape ({n},), got "
                                 f"{np.shape(getattr(self, name))}")
        if not np.all(np.isfinite(z)):
            raise ValueError("road heights z_m must be finite")
        if self.axle_z_m is not None:
            a = self.axle_z_m
            if a.ndim != 3 or a.shape[0] != n or a.shape[2] != N_AXLES:
                raise ValueError(f"axle_z_m must have shape ({n}, n_t, {N_AXLES}), got {a.shape}")
            if self.axle_dt_s is None or self.axle_n_t is None:
                raise ValueError("axle_z_m needs axle_dt_s and axle_n_t")
            if not np.all(self.periodic):
                raise ValueError("axle series are only supported for periodic roads")

    # ------------------------------------------------------------------ construction
    @classmethod
    def from_profile(cls, profile: RoadProfile, speed_m_s: ArrayLike,
                     axle_distance_m: ArrayLike, *, x_start_m: ArrayLike | None = None,
                     periodic: bool = False, n_batch: int | None = None) -> RoadInput:
        """Road input from a :class:`~ride_env.road.RoadProfile` on a uniform grid.

        Args:
            profile: one profile (shared by every trajectory) or ``n_batch`` profiles.
            speed_m_s: forward speed (m/s), scalar or (n_batch,).
            axle_distance_m: (5,) or (n_batch, 5) distances behind axle 1 (m), e.g.
                ``model.axle_distance_m``.
            x_start_m: position of axle 1 at t = 0 (m); default: the first grid point plus
                the largest axle distance, so that every axle starts on the road.
            periodic: read the grid as one period ``n_x · dx`` of a periodic road.
            n_batch: number of trajectories (default: inferred from the arguments).
        """
        x = profile.x_m
        dx = float(x[1] - x[0])
        if not np.allclose(np.diff(x), dx, rtol=_UNIFORM_RTOL, atol=0.0):
            raise ValueError("the road profile must be on a uniform grid (constant spacing "
                             "x_m[1] - x_m[0]); resample it, e.g. with numpy.interp")
        dist = np.atleast_2d(np.asarray(axle_distance_m, dtype=float))
        sizes = {profile.n_profiles, dist.shape[0], np.size(speed_m_s)}
        if x_start_m is not None:
            sizes.add(np.size(x_start_m))
        sizes.discard(1)
        if len(sizes) > 1:
            raise ValueError(f"inconsistent batch sizes {sorted(sizes)} of profiles "
                             f"({profile.n_profiles}), axle distances ({dist.shape[0]}) and "
                             f"speeds ({np.size(speed_m_s)})")
        n = n_batch if n_batch is not None else (sizes.pop() if sizes else 1)
        if dist.shape[1] != N_AXLES:
            raise ValueError(f"axle_distance_m must have {N_AXLES} columns, got {dist.shape}")
        dist = np.broadcast_to(dist, (n, N_AXLES)).copy()
        z = np.broadcast_to(profile.z_m, (n, x.size)).copy()
        x0 = np.full(n, float(x[0]))
        if x_start_m is None:
            start = x0 + dist.max(axis=1)
        else:
            start = _as_batch(x_start_m, n, "x_start_m", "m")
        band = np.full((n, 2), np.nan)
        return cls(z_m=z, x_first_m=x0, dx_m=np.full(n, dx),
                   n_x_member=np.full(n, x.size, dtype=np.int64),
                   periodic=np.full(n, bool(periodic)),
                   speed_m_s=_as_batch(speed_m_s, n, "speed_m_s", "m/s"),
                   axle_distance_m=dist, x_start_m=start, band_hz=band,
                   names=("profile",) * n)

    @classmethod
    def from_axle_series(cls, u_m: ArrayLike, dt_s: float, speed_m_s: ArrayLike,
                         axle_distance_m: ArrayLike) -> RoadInput:
        """Road input given directly as heights under each axle at every physics step.

        Args:
            u_m: (n_t, 5) or (n_batch, n_t, 5) heights (m) at steps k = 0 .. n_t − 1 of
                ``dt_s``; the series repeats after n_t steps (step k reads ``k mod n_t``).
                Between steps the simulator holds it piecewise linear (first-order hold).
            dt_s: the physics step (s) the series is sampled at (the simulator must use it).
            speed_m_s: forward speed (m/s), for reference (scalar or (n_batch,)).
            axle_distance_m: (5,) or (n_batch, 5) axle distances (m), for reference.
        """
        u = np.asarray(u_m, dtype=float)
        if u.ndim == 2:
            u = u[None]
        if u.ndim != 3 or u.shape[2] != N_AXLES or u.shape[1] < 2:
            raise ValueError(f"u_m must have shape (n_t >= 2, {N_AXLES}) or (n_batch, n_t, "
                             f"{N_AXLES}), got {np.shape(u_m)}")
        if not np.all(np.isfinite(u)):
            raise ValueError("u_m must be finite")
        n, n_t = u.shape[0], u.shape[1]
        dist = np.broadcast_to(np.atleast_2d(np.asarray(axle_distance_m, dtype=float)),
                               (n, N_AXLES)).copy()
        v = _as_batch(speed_m_s, n, "speed_m_s", "m/s")
        dx = v * float(dt_s)
        return cls(z_m=np.ascontiguousarray(u[:, :, 0]), x_first_m=np.zeros(n), dx_m=dx,
                   n_x_member=np.full(n, n_t, dtype=np.int64), periodic=np.ones(n, bool),
                   speed_m_s=v, axle_distance_m=dist, x_start_m=np.zeros(n),
                   band_hz=np.full((n, 2), np.nan), names=("axle_series",) * n,
                   axle_z_m=np.ascontiguousarray(u), axle_dt_s=float(dt_s),
                   axle_n_t=np.full(n, n_t, dtype=np.int64))

    @property
    def n_batch(self) -> int:
        """Number of trajectories."""
        return int(self.z_m.shape[0])

    @property
    def period_m(self) -> FloatArray:
        """(n_batch,) period length n_x · dx (m) of periodic members, NaN for finite ones."""
        return np.where(self.periodic, self.n_x_member * self.dx_m, np.nan)

    # ------------------------------------------------------------------ reading
    def positions_m(self, k_first: ArrayLike, n_steps: int, dt_s: float) -> FloatArray:
        """Positions (m) of every axle at steps ``k_first + j``, j = 0 .. n_steps − 1.

        ``k_first`` (n_batch,) int step index of each member (t = k · dt_s). Result shape
        (n_steps, n_batch, 5).
        """
        k = np.asarray(k_first, dtype=np.int64).reshape(-1)
        t = (k[None, :] + np.arange(n_steps)[:, None]) * float(dt_s)  # (n_steps, n_b)
        x1 = self.x_start_m[None, :] + self.speed_m_s[None, :] * t
        return x1[:, :, None] - self.axle_distance_m[None, :, :]

    def heights(self, k_first: ArrayLike, n_steps: int, dt_s: float) -> FloatArray:
        """Road heights (m) under every axle at steps ``k_first + j``: (n_steps, n_batch, 5).

        Linear interpolation on each member's grid; periodic members wrap, finite members
        raise ValueError outside their grid (naming the member, the axle and the time).
        (The simulator reads the exact axle series instead when there are some for its
        step, see :class:`RoadReader`.)
        """
        pos = self.positions_m(k_first, n_steps, dt_s)
        return self.heights_at(pos)

    def heights_at(self, pos_m: FloatArray) -> FloatArray:
        """Road heights (m) at positions ``pos_m`` of shape (..., n_batch, 5)."""
        s = (pos_m - self.x_first_m[:, None]) / self.dx_m[:, None]
        nx = self.n_x_member[:, None]
        per = self.periodic[:, None]
        fl = np.floor(s)
        i = fl.astype(np.int64)
        frac = s - fl
        if np.any(per):
            i = np.where(per, np.mod(i, nx), i)
        bad = ~per & ((s < -1e-9) | (s > nx - 1 + 1e-9))
        if np.any(bad):
            idx = np.argwhere(bad)[0]
            b, n = int(idx[-2]), int(idx[-1])
            p = float(pos_m[tuple(idx)])
            lo = float(self.x_first_m[b])
            hi = lo + float(self.dx_m[b]) * (int(self.n_x_member[b]) - 1)
            raise ValueError(
                f"road member {b}: axle {n + 1} reads x = {p:.3f} m, outside its finite "
                f"profile [{lo:.3f}, {hi:.3f}] m; generate a longer profile, start later "
                "(x_start_m) or use a periodic road")
        # finite members: clamp the last point onto the last segment
        i = np.where(per, i, np.clip(i, 0, nx - 2))
        frac = np.where(per, frac, s - i)
        j = np.where(per, np.where(i + 1 >= nx, 0, i + 1), i + 1)
        b_idx = np.broadcast_to(np.arange(self.n_batch)[:, None], i.shape)
        z0 = self.z_m[b_idx, i]
        z1 = self.z_m[b_idx, j]
        return z0 + frac * (z1 - z0)

    # ------------------------------------------------------------------ batch editing
    def select(self, index: int | slice | ArrayLike) -> RoadInput:
        """A sub-batch (keeps the batch axis)."""
        idx = np.atleast_1d(np.arange(self.n_batch)[index])
        nx = int(self.n_x_member[idx].max())
        return RoadInput(
            z_m=self.z_m[idx, :nx], x_first_m=self.x_first_m[idx], dx_m=self.dx_m[idx],
            n_x_member=self.n_x_member[idx], periodic=self.periodic[idx],
            speed_m_s=self.speed_m_s[idx], axle_distance_m=self.axle_distance_m[idx],
            x_start_m=self.x_start_m[idx], band_hz=self.band_hz[idx],
            names=tuple(self.names[i] for i in idx) if self.names else (),
            harmonics=None if self.harmonics is None else self.harmonics[idx],
            axle_z_m=None if self.axle_z_m is None else self.axle_z_m[idx],
            axle_dt_s=self.axle_dt_s,
            axle_n_t=None if self.axle_n_t is None else self.axle_n_t[idx])

    def copy(self) -> RoadInput:
        """A deep copy (own arrays)."""
        return RoadInput(
            z_m=self.z_m.copy(), x_first_m=self.x_first_m.copy(), dx_m=self.dx_m.copy(),
            n_x_member=self.n_x_member.copy(), periodic=self.periodic.copy(),
            speed_m_s=self.speed_m_s.copy(), axle_distance_m=self.axle_distance_m.copy(),
            x_start_m=self.x_start_m.copy(), band_hz=self.band_hz.copy(), names=self.names,
            harmonics=None if self.harmonics is None else self.harmonics.copy(),
            axle_z_m=None if self.axle_z_m is None else self.axle_z_m.copy(),
            axle_dt_s=self.axle_dt_s,
            axle_n_t=None if self.axle_n_t is None else self.axle_n_t.copy())

    def assign_members(self, mask: ArrayLike, other: RoadInput) -> bool:
        """Overwrite, in place, the members where ``mask`` is True with ``other``'s members.

        Only for an input you own (e.g. from :meth:`copy`). Returns False, changing nothing,
        when ``other`` does not fit (longer grid or series, or a different kind of axle
        series); use :meth:`replace_members` then.
        """
        m = np.asarray(mask, dtype=bool)
        if m.shape != (self.n_batch,) or other.n_batch != int(m.sum()):
            raise ValueError(f"mask must have shape ({self.n_batch},) and select "
                             f"{other.n_batch} members")
        if other.z_m.shape[1] > self.z_m.shape[1]:
            return False
        if (self.axle_z_m is None) != (other.axle_z_m is None):
            return False
        if self.axle_z_m is not None:
            assert other.axle_z_m is not None
            if (other.axle_dt_s != self.axle_dt_s
                    or other.axle_z_m.shape[1] > self.axle_z_m.shape[1]):
                return False
        if (self.harmonics is None) != (other.harmonics is None) or (
                self.harmonics is not None and other.harmonics is not None
                and other.harmonics.shape[1] > self.harmonics.shape[1]):
            return False
        idx = np.flatnonzero(m)
        self.z_m[idx] = 0.0
        self.z_m[idx, : other.z_m.shape[1]] = other.z_m
        for name in ("x_first_m", "dx_m", "n_x_member", "periodic", "speed_m_s",
                     "axle_distance_m", "x_start_m", "band_hz"):
            getattr(self, name)[idx] = getattr(other, name)
        if self.axle_z_m is not None and other.axle_z_m is not None:
            assert self.axle_n_t is not None and other.axle_n_t is not None
            self.axle_z_m[idx] = 0.0
            self.axle_z_m[idx, : other.axle_z_m.shape[1]] = other.axle_z_m
            self.axle_n_t[idx] = other.axle_n_t
        if self.harmonics is not None and other.harmonics is not None:
            self.harmonics[idx] = 0.0
            self.harmonics[idx, : other.harmonics.shape[1]] = other.harmonics
        names = list(self.names or ("",) * self.n_batch)
        for i, j in zip(idx, range(other.n_batch), strict=True):
            names[i] = other.names[j] if other.names else ""
        object.__setattr__(self, "names", tuple(names))
        return True

    @staticmethod
    def stack(roads: Sequence[RoadInput]) -> RoadInput:
        """The members of several inputs, in order, as one input (grids may differ)."""
        roads = list(roads)
        if not roads:
            raise ValueError("stack needs at least one RoadInput")
        if len(roads) == 1:
            return roads[0]
        n = sum(r.n_batch for r in roads)

        def padded(arrays: list[np.ndarray], dtype: type = float) -> np.ndarray:
            width = max(a.shape[1] for a in arrays)
            out = np.zeros((n, width, *arrays[0].shape[2:]), dtype=dtype)
            i = 0
            for a in arrays:
                out[i:i + a.shape[0], :a.shape[1]] = a
                i += a.shape[0]
            return out

        def cat(name: str) -> np.ndarray:
            return np.concatenate([getattr(r, name) for r in roads])

        harm = None
        if all(r.harmonics is not None for r in roads):
            harm = padded([r.harmonics for r in roads], complex)  # type: ignore[misc]
        axle = n_t = None
        dts = {r.axle_dt_s for r in roads}
        if all(r.axle_z_m is not None for r in roads) and len(dts) == 1:
            axle = padded([r.axle_z_m for r in roads])  # type: ignore[misc]
            n_t = cat("axle_n_t")
        names = tuple(nm for r in roads for nm in (r.names or ("",) * r.n_batch))
        return RoadInput(
            z_m=padded([r.z_m for r in roads]), x_first_m=cat("x_first_m"), dx_m=cat("dx_m"),
            n_x_member=cat("n_x_member"), periodic=cat("periodic"), speed_m_s=cat("speed_m_s"),
            axle_distance_m=cat("axle_distance_m"), x_start_m=cat("x_start_m"),
            band_hz=cat("band_hz"), names=names, harmonics=harm, axle_z_m=axle,
            axle_dt_s=dts.pop() if axle is not None else None, axle_n_t=n_t)

    def advanced(self, n_steps: int, dt_s: float) -> RoadInput:
        """The same road started ``n_steps`` physics steps of ``dt_s`` later.

        Axle 1 starts ``V · n_steps · dt_s`` further along; exact axle series (periodic) are
        rotated accordingly, so reading the result from step 0 continues exactly where a
        simulator that read this input for ``n_steps`` steps stopped.
        """
        n_steps = int(n_steps)
        if n_steps < 0:
            raise ValueError(f"n_steps must be >= 0, got {n_steps}")
        axle = self.axle_z_m
        if axle is not None and n_steps:
            if self.axle_dt_s is None or abs(self.axle_dt_s - dt_s) > 1e-12 * dt_s:
                raise ValueError(f"the exact axle series are sampled at {self.axle_dt_s} s, "
                                 f"not at dt_s = {dt_s} s")
            assert self.axle_n_t is not None
            axle = axle.copy()
            for b in range(self.n_batch):
                n_t = int(self.axle_n_t[b])
                axle[b, :n_t] = np.roll(self.axle_z_m[b, :n_t], -(n_steps % n_t), axis=0)
        return dataclasses.replace(
            self, x_start_m=self.x_start_m + self.speed_m_s * (n_steps * float(dt_s)),
            axle_z_m=axle)

    def replace_members(self, mask: ArrayLike, other: RoadInput) -> RoadInput:
        """A copy with the members where ``mask`` (n_batch,) is True taken from ``other``.

        ``other`` has one member per True entry (in order). Grids may differ in length.
        Exact axle series are kept when both inputs have them for the same step.
        """
        m = np.asarray(mask, dtype=bool)
        if m.shape != (self.n_batch,):
            raise ValueError(f"mask must have shape ({self.n_batch},), got {m.shape}")
        if other.n_batch != int(m.sum()):
            raise ValueError(f"other has {other.n_batch} members but mask selects {int(m.sum())}")
        nx = max(self.z_m.shape[1], other.z_m.shape[1])
        z = np.zeros((self.n_batch, nx))
        z[:, : self.z_m.shape[1]] = self.z_m
        z[m] = 0.0
        z[m, : other.z_m.shape[1]] = other.z_m

        def put(a: np.ndarray, b: np.ndarray) -> np.ndarray:
            out = np.array(a, copy=True)
            out[m] = b
            return out

        names = list(self.names or ("",) * self.n_batch)
        for i, j in zip(np.flatnonzero(m), range(other.n_batch), strict=True):
            names[i] = other.names[j] if other.names else ""
        harm = None
        if self.harmonics is not None and other.harmonics is not None:
            nh = max(self.harmonics.shape[1], other.harmonics.shape[1])
            harm = np.zeros((self.n_batch, nh), dtype=complex)
            harm[:, : self.harmonics.shape[1]] = self.harmonics
            harm[m] = 0.0
            harm[m, : other.harmonics.shape[1]] = other.harmonics
        axle = None
        n_t = None
        if (self.axle_z_m is not None and other.axle_z_m is not None
                and self.axle_dt_s == other.axle_dt_s):
            assert self.axle_n_t is not None and other.axle_n_t is not None
            nt = max(self.axle_z_m.shape[1], other.axle_z_m.shape[1])
            axle = np.zeros((self.n_batch, nt, N_AXLES))
            axle[:, : self.axle_z_m.shape[1]] = self.axle_z_m
            axle[m] = 0.0
            axle[m, : other.axle_z_m.shape[1]] = other.axle_z_m
            n_t = put(self.axle_n_t, other.axle_n_t)
        return RoadInput(
            z_m=z, x_first_m=put(self.x_first_m, other.x_first_m),
            dx_m=put(self.dx_m, other.dx_m), n_x_member=put(self.n_x_member, other.n_x_member),
            periodic=put(self.periodic, other.periodic),
            speed_m_s=put(self.speed_m_s, other.speed_m_s),
            axle_distance_m=put(self.axle_distance_m, other.axle_distance_m),
            x_start_m=put(self.x_start_m, other.x_start_m),
            band_hz=put(self.band_hz, other.band_hz), names=tuple(names), harmonics=harm,
            axle_z_m=axle, axle_dt_s=self.axle_dt_s if axle is not None else None,
            axle_n_t=n_t)


class RoadReader:
    """Reads a :class:`RoadInput` at the physics steps of one simulator.

    With exact axle series for this step (``road.axle_dt_s == dt_s``) a block of steps is
    one window per member of the periodic series (compiled: read in place, wrapping;
    without numba: a table of the series tiled to cover the wrap, built on first use);
    otherwise every height is interpolated on the grid (:meth:`RoadInput.heights`).
    """

    def __init__(self, road: RoadInput, dt_s: float, max_steps: int) -> None:
        self.road = road
        self.dt_s = float(dt_s)
        self.max_steps = int(max_steps)
        a = road.axle_z_m
        self.exact = (a is not None and road.axle_dt_s is not None
                      and abs(road.axle_dt_s - self.dt_s) <= 1e-12 * self.dt_s)
        self._flat: FloatArray | None = None
        self._bi = np.arange(road.n_batch)

    def _table(self) -> FloatArray:
        """The series tiled to cover the wrap, (n, (n_t + max_steps)·5) (numpy reading)."""
        if self._flat is None:
            road = self.road
            a = road.axle_z_m
            assert a is not None and road.axle_n_t is not None
            n_b, width = a.shape[0], a.shape[1]
            total = width + self.max_steps
            tiled = np.empty((n_b, total, N_AXLES))
            for b in range(n_b):
                n = int(road.axle_n_t[b])
                reps = -(-total // n)
                tiled[b] = np.tile(a[b, :n], (reps, 1))[:total]
            self._flat = tiled.reshape(n_b, total * N_AXLES)
        return self._flat

    def __getstate__(self) -> dict[str, Any]:
        # the tiled table is derived from the road: rebuilt when needed
        state = dict(self.__dict__)
        state["_flat"] = None
        return state

    def refresh_members(self, mask: ArrayLike) -> None:
        """Re-read the members where ``mask`` is True after an in-place change of the road."""
        if not self.exact or self._flat is None:
            return
        road = self.road
        assert road.axle_z_m is not None and road.axle_n_t is not None
        total = self._flat.shape[1] // N_AXLES
        for b in np.flatnonzero(np.asarray(mask, dtype=bool)):
            n = int(road.axle_n_t[b])
            reps = -(-total // n)
            self._flat[b] = np.tile(road.axle_z_m[b, :n], (reps, 1))[:total].ravel()

    def heights(self, k_first: NDArray[np.int64], n_steps: int) -> FloatArray:
        """Heights (m) at steps ``k_first + j``, j < n_steps, member-major (n_batch, n_steps, 5)."""
        road = self.road
        kern = compiled_helpers()
        if not self.exact or n_steps > self.max_steps:
            if kern is not None:
                out = np.empty((road.n_batch, n_steps, N_AXLES))
                k = k_first
                if not (type(k) is np.ndarray and k.dtype == np.int64
                        and k.shape == (road.n_batch,)):
                    k = np.ascontiguousarray(np.broadcast_to(
                        np.asarray(k_first, dtype=np.int64), (road.n_batch,)))
                if kern.road_heights(road.z_m, road.x_first_m, road.dx_m, road.n_x_member,
                                     road.periodic, road.x_start_m, road.speed_m_s,
                                     road.axle_distance_m, k, n_steps, self.dt_s, out) < 0:
                    return out
            # without numba, or to raise the error of a finite profile's end
            return np.ascontiguousarray(np.moveaxis(road.heights(k_first, n_steps, self.dt_s),
                                                    0, 1))
        assert road.axle_n_t is not None and road.axle_z_m is not None
        if kern is not None:
            out = np.empty((road.n_batch, n_steps, N_AXLES))
            k = k_first
            if not (type(k) is np.ndarray and k.dtype == np.int64
                    and k.shape == (road.n_batch,)):
                k = np.ascontiguousarray(np.broadcast_to(np.asarray(k_first, dtype=np.int64),
                                                         (road.n_batch,)))
            kern.road_window(road.axle_z_m, road.axle_n_t, k, out)
            return out
        start = np.mod(np.asarray(k_first, dtype=np.int64), road.axle_n_t) * N_AXLES
        win = np.lib.stride_tricks.sliding_window_view(self._table(), n_steps * N_AXLES, axis=1)
        return win[self._bi, start].reshape(road.n_batch, n_steps, N_AXLES)


def _resolve_psd(p: str | PSD) -> PSD:
    if isinstance(p, str):
        return road_psd(p)
    if not isinstance(p, RoadPSD | TabulatedRoadPSD):
        raise ValueError(f"road must be a road name or a RoadPSD / TabulatedRoadPSD, got {p!r}")
    return p


def random_road(
    model: VehicleModel,
    road: str | PSD | Sequence[str | PSD],
    duration_s: float,
    dt_s: float,
    rng: np.random.Generator,
    *,
    speed_m_s: ArrayLike | None = None,
    n_batch: int | None = None,
    band_hz: tuple[float, float] = DEFAULT_BAND_HZ,
    amplitudes: Literal["deterministic", "rayleigh"] = "deterministic",
    events: Sequence[RoadEvent] = (),
    x_start_m: float = 0.0,
    exact_delays: bool = True,
    points_per_step: int = 2,
) -> RoadInput:
    """Periodic random road(s) for a batch of trajectories, one independent profile each.

    Every member gets its own profile drawn from ``rng`` (member 0 first) by
    :func:`ride_env.road.generate_profile`, with power only in ``n ∈ [f_lo/V, f_hi/V]``
    cycles/m at that member's speed ``V`` (ISO 8608 classes at their geometric means, see
    :mod:`ride_env.road`). The profile is one period of length ``L = V T``, ``T = N dt_s``
    with ``N = round(max(duration_s, 1/f_lo) / dt_s)`` steps, so a record of ``duration_s``
    covers exactly one period. ``generate_profile`` draws the harmonics on its power-of-two
    grid; the same trigonometric sum is then evaluated exactly (inverse FFTs):

    * on the spatial grid ``dx = V dt_s / points_per_step`` (``z_m``, for plots and for
      grid interpolation);
    * with ``exact_delays`` (default), under every axle at every step: axle n at step k
      reads ``z(x_start + V k dt_s − d_n)`` with the delay applied as a phase shift of each
      harmonic (no interpolation error). Memory: ``5 N`` floats per member (e.g. 410 MB for
      1024 members and a 10 s period); ``exact_delays=False`` keeps only the grid.

    The same ``rng`` state gives bit-identical roads.

    Args:
        model: the vehicle (batch of 1 or n_batch); gives axle distances and, by default,
            speeds.
        road: a road name (Wong's six surfaces, ``iso_a`` .. ``iso_h``), a
            :class:`~ride_env.road.RoadPSD` / user PSD / tabulated PSD, or one per member.
        duration_s: record length (s) the road is sized for (> 0).
        dt_s: physics step (s) of the simulator that will read the road.
        rng: ``numpy.random.Generator``; the only source of randomness.
        speed_m_s: speed per member (m/s); default ``model.speed_m_s``.
        n_batch: number of trajectories (default: from the other arguments).
        band_hz: temporal band (Hz) mapped to spatial frequencies at each speed.
        amplitudes: ``"deterministic"`` (every realisation has the exact band power in every
            harmonic) or ``"rayleigh"`` (Gaussian ensemble); see ``generate_profile``.
        events: bumps, potholes and steps added on top (exactly under every axle). They
            recur every period L and must lie within one period; a step lasts until the end
            of the period.
        x_start_m: position of axle 1 at t = 0 (m), in profile coordinates (grid from 0).
        exact_delays: also store the exact per-axle series (fast and exact reading).
        points_per_step: grid points per step of travel of the spatial grid (integer >= 1).

    Returns:
        A periodic :class:`RoadInput` with ``harmonics`` (events excluded).
    """
    if not isinstance(rng, np.random.Generator):
        raise TypeError(f"rng must be a numpy.random.Generator, got {rng!r}")
    f_lo, f_hi = (float(v) for v in band_hz)
    if not 0.0 < f_lo < f_hi:
        raise ValueError(f"band_hz must satisfy 0 < f_lo < f_hi, got {band_hz!r}")
    duration = float(duration_s)
    dt = float(dt_s)
    if not (math.isfinite(duration) and duration > 0.0):
        raise ValueError(f"duration_s must be > 0 s, got {duration_s!r}")
    if not (math.isfinite(dt) and dt > 0.0):
        raise ValueError(f"dt_s must be > 0 s, got {dt_s!r}")
    if 2.0 * f_hi * dt >= 1.0:
        raise ValueError(f"band top {f_hi} Hz is not below the Nyquist frequency {0.5 / dt} Hz "
                         f"of dt_s = {dt} s")
    r_pts = int(points_per_step)
    if r_pts < 1 or r_pts != points_per_step:
        raise ValueError(f"points_per_step must be an integer >= 1, got {points_per_step!r}")
    roads = [road] if isinstance(road, str) or not isinstance(road, Sequence) else list(road)
    speeds = model.speed_m_s if speed_m_s is None else np.atleast_1d(
        np.asarray(speed_m_s, dtype=float))
    sizes = {len(roads), speeds.size, model.n_batch}
    if n_batch is not None:
        sizes.add(int(n_batch))
    sizes.discard(1)
    if len(sizes) > 1:
        raise ValueError(f"inconsistent batch sizes {sorted(sizes)}: roads ({len(roads)}), "
                         f"speeds ({speeds.size}), model ({model.n_batch})")
    n = sizes.pop() if sizes else 1
    roads = roads * n if len(roads) == 1 else roads
    speeds = np.broadcast_to(speeds, (n,)).astype(float)
    if np.any(~np.isfinite(speeds)) or np.any(speeds <= 0.0):
        raise ValueError(f"speed_m_s must be finite and > 0 m/s, got {speeds}")
    dist = np.broadcast_to(model.axle_distance_m, (n, N_AXLES)).copy()
    for ev in events:
        if not isinstance(ev, RoadEvent):
            raise ValueError(f"events must be RoadEvent (bump/pothole/step), got {ev!r}")

    n_period = max(2, round(max(duration, 1.0 / f_lo) / dt))  # steps per road period
    period_s = n_period * dt
    n_gen = 1 << max(1, math.ceil(math.log2(n_period - 1e-9)))  # generate_profile's grid
    n_x = r_pts * n_period
    n_h = min(n_gen // 2 - 1, (n_period - 1) // 2)
    z = np.empty((n, n_x))
    axle = np.empty((n, n_period, N_AXLES)) if exact_delays else None
    dxs = np.empty(n)
    band = np.empty((n, 2))
    harm = np.zeros((n, n_h), dtype=complex)
    names = []
    h = np.arange(1, n_h + 1)
    for b in range(n):
        psd = _resolve_psd(roads[b])
        v = float(speeds[b])
        length = v * period_s
        dx_gen = length / n_gen
        n_lo, n_hi = spatial_band_for(f_lo, f_hi, v)
        prof = generate_profile(psd, (n_gen - 1) * dx_gen, dx_gen, rng, n_lo, n_hi,
                                amplitudes=amplitudes)
        if prof.x_m.size != n_gen:  # pragma: no cover - guards the grid-size contract
            raise RuntimeError(f"generate_profile returned {prof.x_m.size} points, "
                               f"expected {n_gen}")
        spec = np.fft.rfft(prof.z_m[0]) * (2.0 / n_gen)
        harm[b] = spec[1 : n_h + 1]
        # the same trigonometric sum on the spatial grid ...
        spec_x = np.zeros(n_x // 2 + 1, dtype=complex)
        spec_x[1 : n_h + 1] = harm[b] * (0.5 * n_x)
        zb = np.fft.irfft(spec_x, n=n_x)
        dx = length / n_x
        for ev in events:
            if not (0.0 <= ev.x0_m and ev.x_end_m <= length - dx):
                raise ValueError(f"{ev.kind} at x0_m = {ev.x0_m} m (to {ev.x_end_m} m) must lie "
                                 f"within one road period [0, {length - dx:.3f}] m of member {b}")
        if events:
            zb = RoadProfile(dx * np.arange(n_x), zb).with_events(events).z_m[0]
        z[b] = zb
        # ... and under every axle at every step (delay = phase shift)
        if axle is not None:
            x_k = float(x_start_m) + v * dt * np.arange(n_period)
            for a in range(N_AXLES):
                shift = np.exp(2j * np.pi * h * (float(x_start_m) - dist[b, a]) / length)
                spec_t = np.zeros(n_period // 2 + 1, dtype=complex)
                spec_t[1 : n_h + 1] = harm[b] * shift * (0.5 * n_period)
                col = np.fft.irfft(spec_t, n=n_period)
                for ev in events:
                    col += ev.height_at(np.mod(x_k - dist[b, a], length))
                axle[b, :, a] = col
        dxs[b] = dx
        lo, hi = prof.band_cyc_per_m or (n_lo, n_hi)
        band[b] = (lo * v, hi * v)
        names.append(psd.name if not isinstance(psd, TabulatedRoadPSD) else "tabulated")
    return RoadInput(z_m=z, x_first_m=np.zeros(n), dx_m=dxs,
                     n_x_member=np.full(n, n_x, dtype=np.int64), periodic=np.ones(n, bool),
                     speed_m_s=speeds, axle_distance_m=dist,
                     x_start_m=np.full(n, float(x_start_m)), band_hz=band,
                     names=tuple(names), harmonics=harm, axle_z_m=axle,
                     axle_dt_s=dt if axle is not None else None,
                     axle_n_t=np.full(n, n_period, dtype=np.int64) if axle is not None else None)
