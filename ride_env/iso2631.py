"""ISO 2631-1:1997 frequency weightings, band RMS, comfort classes and 1974 boundaries.

Everything here works in SI units: frequencies in Hz (the analog transfer-function
coefficients alone are in the Laplace variable ``s`` in rad/s), accelerations in m/s²,
one-sided acceleration PSDs in (m/s²)²/Hz. All functions are vectorised over numpy arrays.

Contents
--------
* Analog weightings Wk (vertical, seat) and Wd (horizontal, seat) of ISO 2631-1:1997
  Annex A, band limiting Hh·Hl included: :func:`weighting_response`,
  :func:`weighting_magnitude`, :func:`weighting_tf`, :func:`weighting_zpk`,
  :func:`weighting_sections`.
* Table 3 factors at the nominal one-third-octave centres (package data
  ``ride_env/data/iso2631_table3.csv``): :data:`THIRD_OCTAVE_CENTRES_HZ`,
  :func:`table3_factor`, :func:`third_octave_bands`, :func:`band_edges`,
  :func:`exact_centre_hz`.
* Band RMS from a one-sided PSD, the thesis's three-point method and an exact
  integration: :func:`band_rms_thesis`, :func:`band_rms_exact`; weighted RMS:
  :func:`weighted_bands_thesis`, :func:`weighted_rms_thesis`, :func:`weighted_rms_exact`.
* Axis combination and Annex C comfort reaction: :func:`combined`, :func:`comfort_class`.
* ISO 2631 (1974/1978) time-dependent boundaries: :func:`fdp_boundary`,
  :func:`reduced_comfort_boundary`, :func:`exposure_limit`.
* Causal discrete weighting filters for time-domain simulation:
  :func:`discrete_weighting_sos`, :func:`discrete_prewarp_hz`,
  :func:`discrete_weighting_error`, :class:`WeightingFilter`; and :class:`RunningRMS`.

Source of the numbers: ``shared/reference/iso2631.md`` (ISO 2631-1:1997 Annex A and
Table 3, Annex C; ISO 2631 1974/1978 FDP boundaries).
"""

from __future__ import annotations

import csv
import functools
from dataclasses import dataclass
from importlib import resources

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy import signal

__all__ = [
    "COMFORT_CLASSES",
    "COMFORT_THRESHOLDS",
    "FDP_AXES",
    "FDP_EXPOSURES_H",
    "THIRD_OCTAVE_CENTRES_HZ",
    "WEIGHTING_NAMES",
    "WEIGHTING_PARAMETERS",
    "RunningRMS",
    "WeightingFilter",
    "WeightingParameters",
    "band_edges",
    "band_rms_exact",
    "band_rms_thesis",
    "combined",
    "comfort_class",
    "discrete_prewarp_hz",
    "discrete_weighting_error",
    "discrete_weighting_sos",
    "exact_centre_hz",
    "exposure_limit",
    "fdp_boundary",
    "reduced_comfort_boundary",
    "sos_state_space",
    "table3_factor",
    "third_octave_bands",
    "weighted_bands_thesis",
    "weighted_rms_exact",
    "weighted_rms_thesis",
    "weighting_magnitude",
    "weighting_response",
    "weighting_sections",
    "weighting_tf",
    "weighting_zpk",
]

FloatArray = NDArray[np.float64]

# ---------------------------------------------------------------------------------------
# Analog weightings (ISO 2631-1:1997 Annex A)
# ---------------------------------------------------------------------------------------

WEIGHTING_NAMES: tuple[str, ...] = ("Wk", "Wd")
_Q_BAND = 1.0 / np.sqrt(2.0)  # Q1 = Q2 = 1/sqrt(2)


@dataclass(frozen=True)
class WeightingParameters:
    """Annex A parameters of one weighting (frequencies in Hz).

    ``f5``, ``q5``, ``f6``, ``q6`` are ``None`` when the weighting has no upward step
    (Wd). ``k`` is the overall gain K.
    """

    f1: float
    f2: float
    f3: float
    f4: float
    q4: float
    f5: float | None
    q5: float | None
    f6: float | None
    q6: float | None
    k: float


WEIGHTING_PARAMETERS: dict[str, WeightingParameters] = {
    "Wk": WeightingParameters(0.4, 100.0, 12.5, 12.5, 0.63, 2.37, 0.91, 3.35, 0.91, 1.0),
    "Wd": WeightingParameters(0.4, 100.0, 2.0, 2.0, 0.63, None, None, None, None, 1.0),
}


def _canonical_weighting(name: str) -> str:
    """Return ``"Wk"`` or ``"Wd"`` for ``name`` (case-insensitive), else raise ValueError."""
    if isinstance(name, str):
        for allowed in WEIGHTING_NAMES:
            if name.strip().lower() == allowed.lower():
                return allowed
    raise ValueError(
        f"unknown weighting {name!r}; allowed values: {', '.join(map(repr, WEIGHTING_NAMES))}"
    )


@dataclass(frozen=True)
class _Section:
    """One analog second-order section b(s)/a(s) (s in rad/s, coefficients highest first)."""

    label: str
    b: tuple[float, float, float]
    a: tuple[float, float, float]
    f_char_hz: float  # characteristic frequency, the default pre-warp frequency


