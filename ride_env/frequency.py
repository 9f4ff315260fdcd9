"""Frequency responses of the batched model to the road under axle 1.

Every output y is reported per unit road displacement under axle 1, with each
axle seeing the same profile delayed by its distance behind axle 1 at the
model's speed: U(s) = b(s) z_r1(s), b_n = exp(−s d_n / V).

Two evaluations, equal to round-off:

* ``direct``: solve (s²M + sC + K) X = (s A_r + B_r) b(s) at every frequency
  (batched LAPACK solves);
* ``modal``: one eigendecomposition of the first-order system per configuration,
  then a sum over the 30 poles, (sI − A)⁻¹ = V diag(1/(s − λ)) V⁻¹. This is what
  makes a 41 × 41 sweep at 1000 frequencies take about a second.
"""

from __future__ import annotations

import os
from collections.abc import Sequence
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass
from typing import Literal

import numpy as np

from ride_env.model import OutputSpec, VehicleModel

__all__ = ["FrequencyResponse", "default_grid_hz", "frequency_response"]

Method = Literal["direct", "modal"]


def default_grid_hz(f_lo_hz: float = 0.1, f_hi_hz: float = 50.0, n: int = 1000) -> np.ndarray:
    """Logarithmic frequency grid (Hz), the package default 0.1–50 Hz."""
    if not (0 < f_lo_hz < f_hi_hz) or n < 2:
        raise ValueError(f"need 0 < f_lo_hz < f_hi_hz and n >= 2, got {f_lo_hz!r}, {f_hi_hz!r}, "
                         f"{n!r}")
    return np.geomspace(f_lo_hz, f_hi_hz, int(n))


@dataclass(frozen=True)
class FrequencyResponse:
    """Complex frequency responses H (n_batch, n_outputs, n_f) to z_r1.

    Units of each row: the output's unit per metre of road displacement.
    """

    f_hz: np.ndarray
    H: np.ndarray
    outputs: tuple[str, ...]
    units: tuple[str, ...]

    def __iter__(self):  # unpack like python-control: f, H = response
        return iter((self.f_hz, self.H))

    def __getitem__(self, name: str) -> np.ndarray:
        """H of one output by name, shape (n_batch, n_f)."""
        try:
            return self.H[:, self.outputs.index(name)]
        except ValueError:
            raise KeyError(f"output {name!r} not in this response; have {self.outputs}") from None

    def magnitude(self, name: str) -> np.ndarray:
        """|H| of one output, (n_batch, n_f)."""
        return np.abs(self[name])


def _validate_grid(f_hz: np.ndarray) -> np.ndarray:
    f = np.asarray(f_hz, dtype=float)
    if f.ndim != 1 or f.size == 0:
        raise ValueError(f"f_hz must be a non-empty 1-D array, got shape {f.shape}")
    if not np.all(np.isfinite(f)) or np.any(f < 0):
        raise ValueError("f_hz must be finite and non-negative (Hz)")
    return f


def _output_matrices(specs: Sequence[OutputSpec]) -> tuple[np.ndarray, ...]:
    return tuple(np.stack([getattr(o, k) for o in specs], axis=1)
                 for k in ("cx", "cv", "ca", "du", "dv"))


