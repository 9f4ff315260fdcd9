"""Bending modes of a uniform Euler-Bernoulli frame (MODEL.md, "Flexible frames").

The thesis uses the first elastic mode of each frame; ``frames.n_modes`` > 1 adds the
higher ones (the same shape formulas at the higher roots βₖl of the same frequency
equation).

The mode shapes use the C = 1 normalisation of MODEL.md (the amplitude is the one
written there, not unit tip deflection). Every integral over the physical span is
computed once per configuration with Gauss-Legendre quadrature.

Outside the beam span (a cab mount ahead of axle 1, say) a frame point moves with
the tangent of the mode shape at the nearer end: the overhang is taken as rigid.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cache
from typing import Literal

import numpy as np
from scipy.optimize import brentq

__all__ = ["BeamMode", "beam_mode", "beta_l"]

Support = Literal["free_pinned", "pinned_free", "free_free"]

_GL_X, _GL_W = np.polynomial.legendre.leggauss(96)


@cache
def beta_l(support: Support, mode: int = 1) -> float:
    """The ``mode``-th non-zero root βl of the frequency equation of a support case.

    ``free_pinned`` and ``pinned_free``: tan βl = tanh βl (3.9266, 7.0686, 10.2102, …,
    near (k + 1/4)π); ``free_free``: cos βl cosh βl = 1 (4.7300, 7.8532, 10.9956, …,
    near (k + 1/2)π).
    """
    if isinstance(mode, bool) or not isinstance(mode, int) or mode < 1:
        raise ValueError(f"mode must be a whole number >= 1, got {mode!r}")
    if support in ("free_pinned", "pinned_free"):
        if mode == 1:  # the thesis's mode, bracketed as in round 1 (bit-identical)
            return float(brentq(lambda z: np.tan(z) - np.tanh(z), 3.8, 4.0))
        z0 = (mode + 0.25) * np.pi  # sin z cosh z - cos z sinh z = 0 avoids tan's poles
        return float(brentq(lambda z: np.sin(z) * np.cosh(z) - np.cos(z) * np.sinh(z),
                            z0 - 0.3, z0 + 0.3))
    if support == "free_free":
        if mode == 1:
            return float(brentq(lambda z: np.cos(z) * np.cosh(z) - 1.0, 4.6, 4.8))
        z0 = (mode + 0.5) * np.pi
        return float(brentq(lambda z: np.cos(z) * np.cosh(z) - 1.0, z0 - 0.3, z0 + 0.3))
    raise ValueError(f"support {support!r} is not allowed; allowed: free_pinned, pinned_free, "
                     "free_free")


def _shape(support: Support, bl: float, xi: np.ndarray, deriv: int = 0) -> np.ndarray:
    """Mode shape X(βx) (or its ``deriv``-th derivative in βx) at βx = bl·xi."""
    z = bl * xi
    s, c, sh, ch = np.sin, np.cos, np.sinh, np.cosh
    # derivatives of (sin, cos, sinh, cosh) with respect to z
    ds = (s, c, lambda u: -s(u), lambda u: -c(u))[deriv % 4]
    dc = (c, lambda u: -s(u), lambda u: -c(u), s)[deriv % 4]
    dsh = (sh, ch)[deriv % 2]
    dch = (ch, sh)[deriv % 2]
    if support == "free_pinned":
        sig = (np.cos(bl) + np.cosh(bl)) / (np.sin(bl) + np.sinh(bl))
        return dc(z) + dch(z) - sig * (ds(z) + dsh(z))
    if support == "pinned_free":
        return ds(z) + (np.sin(bl) / np.sinh(bl)) * dsh(z)
    if support == "free_free":
        gam = (np.cos(bl) - np.cosh(bl)) / (np.sin(bl) + np.sinh(bl))
        return ds(z) + dsh(z) + gam * (dc(z) + dch(z))
    raise ValueError(f"support {support!r} is not allowed")  # pragma: no cover


@dataclass(frozen=True)
class BeamMode:
    """One bending mode of a frame and its integrals over the physical span.

    Attributes:
        support: boundary conditions of the mode shape.
        l_m: length that defines the shape (βl fixed); for the tractor on a
            conventional fifth wheel this is axle 1 to the fifth wheel (the pin).
        span_m: physical beam span integrated over (axle 1 to axle 3, or the fifth
            wheel to axle 5).
        beta_l: βl of the mode.
        mode: 1 for the first elastic mode, 2, 3, … for the higher ones.
    """

    support: Support
    l_m: float
    span_m: float
    beta_l: float
    mode: int = 1

    def shape(self, x_m: np.ndarray | float) -> np.ndarray:
        """Mode shape at beam coordinates ``x_m`` (rigid tangent extension outside the span)."""
        x = np.asarray(x_m, dtype=float)
        xc = np.clip(x, 0.0, self.span_m)
        val = _shape(self.support, self.beta_l, xc / self.l_m)
        slope = _shape(self.support, self.beta_l, xc / self.l_m, deriv=1) * self.beta_l / self.l_m
        return val + slope * (x - xc)

    def curvature(self, x_m: np.ndarray | float) -> np.ndarray:
        """Second derivative d²X/dx² (1/m²) inside the span."""
        x = np.asarray(x_m, dtype=float)
        return _shape(self.support, self.beta_l, x / self.l_m, deriv=2) * (self.beta_l
                                                                           / self.l_m) ** 2

    def integral(self, fn_of_x: object) -> float:
        """∫₀^span fn(x) dx by 96-point Gauss-Legendre quadrature."""
        x = 0.5 * self.span_m * (_GL_X + 1.0)
        return float(0.5 * self.span_m * np.sum(_GL_W * fn_of_x(x)))  # type: ignore[operator]

    def integrals(self, a_m: float) -> dict[str, float]:
        """Span integrals per unit mass per length (multiply by ρA, kg/m).

        ``a_m`` is the distance from the body CG to the beam origin (the CG lies at
        x = a). Returns ∫1, ∫(a − x), ∫X, ∫(a − x)X, ∫X², ∫X''².
        """
        return {
            "one": self.span_m,
            "arm": self.integral(lambda x: a_m - x),
            "X": self.integral(self.shape),
            "armX": self.integral(lambda x: (a_m - x) * self.shape(x)),
            "X2": self.integral(lambda x: self.shape(x) ** 2),
            "Xpp2": self.integral(lambda x: self.curvature(x) ** 2),
        }


    def cross(self, other: BeamMode) -> float:
        """∫₀^span X X_other dx (same span), per unit mass per length."""
        return self.integral(lambda x: self.shape(x) * other.shape(x))


def beam_mode(support: Support, l_m: float, span_m: float, mode: int = 1) -> BeamMode:
    """Bending mode ``mode`` of a frame; ``l_m`` sets the shape, ``span_m`` the integrals."""
    if not (l_m > 0 and span_m > 0):
        raise ValueError(f"beam lengths must be positive, got l_m={l_m!r}, span_m={span_m!r}")
    return BeamMode(support=support, l_m=float(l_m), span_m=float(span_m),
                    beta_l=beta_l(support, mode), mode=int(mode))