@functools.cache
def _sections(name: str) -> tuple[_Section, ...]:
    p = WEIGHTING_PARAMETERS[_canonical_weighting(name)]
    w1, w2, w3, w4 = (2.0 * np.pi * f for f in (p.f1, p.f2, p.f3, p.f4))
    secs = [
        # high-pass band limit  Hh = s^2 / (s^2 + s w1/Q1 + w1^2); K folded in here
        _Section("Hh", (p.k, 0.0, 0.0), (1.0, w1 / _Q_BAND, w1 * w1), p.f1),
        # low-pass band limit   Hl = w2^2 / (s^2 + s w2/Q2 + w2^2)
        _Section("Hl", (0.0, 0.0, w2 * w2), (1.0, w2 / _Q_BAND, w2 * w2), p.f2),
        # a-v transition        Ht = (1 + s/w3) / (1 + s/(Q4 w4) + s^2/w4^2)
        _Section("Ht", (0.0, 1.0 / w3, 1.0), (1.0 / w4**2, 1.0 / (p.q4 * w4), 1.0), p.f4),
    ]
    if p.f5 is not None:
        assert p.f6 is not None and p.q5 is not None and p.q6 is not None
        w5, w6 = 2.0 * np.pi * p.f5, 2.0 * np.pi * p.f6
        g = (w5 / w6) ** 2
        # upward step Hs = [(1 + s/(Q5 w5) + s^2/w5^2) / (1 + s/(Q6 w6) + s^2/w6^2)] (w5/w6)^2
        secs.append(
            _Section(
                "Hs",
                (g / w5**2, g / (p.q5 * w5), g),
                (1.0 / w6**2, 1.0 / (p.q6 * w6), 1.0),
                float(np.sqrt(p.f5 * p.f6)),
            )
        )
    return tuple(secs)


def weighting_sections(name: str) -> list[tuple[FloatArray, FloatArray]]:
    """Analog second-order sections ``[(b, a), ...]`` of a weighting.

    Each ``b``/``a`` holds three polynomial coefficients in ``s`` (rad/s), highest power
    first; the product of the sections is the weighting. Order: Hh (with K), Hl, Ht and,
    for Wk, Hs.
    """
    return [(np.array(s.b), np.array(s.a)) for s in _sections(name)]


def _eval_sections(secs: tuple[_Section, ...], s: np.ndarray) -> np.ndarray:
    h = np.ones(np.shape(s), dtype=complex)
    for sec in secs:
        h = h * (np.polyval(sec.b, s) / np.polyval(sec.a, s))
    return h


def weighting_response(name: str, f_hz: ArrayLike) -> NDArray[np.complex128]:
    """Complex frequency response W(j2πf) of the analog weighting ``name``.

    Parameters
    ----------
    name : {"Wk", "Wd"}
        Weighting (case-insensitive).
    f_hz : array_like
        Frequencies in Hz (any shape).

    Returns
    -------
    ndarray of complex, same shape as ``f_hz``: W = K·Hh·Hl·Ht·Hs (dimensionless).
    """
    secs = _sections(_canonical_weighting(name))
    f = np.asarray(f_hz, dtype=float)
    return _eval_sections(secs, 2j * np.pi * f)


def weighting_magnitude(name: str, f_hz: ArrayLike) -> FloatArray:
    """|W(j2πf)| of the analog weighting (dimensionless), same shape as ``f_hz`` (Hz)."""
    return np.abs(weighting_response(name, f_hz))


def weighting_tf(name: str) -> tuple[FloatArray, FloatArray]:
    """Analog transfer function ``(num, den)`` of the weighting, band limiting included.

    Polynomials in ``s`` (rad/s), highest power first, ``den`` monic; usable with
    ``scipy.signal.freqs(num, den, worN=2*pi*f_hz)``.
    """
    num = np.array([1.0])
    den = np.array([1.0])
    for sec in _sections(_canonical_weighting(name)):
        num = np.polymul(num, sec.b)
        den = np.polymul(den, sec.a)
    num = np.trim_zeros(num, "f")
    lead = den[0]
    return num / lead, den / lead


def weighting_zpk(name: str) -> tuple[NDArray[np.complex128], NDArray[np.complex128], float]:
    """Analog zeros, poles (rad/s) and gain of the weighting (``scipy.signal`` zpk form)."""
    zeros: list[complex] = []
    poles: list[complex] = []
    gain = 1.0
    for sec in _sections(_canonical_weighting(name)):
        b = np.trim_zeros(np.asarray(sec.b), "f")
        zeros.extend(np.roots(b))
        poles.extend(np.roots(sec.a))
        gain *= b[0] / sec.a[0]
    return np.array(zeros, dtype=complex), np.array(poles, dtype=complex), float(gain)


# ---------------------------------------------------------------------------------------
# Table 3 and one-third-octave bands
# ---------------------------------------------------------------------------------------

_TABLE3_FILE = "iso2631_table3.csv"


@functools.cache
def _table3() -> tuple[FloatArray, dict[str, FloatArray]]:
    """(nominal centres Hz, {"Wk": factor, "Wd": factor}) from the package CSV (÷1000)."""
    text = resources.files("ride_env.data").joinpath(_TABLE3_FILE).read_text(encoding="utf-8")
    lines = [ln for ln in text.splitlines() if ln.strip() and not ln.lstrip().startswith("#")]
    rows = list(csv.DictReader(lines))
    fc = np.array([float(r["fc_hz"]) for r in rows])
    factors = {
        "Wk": np.array([float(r["wk"]) for r in rows]) / 1000.0,
        "Wd": np.array([float(r["wd"]) for r in rows]) / 1000.0,
    }
    for arr in (fc, *factors.values()):
        arr.setflags(write=False)
    return fc, factors


THIRD_OCTAVE_CENTRES_HZ: FloatArray = _table3()[0]
"""Nominal one-third-octave centre frequencies of ISO 2631-1 Table 3, 0.1 … 100 Hz (read-only)."""

_REL_TOL_NOMINAL = 1e-9


def _table_index(fc_hz: ArrayLike) -> np.ndarray:
    fc = np.asarray(fc_hz, dtype=float)
    table = THIRD_OCTAVE_CENTRES_HZ
    idx = np.searchsorted(table, fc).clip(0, table.size - 1)
    idx_lo = (idx - 1).clip(0, table.size - 1)
    pick = np.where(np.abs(table[idx_lo] - fc) < np.abs(table[idx] - fc), idx_lo, idx)
    ok = np.abs(table[pick] - fc) <= _REL_TOL_NOMINAL * np.abs(fc)
    if not np.all(ok):
        bad = np.unique(fc[~ok])
        raise ValueError(
            f"frequency {bad.tolist()} Hz is not a nominal one-third-octave centre of "
            f"ISO 2631-1 Table 3; allowed values (Hz): {table.tolist()}"
        )
    return pick