def frequency_response(model: VehicleModel, outputs: Sequence[str], f_hz: np.ndarray,
                       method: Method = "direct", chunk: int = 64,
                       workers: int | None = None) -> FrequencyResponse:
    """Frequency responses of named outputs to the road under axle 1.

    Args:
        model: batched vehicle model.
        outputs: output names (``model.outputs()`` lists them).
        f_hz: frequencies (Hz), 1-D.
        method: ``direct`` (solve per frequency) or ``modal`` (pole sum).
        chunk: batch members per block of the modal evaluation (memory bound).
        workers: threads over blocks (default: the number of CPUs); results do not
            depend on it.

    Returns:
        FrequencyResponse with H of shape (n_batch, n_outputs, n_f).
    """
    f = _validate_grid(f_hz)
    if method not in ("direct", "modal"):
        raise ValueError(f"method {method!r} is not allowed; allowed: direct, modal")
    specs = model.outputs(list(outputs))
    cx, cv, ca, du, dv = _output_matrices(specs)
    s = 2j * np.pi * f  # (n_f,)
    feed = bool(np.any(du) or np.any(dv))
    H = np.empty((model.n_batch, len(specs), f.size), dtype=complex)
    step = chunk if method == "modal" else max(1, chunk // 8)
    fn = _modal if method == "modal" else _direct

    def block(i: int) -> None:
        sl = slice(i, i + step)
        sub = model.select(sl) if model.n_batch > step else model
        # b_n(s) = exp(−s τ_n): (n_chunk, 5, n_f)
        b = np.exp(-sub.axle_delay_s[:, :, None] * s[None, None, :])
        h = fn(sub, s, b, cx[sl], cv[sl], ca[sl])
        if feed:  # feed-through of the road itself (strokes across tires, wheel forces)
            h += du[sl].astype(complex) @ b
            h += s * (dv[sl].astype(complex) @ b)
        H[sl] = h

    starts = range(0, model.n_batch, step)
    n_workers = min(workers if workers is not None else (os.cpu_count() or 1), len(starts))
    if n_workers > 1:  # numpy releases the GIL in these kernels: blocks run in parallel
        with ThreadPoolExecutor(n_workers) as pool:
            list(pool.map(block, starts))
    else:
        for i in starts:
            block(i)
    return FrequencyResponse(f_hz=f, H=H, outputs=tuple(outputs),
                             units=tuple(f"{o.unit}/m" for o in specs))


def _direct(model: VehicleModel, s: np.ndarray, b: np.ndarray, cx: np.ndarray,
            cv: np.ndarray, ca: np.ndarray) -> np.ndarray:
    ss = s[None, :, None, None]
    Z = ss**2 * model.M[:, None] + ss * model.C[:, None] + model.K[:, None]
    F = (model.Ar @ b) * s[None, None, :] + model.Br @ b  # (n_b, 15, n_f)
    X = np.linalg.solve(Z, np.swapaxes(F, 1, 2)[..., None])[..., 0]  # (n_b, n_f, 15)
    X = np.swapaxes(X, 1, 2)  # (n_b, 15, n_f)
    return _combine(cx, cv, ca, X, s)


def _combine(cx: np.ndarray, cv: np.ndarray, ca: np.ndarray, X: np.ndarray,
             s: np.ndarray) -> np.ndarray:
    """(cx + s cv + s² ca) X for X (n_b, n, n_f), one batched product."""
    n_out = cx.shape[1]
    Y = np.concatenate([cx, cv, ca], axis=1).astype(complex) @ X  # (n_b, 3 n_out, n_f)
    return Y[:, :n_out] + s * Y[:, n_out:2 * n_out] + s**2 * Y[:, 2 * n_out:]


def _modal(model: VehicleModel, s: np.ndarray, b: np.ndarray, cx: np.ndarray, cv: np.ndarray,
           ca: np.ndarray) -> np.ndarray:
    A, _, _ = model.state_space()
    lam, V = np.linalg.eig(A)  # (n_b, 30), (n_b, 30, 30)
    W = np.linalg.inv(V)
    Minv = np.linalg.inv(model.M)
    nd = model.n_dof  # 15 (the thesis), more with frames.n_modes > 1
    Psi = W[:, :, nd:] @ Minv  # (n_b, 30, 15)
    alpha = Psi @ model.Ar  # (n_b, 30, 5)
    beta = Psi @ model.Br
    Phi = V[:, :nd, :]  # (n_b, 15, 30)
    # modal forcing r_k(s) = Σ_n (s α_kn + β_kn) b_n(s), then q_k = r_k / (s − λ_k)
    n_m = lam.shape[1]
    ab = np.concatenate([alpha, beta], axis=1) @ b  # (n_b, 60, n_f)
    q = ab[:, :n_m] * s
    q += ab[:, n_m:]
    q /= s[None, None, :] - lam[:, :, None]  # (n_b, 30, n_f)
    n_out = cx.shape[1]
    O = np.concatenate([cx, cv, ca], axis=1).astype(complex) @ Phi  # (n_b, 3 n_out, 30)
    Y = O @ q
    return Y[:, :n_out] + s * Y[:, n_out:2 * n_out] + s**2 * Y[:, 2 * n_out:]
