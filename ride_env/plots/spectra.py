"""Overlay plots of the spectral regression suite (Welch PSD vs expected, with its band)."""

from __future__ import annotations

import math
from pathlib import Path
from typing import TYPE_CHECKING

from ride_env.plots import new_figure, save_figure

if TYPE_CHECKING:  # pragma: no cover
    from ride_env.spectral_check import CaseResult, SpectralCheckResult

__all__ = ["plot_case", "plot_spectral_check"]


def plot_case(case: CaseResult, path: str | Path) -> Path:
    """One PNG with a panel per output: Welch PSD, expected PSD and confidence band."""
    n = len(case.psd)
    cols = 3
    rows = math.ceil(n / cols)
    fig, axes = new_figure(rows, cols, figsize=(4.2 * cols, 3.0 * rows), squeeze=False,
                           constrained_layout=True)
    for ax, p in zip(axes.ravel(), case.psd, strict=False):
        lo, hi = p.band
        ax.fill_between(p.f_hz, p.expected * lo, p.expected * hi, color="0.85",
                        label=f"{100 * case.confidence:g} % band")
        ax.loglog(p.f_hz, p.expected, "k-", lw=1.0, label="analytic |H|²S (Welch-smoothed)")
        ax.loglog(p.f_hz, p.welch, "C0-", lw=0.8, label="time domain (Welch)")
        out = p.outside_hz
        if out.size:
            sel = [list(p.f_hz).index(f) for f in out]
            ax.loglog(out, p.welch[sel], "rx", ms=4, label="outside")
        ax.set_title(f"{p.output}: {p.n_outside}/{p.n_bins} out"
                     + ("" if p.passed else " FAIL"), fontsize=9,
                     color="k" if p.passed else "r")
        ax.set_xlabel("f (Hz)", fontsize=8)
        ax.set_ylabel(f"PSD ({p.unit})²/Hz", fontsize=8)
        ax.tick_params(labelsize=7)
    for ax in axes.ravel()[n:]:
        ax.set_visible(False)
    axes.ravel()[0].legend(fontsize=6, loc="best")
    fig.suptitle(f"{case.name}: {case.road} at {case.speed_m_s:.2f} m/s, {case.duration_s:g} s, "
                 f"seed {case.seed} ({'PASS' if case.passed else 'FAIL'})", fontsize=10)
    return save_figure(fig, path)


def plot_spectral_check(result: SpectralCheckResult, out_dir: str | Path) -> list[Path]:
    """Write ``spectra_<case>.png`` for every case into ``out_dir``; returns the paths."""
    from ride_env._io import path_inside, safe_filename

    out = Path(out_dir)
    return [plot_case(c, path_inside(out, f"spectra_{safe_filename(c.name)}.png"))
            for c in result.cases]