def table3_factor(name: str, fc_hz: ArrayLike) -> FloatArray:
    """Tabulated weighting factor (ISO 2631-1:1997 Table 3, printed value ÷ 1000).

    Parameters
    ----------
    name : {"Wk", "Wd"}
    fc_hz : array_like
        Nominal centre frequencies in Hz; each must be one of
        :data:`THIRD_OCTAVE_CENTRES_HZ` (relative tolerance 1e-9), otherwise ValueError.

    Returns
    -------
    ndarray, same shape as ``fc_hz``: the factor (dimensionless, e.g. 0.482 for Wk at 1 Hz).
    """
    key = _canonical_weighting(name)
    return _table3()[1][key][_table_index(fc_hz)]


def exact_centre_hz(fc_hz: ArrayLike) -> FloatArray:
    """Exact base-10 one-third-octave centre 10^(n/10) Hz nearest to a nominal centre.

    Raises ValueError if ``fc_hz`` is more than 2 % away from every exact centre (it is
    then no nominal one-third-octave frequency).
    """
    fc = np.asarray(fc_hz, dtype=float)
    if np.any(~np.isfinite(fc)) or np.any(fc <= 0):
        raise ValueError("centre frequencies must be finite and > 0 Hz")
    n = np.round(10.0 * np.log10(fc))
    exact = 10.0 ** (n / 10.0)
    if np.any(np.abs(fc / exact - 1.0) > 0.02):
        raise ValueError(
            f"{fc[np.abs(fc / exact - 1.0) > 0.02].tolist()} Hz is not within 2 % of a "
            "base-10 one-third-octave centre 10^(n/10) Hz"
        )
    return exact


BAND_EDGE_KINDS: tuple[str, ...] = ("thesis", "exact", "base2")


def band_edges(fc_hz: ArrayLike, kind: str = "thesis") -> tuple[FloatArray, FloatArray]:
    """Lower and upper edges (Hz) of the one-third-octave band(s) centred at ``fc_hz``.

    kind
        ``"thesis"``: ``0.89·fc`` and ``1.12·fc`` with ``fc`` as given (the thesis's method).
        ``"exact"``: ``c·10^(-1/20)`` and ``c·10^(+1/20)`` with ``c = exact_centre_hz(fc)``,
        the IEC 61260 base-10 bands; adjacent bands are contiguous (the upper edge of one is
        the lower edge of the next), so they tile the frequency axis.
        ``"base2"``: ``fc·2^(-1/6)`` and ``fc·2^(+1/6)`` with ``fc`` as given (base-2 bands;
        not contiguous on the nominal centres, they overlap by ≈ 0.08 %).
    """
    fc = np.asarray(fc_hz, dtype=float)
    if kind == "thesis":
        return 0.89 * fc, 1.12 * fc
    if kind == "exact":
        c = exact_centre_hz(fc)
        g = 10.0 ** (1.0 / 20.0)
        return c / g, c * g
    if kind == "base2":
        g = 2.0 ** (1.0 / 6.0)
        return fc / g, fc * g
    raise ValueError(f"unknown band-edge kind {kind!r}; allowed values: {BAND_EDGE_KINDS}")


def third_octave_bands(
    f_lo_hz: float = 0.1, f_hi_hz: float = 50.0, kind: str = "thesis"
) -> tuple[FloatArray, FloatArray, FloatArray]:
    """Nominal Table 3 centres in ``[f_lo_hz, f_hi_hz]`` (Hz) and their band edges.

    Returns ``(centres, lower_edges, upper_edges)`` in Hz; edges by :func:`band_edges`
    with ``kind``. The bounds refer to the centres (inclusive, relative tolerance 1e-9).
    """
    fc = THIRD_OCTAVE_CENTRES_HZ
    sel = (fc >= f_lo_hz * (1 - _REL_TOL_NOMINAL)) & (fc <= f_hi_hz * (1 + _REL_TOL_NOMINAL))
    if not np.any(sel):
        raise ValueError(
            f"no Table 3 centre in [{f_lo_hz}, {f_hi_hz}] Hz; centres span {fc[0]}–{fc[-1]} Hz"
        )
    centres = fc[sel].copy()
    lo, hi = band_edges(centres, kind)
    return centres, lo, hi


# ---------------------------------------------------------------------------------------
# PSD integration helpers
# ---------------------------------------------------------------------------------------


def _check_grid(f_hz: ArrayLike, psd: ArrayLike) -> tuple[FloatArray, FloatArray]:
    f = np.asarray(f_hz, dtype=float)
    p = np.asarray(psd, dtype=float)
    if f.ndim != 1 or f.size < 2:
        raise ValueError("f_hz must be a 1-D array of at least two frequencies")
    if not np.all(np.isfinite(f)) or np.any(np.diff(f) <= 0):
        raise ValueError("f_hz must be finite and strictly increasing")
    if p.ndim < 1 or p.shape[-1] != f.size:
        raise ValueError(
            f"psd must have shape (..., {f.size}) with frequency on the last axis; got {p.shape}"
        )
    if not np.all(np.isfinite(p)) or np.any(p < 0):
        raise ValueError("psd must be finite and non-negative")
    return f, p


def _locate(f: FloatArray, x: FloatArray) -> tuple[np.ndarray, FloatArray, FloatArray]:
    """Segment index i (f[i] <= x <= f[i+1]), fraction t and clipped x, for x within f."""
    tol = 1e-9 * (f[-1] - f[0])
    if np.any(x < f[0] - tol) or np.any(x > f[-1] + tol):
        raise ValueError(
            f"the frequency grid [{f[0]:.6g}, {f[-1]:.6g}] Hz does not cover the required "
            f"range [{np.min(x):.6g}, {np.max(x):.6g}] Hz"
        )
    x = np.clip(x, f[0], f[-1])
    i = (np.searchsorted(f, x, side="right") - 1).clip(0, f.size - 2)
    t = (x - f[i]) / (f[i + 1] - f[i])
    return i, t, x


def _interp_last(p: FloatArray, i: np.ndarray, t: FloatArray) -> FloatArray:
    """Linear interpolation of p (..., n) at located points, result (..., *i.shape)."""
    return p[..., i] * (1.0 - t) + p[..., i + 1] * t


def _integrate(f: FloatArray, g: FloatArray, a: FloatArray, b: FloatArray) -> FloatArray:
    """∫_a^b g df by the trapezoid rule on the grid points strictly inside (a, b), with g
    linearly interpolated at a and b; a, b are 1-D (n_bands,), result (..., n_bands)."""
    seg = 0.5 * (g[..., 1:] + g[..., :-1]) * np.diff(f)
    cum = np.concatenate([np.zeros((*g.shape[:-1], 1)), np.cumsum(seg, axis=-1)], axis=-1)

    def primitive(x: FloatArray) -> FloatArray:
        i, t, xc = _locate(f, x)
        gx = _interp_last(g, i, t)
        return cum[..., i] + 0.5 * (g[..., i] + gx) * (xc - f[i])

    return primitive(b) - primitive(a)


# ---------------------------------------------------------------------------------------
# Band RMS and weighted RMS
# ---------------------------------------------------------------------------------------


def band_rms_thesis(f_hz: ArrayLike, psd: ArrayLike, fc_hz: ArrayLike) -> FloatArray:
    """One-third-octave band RMS by the thesis's three-point method.

    For each centre ``fc`` the PSD is linearly interpolated (on the grid ``f_hz``) at
    ``lo = 0.89·fc``, ``fc`` and ``hi = 1.12·fc``, and the band mean square is the
    trapezoid over those three points::

        RMS² = ½(S(lo) + S(fc))·(fc − lo) + ½(S(fc) + S(hi))·(hi − fc)

    (for a flat PSD ``S`` this is exactly ``S·(1.12 − 0.89)·fc``).

    Parameters
    ----------
    f_hz : (n_f,) array
        Strictly increasing frequency grid in Hz; must cover ``[0.89·min fc, 1.12·max fc]``.
    psd : (..., n_f) array
        One-sided PSD, e.g. acceleration in (m/s²)²/Hz; leading axes are batch axes.
    fc_hz : (n_b,) array_like
        Band centres in Hz (any positive values; normally nominal Table 3 centres).

    Returns
    -------
    (..., n_b) array of band RMS values (e.g. m/s²).
    """
    f, p = _check_grid(f_hz, psd)
    fc = np.atleast_1d(np.asarray(fc_hz, dtype=float))
    lo, hi = band_edges(fc, "thesis")
    pts = np.stack([lo, fc, hi], axis=-1)  # (n_b, 3)
    i, t, _ = _locate(f, pts)
    s = _interp_last(p, i, t)  # (..., n_b, 3)
    ms = 0.5 * (s[..., 0] + s[..., 1]) * (fc - lo) + 0.5 * (s[..., 1] + s[..., 2]) * (hi - fc)
    return np.sqrt(ms)


def band_rms_exact(
    f_hz: ArrayLike,
    psd: ArrayLike,
    fc_hz: ArrayLike,
    edges: str | tuple[ArrayLike, ArrayLike] = "exact",
) -> FloatArray:
    """One-third-octave band RMS by integrating the PSD over each band on the grid.

    ``RMS² = ∫_lo^hi S(f) df`` by the trapezoid rule over the grid points strictly inside
    ``(lo, hi)``, closed at each end by a sub-interval whose end value is the PSD linearly
    interpolated at the edge (so that, for adjacent bands sharing an edge, the band mean
    squares add up exactly to the trapezoid integral over the union).

    Parameters
    ----------
    f_hz : (n_f,) array
        Strictly increasing frequency grid in Hz covering all band edges.
    psd : (..., n_f) array
        One-sided PSD; leading axes are batch axes.
    fc_hz : (n_b,) array_like
        Band centres in Hz.
    edges : {"exact", "thesis", "base2"} or (lower, upper)
        Band-edge kind for :func:`band_edges`, or explicit edge arrays in Hz.

    Returns
    -------
    (..., n_b) array of band RMS values.
    """
    f, p = _check_grid(f_hz, psd)
    fc = np.atleast_1d(np.asarray(fc_hz, dtype=float))
    if isinstance(edges, str):
        lo, hi = band_edges(fc, edges)
    else:
        lo = np.broadcast_to(np.asarray(edges[0], dtype=float), fc.shape)
        hi = np.broadcast_to(np.asarray(edges[1], dtype=float), fc.shape)
    if np.any(hi <= lo):
        raise ValueError("each band's upper edge must exceed its lower edge")
    ms = _integrate(f, p, lo, hi)
    return np.sqrt(np.maximum(ms, 0.0))


def weighted_bands_thesis(
    f_hz: ArrayLike, psd: ArrayLike, name: str, f_lo: float = 0.1, f_hi: float = 50.0
) -> tuple[FloatArray, FloatArray]:
    """Weighted band RMS values ``w_i·a_i`` by the thesis's method.

    ``a_i`` is :func:`band_rms_thesis` at the nominal Table 3 centres ``fc_i`` in
    ``[f_lo, f_hi]`` (Hz) and ``w_i`` the Table 3 factor of weighting ``name`` at ``fc_i``.

    Returns ``(fc, w·a)`` with ``fc`` (n_b,) in Hz and ``w·a`` of shape (..., n_b).
    """
    key = _canonical_weighting(name)
    fc, _, _ = third_octave_bands(f_lo, f_hi)
    return fc, table3_factor(key, fc) * band_rms_thesis(f_hz, psd, fc)


def weighted_rms_thesis(
    f_hz: ArrayLike, psd: ArrayLike, name: str, f_lo: float = 0.1, f_hi: float = 50.0
) -> FloatArray:
    """Frequency-weighted RMS by the thesis's method, ``a_w = √(Σ (w_i·a_i)²)``.

    See :func:`weighted_bands_thesis` (bands with nominal centres in ``[f_lo, f_hi]`` Hz,
    three-point band RMS, Table 3 factor at the nominal centre). ``psd`` has shape
    (..., n_f); the result has shape ``psd.shape[:-1]`` (0-d array for a single PSD).
    """
    _, wa = weighted_bands_thesis(f_hz, psd, name, f_lo, f_hi)
    return np.sqrt(np.sum(wa * wa, axis=-1))


def weighted_rms_exact(
    f_hz: ArrayLike, psd: ArrayLike, name: str, f_lo: float = 0.1, f_hi: float = 50.0
) -> FloatArray:
    """Frequency-weighted RMS ``√(∫_{f_lo}^{f_hi} |W(f)|² S(f) df)`` on the grid.

    The integrand ``|W(f)|²·S(f)`` (analog weighting ``name``) is evaluated at the grid
    points and integrated by the trapezoid rule between ``f_lo`` and ``f_hi`` (Hz), the
    integrand being linearly interpolated at those limits (the grid must cover them).
    ``psd`` has shape (..., n_f); the result has shape ``psd.shape[:-1]``.
    """
    f, p = _check_grid(f_hz, psd)
    if not f_hi > f_lo:
        raise ValueError("f_hi must exceed f_lo")
    g = p * weighting_magnitude(name, f) ** 2
    ms = _integrate(f, g, np.array([float(f_lo)]), np.array([float(f_hi)]))[..., 0]
    return np.sqrt(np.maximum(ms, 0.0))


# ---------------------------------------------------------------------------------------
# Axis combination and comfort (Annex C)
# ---------------------------------------------------------------------------------------


def combined(
    a_wx: ArrayLike,
    a_wz: ArrayLike,
    kx: float = 1.0,
    kz: float = 1.0,
    a_wy: ArrayLike = 0.0,
    ky: float = 1.0,
) -> FloatArray:
    """Vibration total value ``a_v = √(kx²a_wx² + ky²a_wy² + kz²a_wz²)`` (m/s²).

    Comfort on a seat: ``kx = ky = kz = 1`` (health: ``kx = ky = 1.4``). Broadcasts.
    This is the package's one a_v formula (:func:`ride_env.metrics.iso_metrics`, the
    simulator, the envs and the analysis use it).
    """
    ax, az = np.asarray(a_wx, dtype=float), np.asarray(a_wz, dtype=float)
    sx, sz = (ax * ax if kx == 1.0 else (kx * ax) ** 2), (az * az if kz == 1.0 else
                                                         (kz * az) ** 2)
    if (type(a_wy) is float and a_wy == 0.0) or (np.ndim(a_wy) == 0 and float(a_wy) == 0.0):
        # no lateral axis: the same sum, faster
        return np.sqrt(sx + sz)
    ay = np.asarray(a_wy, dtype=float)
    return np.sqrt(sx + (ky * ay) ** 2 + sz)


COMFORT_CLASSES: tuple[str, ...] = (
    "not uncomfortable",
    "a little uncomfortable",
    "fairly uncomfortable",
    "uncomfortable",
    "very uncomfortable",
    "extremely uncomfortable",
)
COMFORT_THRESHOLDS: dict[str, tuple[float, ...]] = {
    # a class begins where the previous class's Annex C range ends
    "upper": (0.315, 0.63, 1.0, 1.6, 2.5),
    # a class begins at the lower end of its own Annex C range
    "lower": (0.315, 0.5, 0.8, 1.25, 2.0),
}


def comfort_class(a_v: ArrayLike, rule: str = "upper") -> str | NDArray[np.str_]:
    """Likely reaction to a vibration total value ``a_v`` (m/s²), ISO 2631-1 Annex C.

    Annex C's ranges overlap (< 0.315; 0.315–0.63; 0.5–1; 0.8–1.6; 1.25–2.5; > 2), so a
    rule is needed. ``rule="upper"`` (default): a class holds over its whole range and
    gives way only above its upper end, i.e. the thresholds are 0.315, 0.63, 1.0, 1.6 and
    2.5 m/s². ``rule="lower"``: a class starts at the lower end of its own range,
    thresholds 0.315, 0.5, 0.8, 1.25 and 2.0 m/s². A value equal to a threshold belongs
    to the higher class. Example: 0.45 m/s² → "a little uncomfortable" under both rules.

    Returns a ``str`` for a scalar input, else an array of ``str`` of the input's shape.
    """
    if rule not in COMFORT_THRESHOLDS:
        raise ValueError(f"unknown rule {rule!r}; allowed values: {tuple(COMFORT_THRESHOLDS)}")
    a = np.asarray(a_v, dtype=float)
    if np.any(~np.isfinite(a)) or np.any(a < 0):
        raise ValueError("a_v must be finite and non-negative (m/s²)")
    idx = np.searchsorted(np.array(COMFORT_THRESHOLDS[rule]), a, side="right")
    labels = np.array(COMFORT_CLASSES)[idx]
    if labels.ndim == 0:
        return str(labels)
    return labels


# ---------------------------------------------------------------------------------------
# ISO 2631 (1974/1978) time-dependent boundaries
# ---------------------------------------------------------------------------------------

FDP_EXPOSURES_H: tuple[float, ...] = (24.0, 16.0, 8.0, 4.0, 2.5, 1.0, 25 / 60, 16 / 60, 1 / 60)
_FDP_EXPOSURE_LABELS = ("24 h", "16 h", "8 h", "4 h", "2.5 h", "1 h", "25 min", "16 min", "1 min")
_FDP_A_VERTICAL = (0.14, 0.212, 0.315, 0.53, 0.71, 1.18, 1.80, 2.12, 2.80)
_FDP_B_HORIZONTAL = (0.10, 0.15, 0.224, 0.355, 0.50, 0.85, 1.25, 1.50, 2.0)
FDP_AXES: tuple[str, ...] = ("vertical", "longitudinal", "lateral")


def _fdp_level(exposure_h: float, axis: str) -> float:
    if axis not in FDP_AXES:
        raise ValueError(f"unknown axis {axis!r}; allowed values: {FDP_AXES}")
    t = float(exposure_h)
    for k, tk in enumerate(FDP_EXPOSURES_H):
        if abs(t - tk) <= 1e-3 * tk:
            return _FDP_A_VERTICAL[k] if axis == "vertical" else _FDP_B_HORIZONTAL[k]
    allowed = ", ".join(
        f"{lab} ({tk:.4g} h)" for lab, tk in zip(_FDP_EXPOSURE_LABELS, FDP_EXPOSURES_H, strict=True)
    )
    raise ValueError(
        f"exposure time {exposure_h!r} h is not in the ISO 2631 (1974) table; allowed "
        f"values: {allowed}"
    )


def fdp_boundary(f_hz: ArrayLike, exposure_h: float, axis: str = "vertical") -> FloatArray:
    """ISO 2631 (1974/1978) fatigue-decreased proficiency boundary, band RMS in m/s².

    The boundary applies to *unweighted* one-third-octave band RMS accelerations, for
    centre frequencies 1–80 Hz:

    * vertical (z): ``A(T)·√(4/f)`` for 1 ≤ f < 4 Hz, ``A(T)`` for 4–8 Hz,
      ``A(T)·f/8`` for 8–80 Hz;
    * longitudinal / lateral (x, y): ``B(T)`` for 1–2 Hz, ``B(T)·f/2`` for 2–80 Hz.

    Parameters
    ----------
    f_hz : array_like
        Frequencies in Hz, each within [1, 80] (otherwise ValueError).
    exposure_h : float
        Exposure time T in hours; one of 24, 16, 8, 4, 2.5, 1, 25/60, 16/60, 1/60 (matched
        with relative tolerance 1e-3; others raise ValueError listing the allowed values).
    axis : {"vertical", "longitudinal", "lateral"}

    Returns
    -------
    ndarray of the boundary (m/s²), same shape as ``f_hz``.
    """
    level = _fdp_level(exposure_h, axis)
    f = np.asarray(f_hz, dtype=float)
    if np.any(~np.isfinite(f)) or np.any(f < 1.0) or np.any(f > 80.0):
        raise ValueError("the ISO 2631 (1974) boundaries are defined for 1 ≤ f ≤ 80 Hz only")
    if axis == "vertical":
        return level * np.where(f < 4.0, np.sqrt(4.0 / f), np.where(f <= 8.0, 1.0, f / 8.0))
    return level * np.where(f <= 2.0, 1.0, f / 2.0)


def reduced_comfort_boundary(
    f_hz: ArrayLike, exposure_h: float, axis: str = "vertical"
) -> FloatArray:
    """ISO 2631 (1974) reduced-comfort boundary = FDP boundary / 3.15 (m/s², unweighted)."""
    return fdp_boundary(f_hz, exposure_h, axis) / 3.15


def exposure_limit(f_hz: ArrayLike, exposure_h: float, axis: str = "vertical") -> FloatArray:
    """ISO 2631 (1974) exposure limit = 2 × FDP boundary (m/s², unweighted)."""
    return 2.0 * fdp_boundary(f_hz, exposure_h, axis)


# ---------------------------------------------------------------------------------------
# Discrete weighting filters
# ---------------------------------------------------------------------------------------

_DESIGN_BAND_HZ = (0.1, 50.0)
_DESIGN_N_F = 400


def _bilinear_section(b: ArrayLike, a: ArrayLike, f_warp_hz: float, fs_hz: float) -> FloatArray:
    """Bilinear transform of one analog biquad, pre-warped at ``f_warp_hz``: sos row."""
    wp = 2.0 * np.pi * f_warp_hz
    c = wp / np.tan(wp / (2.0 * fs_hz))

    def sub(p: ArrayLike) -> FloatArray:
        p0, p1, p2 = (float(v) for v in p)
        return np.array(
            [p0 * c * c + p1 * c + p2, 2.0 * (p2 - p0 * c * c), p0 * c * c - p1 * c + p2]
        )

    bz, az = sub(b), sub(a)
    return np.concatenate([bz / az[0], az / az[0]])


def _section_log_error(
    sec: _Section, f_warp_hz: FloatArray, fs_hz: float, f: FloatArray
) -> FloatArray:
    """log(|H_d|/|H_a|) of a section bilinear-transformed with each pre-warp in f_warp_hz.

    Uses the identity H_d(e^{j2πf/fs}) = H_a(j·c·tan(πf/fs)), c = ω_p / tan(ω_p/(2fs)).
    Shape (n_warp, n_f).
    """
    wp = 2.0 * np.pi * np.atleast_1d(f_warp_hz)
    c = wp / np.tan(wp / (2.0 * fs_hz))
    ha = np.abs(_eval_sections((sec,), 2j * np.pi * f))
    hd = np.abs(_eval_sections((sec,), 1j * c[:, None] * np.tan(np.pi * f / fs_hz)[None, :]))
    return np.log(hd / ha)


def _check_fs(fs_hz: float) -> float:
    fs = float(fs_hz)
    if not np.isfinite(fs) or fs <= 2.0 * _DESIGN_BAND_HZ[1]:
        raise ValueError(
            f"fs_hz must exceed {2.0 * _DESIGN_BAND_HZ[1]:g} Hz (twice the 50 Hz top of the "
            f"weighting band); got {fs_hz!r}"
        )
    return fs


@functools.cache
def _discrete_design(name: str, fs_hz: float) -> tuple[FloatArray, tuple[float, ...]]:
    secs = _sections(name)
    f = np.geomspace(*_DESIGN_BAND_HZ, _DESIGN_N_F)
    f_max = 0.49 * fs_hz
    warp = [min(s.f_char_hz, f_max) for s in secs]
    # Hh and Hs: pre-warped at their own characteristic frequency (their warping error
    # in 0.1–50 Hz is < 0.01 %); Ht and Hl: pre-warp pair searched jointly (log grid,
    # three refinements) for the least maximum |log(|W_d|/|W_a|)| over 0.1–50 Hz.
    i_l = next(k for k, s in enumerate(secs) if s.label == "Hl")
    i_t = next(k for k, s in enumerate(secs) if s.label == "Ht")
    fixed = sum(
        _section_log_error(s, np.array([warp[k]]), fs_hz, f)[0]
        for k, s in enumerate(secs)
        if k not in (i_l, i_t)
    )
    log_lo, log_hi = np.log(1.0), np.log(f_max)
    centre_t = centre_l = 0.5 * (log_lo + log_hi)
    half = 0.5 * (log_hi - log_lo)
    for _ in range(3):
        grid_t = np.exp(np.clip(np.linspace(centre_t - half, centre_t + half, 61), log_lo, log_hi))
        grid_l = np.exp(np.clip(np.linspace(centre_l - half, centre_l + half, 61), log_lo, log_hi))
        e_t = _section_log_error(secs[i_t], grid_t, fs_hz, f)
        e_l = _section_log_error(secs[i_l], grid_l, fs_hz, f)
        worst = np.abs(fixed + e_t[:, None, :] + e_l[None, :, :]).max(axis=-1)
        j_t, j_l = np.unravel_index(np.argmin(worst), worst.shape)
        centre_t, centre_l = np.log(grid_t[j_t]), np.log(grid_l[j_l])
        half /= 6.0
    warp[i_t], warp[i_l] = float(np.exp(centre_t)), float(np.exp(centre_l))
    sos = np.array([_bilinear_section(s.b, s.a, w, fs_hz) for s, w in zip(secs, warp, strict=True)])
    sos.setflags(write=False)
    return sos, tuple(warp)


def discrete_weighting_sos(name: str, fs_hz: float = 1000.0) -> FloatArray:
    """Causal discrete weighting filter as second-order sections (``scipy.signal`` sos).

    Each analog section (Hh, Hl, Ht and, for Wk, Hs) is mapped by the bilinear transform
    with its own pre-warp frequency: Hh at f1 = 0.4 Hz, Hs at √(f5·f6); the pre-warp
    frequencies of Ht and Hl are chosen (deterministically, by a grid search, cached) to
    minimise the largest relative magnitude error over 0.1–50 Hz. Resulting worst-case
    error |(|W_d| − |W_a|)/|W_a|| over 0.1–50 Hz (see :func:`discrete_weighting_error`):

    ======  =========  =========
    fs Hz   Wk         Wd
    ======  =========  =========
    2000    0.015 %    0.023 %
    1000    0.062 %    0.093 %
    500     0.27 %     0.44 %
    420     0.64 %     0.93 %
    400     0.82 %     1.15 %
    300     2.6 %      3.4 %
    ======  =========  =========

    so the 1 % tolerance holds for fs ≥ 420 Hz (both weightings; checked on a 10 Hz grid
    up to 2 kHz and at higher rates up to 100 kHz). Above 50 Hz the discrete
    response deviates from the analog one (the bilinear transform puts the low-pass
    zeros at Nyquist). ``fs_hz`` must exceed 100 Hz.

    Returns a new (n_sections, 6) array, one row ``[b0, b1, b2, 1, a1, a2]`` per section.
    """
    return _discrete_design(_canonical_weighting(name), _check_fs(fs_hz))[0].copy()


def discrete_prewarp_hz(name: str, fs_hz: float = 1000.0) -> tuple[float, ...]:
    """Pre-warp frequencies (Hz) used per section (Hh, Hl, Ht[, Hs]) by the discrete design."""
    return _discrete_design(_canonical_weighting(name), _check_fs(fs_hz))[1]


def discrete_weighting_error(
    name: str, fs_hz: float = 1000.0, f_hz: ArrayLike | None = None
) -> float:
    """Largest relative magnitude error of the discrete filter vs the analog weighting.

    ``max |(|W_d(f)| − |W_a(f)|) / |W_a(f)||`` over ``f_hz`` (default 4000 log-spaced
    frequencies over 0.1–50 Hz), using ``scipy.signal.sosfreqz``.
    """
    sos = discrete_weighting_sos(name, fs_hz)
    f = np.geomspace(*_DESIGN_BAND_HZ, 4000) if f_hz is None else np.asarray(f_hz, dtype=float)
    _, hd = signal.sosfreqz(sos, worN=f, fs=float(fs_hz))
    ha = weighting_magnitude(name, f)
    return float(np.max(np.abs(np.abs(hd) / ha - 1.0)))


def sos_state_space(sos: FloatArray) -> tuple[FloatArray, FloatArray, FloatArray, FloatArray]:
    """State space (A, B, C, D) of a cascade of direct-form-II-transposed sections, with
    the state in the layout of ``scipy.signal.sosfilt``'s ``zi`` flattened (section by
    section, two entries each): z⁺ = A z + B w, y = C z + D w."""
    sos = np.asarray(sos, dtype=float)
    n_sec = sos.shape[0]
    n = 2 * n_sec
    A = np.zeros((n, n))
    B = np.zeros(n)
    # input of section q as a linear map of (z, w): w_q = cz z + dz w
    cz, dz = np.zeros(n), 1.0
    for q in range(n_sec):
        b0, b1, b2, _, a1, a2 = sos[q] / sos[q, 3]
        i0, i1 = 2 * q, 2 * q + 1
        # y_q = b0 w_q + z0
        cy = b0 * cz
        cy[i0] += 1.0
        dy = b0 * dz
        # z0' = b1 w_q − a1 y_q + z1 ; z1' = b2 w_q − a2 y_q
        A[i0] = b1 * cz - a1 * cy
        A[i0, i1] += 1.0
        B[i0] = b1 * dz - a1 * dy
        A[i1] = b2 * cz - a2 * cy
        B[i1] = b2 * dz - a2 * dy
        cz, dz = cy, dy
    return A, B, cz, float(dz)


class WeightingFilter:
    """Stateful, batched causal weighting filter (ISO 2631-1 Wk or Wd) at ``fs_hz``.

    The filter is :func:`discrete_weighting_sos` run as cascaded direct-form-II-transposed
    second-order sections on ``n_batch`` independent channels. :meth:`step` filters one
    sample per channel (vectorised over the batch); :meth:`filter` filters a block with
    ``scipy.signal.sosfilt`` from the same state (same arithmetic, so the two agree to
    rounding). Input and output are in the same unit (e.g. m/s²).

    The state is an array of shape ``(n_sections, n_batch, 2)`` (the layout of
    ``sosfilt``'s ``zi`` along the last axis); :attr:`state` gets a copy and can be set
    for checkpointing.
    """

    def __init__(self, name: str, fs_hz: float = 1000.0, n_batch: int = 1) -> None:
        self.name = _canonical_weighting(name)
        self.fs_hz = _check_fs(fs_hz)
        if int(n_batch) != n_batch or n_batch < 1:
            raise ValueError(f"n_batch must be a positive integer; got {n_batch!r}")
        self.n_batch = int(n_batch)
        self.sos = discrete_weighting_sos(self.name, self.fs_hz)
        self._coef = [tuple(float(v) for v in row) for row in self.sos]
        self._z = np.zeros((self.sos.shape[0], self.n_batch, 2))

    @property
    def n_sections(self) -> int:
        """Number of second-order sections."""
        return int(self.sos.shape[0])

    @property
    def state(self) -> FloatArray:
        """Copy of the filter state, shape ``(n_sections, n_batch, 2)``."""
        return self._z.copy()

    @state.setter
    def state(self, value: ArrayLike) -> None:
        z = np.array(value, dtype=float)
        if z.shape != self._z.shape:
            raise ValueError(f"state must have shape {self._z.shape}; got {z.shape}")
        if not np.all(np.isfinite(z)):
            raise ValueError("state must be finite")
        self._z = z

    def reset(self, mask: ArrayLike | None = None) -> None:
        """Zero the state of all channels, or of the channels where ``mask`` (n_batch,) is True."""
        if mask is None:
            self._z[...] = 0.0
            return
        m = np.asarray(mask, dtype=bool)
        if m.shape != (self.n_batch,):
            raise ValueError(f"mask must have shape ({self.n_batch},); got {m.shape}")
        self._z[:, m, :] = 0.0

    def step(self, x: ArrayLike) -> FloatArray:
        """Filter one sample per channel: ``x`` (n_batch,) → weighted output (n_batch,)."""
        y = np.asarray(x, dtype=float)
        if y.shape != (self.n_batch,):
            raise ValueError(f"x must have shape ({self.n_batch},); got {y.shape}")
        z = self._z
        for k, (b0, b1, b2, _, a1, a2) in enumerate(self._coef):
            zk = z[k]
            out = b0 * y + zk[:, 0]
            zk[:, 0] = b1 * y - a1 * out + zk[:, 1]
            zk[:, 1] = b2 * y - a2 * out
            y = out
        return y

    def filter(self, x: ArrayLike) -> FloatArray:
        """Filter a block: ``x`` (n_batch, n_t) → (n_batch, n_t); the state carries over."""
        xa = np.asarray(x, dtype=float)
        if xa.ndim != 2 or xa.shape[0] != self.n_batch:
            raise ValueError(f"x must have shape ({self.n_batch}, n_t); got {xa.shape}")
        y, zf = signal.sosfilt(self.sos, xa, axis=-1, zi=self._z)
        self._z = np.ascontiguousarray(zf)
        return y


class RunningRMS:
    """Batched running RMS: accumulates the sum of squares and sample count per channel.

    ``value = √(Σx² / n)`` per channel; a channel with no samples yet has value 0.
    """

    def __init__(self, n_batch: int = 1) -> None:
        if int(n_batch) != n_batch or n_batch < 1:
            raise ValueError(f"n_batch must be a positive integer; got {n_batch!r}")
        self.n_batch = int(n_batch)
        self.sum_sq = np.zeros(self.n_batch)
        self.count = np.zeros(self.n_batch, dtype=np.int64)

    def update(self, x: ArrayLike, mask: ArrayLike | None = None) -> None:
        """Add samples: ``x`` of shape (n_batch,) (one each) or (n_batch, n_t) (n_t each).

        With ``mask`` (n_batch,) only the channels where it is True are updated.
        """
        xa = np.asarray(x, dtype=float)
        if xa.ndim not in (1, 2) or xa.shape[0] != self.n_batch:
            raise ValueError(
                f"x must have shape ({self.n_batch},) or ({self.n_batch}, n_t); got {xa.shape}"
            )
        sq = xa * xa if xa.ndim == 1 else np.sum(xa * xa, axis=-1)
        n = 1 if xa.ndim == 1 else xa.shape[1]
        if mask is None:
            self.sum_sq += sq
            self.count += n
        else:
            m = np.asarray(mask, dtype=bool)
            if m.shape != (self.n_batch,):
                raise ValueError(f"mask must have shape ({self.n_batch},); got {m.shape}")
            self.sum_sq[m] += sq[m]
            self.count[m] += n

    @property
    def mean_square(self) -> FloatArray:
        """Mean square per channel, shape (n_batch,) (0 where no samples)."""
        return self.sum_sq / np.maximum(self.count, 1)

    @property
    def value(self) -> FloatArray:
        """RMS per channel, shape (n_batch,) (0 where no samples)."""
        return np.sqrt(self.mean_square)

    def reset(self, mask: ArrayLike | None = None) -> None:
        """Clear all channels, or those where ``mask`` (n_batch,) is True."""
        if mask is None:
            self.sum_sq[...] = 0.0
            self.count[...] = 0
            return
        m = np.asarray(mask, dtype=bool)
        if m.shape != (self.n_batch,):
            raise ValueError(f"mask must have shape ({self.n_batch},); got {m.shape}")
        self.sum_sq[m] = 0.0
        self.count[m] = 0

    @property
    def state(self) -> tuple[FloatArray, NDArray[np.int64]]:
        """Copy of ``(sum_sq, count)`` for checkpointing; settable."""
        return self.sum_sq.copy(), self.count.copy()

    @state.setter
    def state(self, value: tuple[ArrayLike, ArrayLike]) -> None:
        s = np.array(value[0], dtype=float)
        c = np.array(value[1], dtype=np.int64)
        if s.shape != (self.n_batch,) or c.shape != (self.n_batch,):
            raise ValueError(f"state arrays must have shape ({self.n_batch},)")
        self.sum_sq, self.count = s, c
