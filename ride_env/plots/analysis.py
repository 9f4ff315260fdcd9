"""Plots of ``ride-env analyze``: transfer functions, band spectra, road PSD, modes."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

from ride_env import iso2631
from ride_env.config import VehicleConfig
from ride_env.frequency import default_grid_hz, frequency_response
from ride_env.model import build_model
from ride_env.plots import new_figure, save_figure
from ride_env.road import road_psd

__all__ = ["plot_analysis", "plot_band_spectra"]

_TF_OUTPUTS = (("driver_vertical_acc", "driver vertical"),
               ("driver_longitudinal_acc", "driver longitudinal"),
               ("trailer_vertical_acc", "trailer CG vertical"))


_MARKERS = ("o", "s", "^", "D", "v", "x")
_DASHES = ("-", "--", "-.", ":")


def plot_band_spectra(ax_z: Any, ax_x: Any, fc: np.ndarray, curves: dict[str, tuple[Any, Any]],
                      weighted: bool = False) -> None:
    """Driver one-third-octave band RMS against the ISO 2631 (1974) 2.5 h and 8 h
    reduced-comfort boundaries (defined for unweighted bands, 1–80 Hz)."""
    sel = (fc >= 1.0) & (fc <= 80.0)
    for ax, axis, key in ((ax_z, "vertical", 0), (ax_x, "longitudinal", 1)):
        for i, (label, pair) in enumerate(curves.items()):
            vals = np.asarray(pair[key])
            if weighted:
                vals = vals * iso2631.table3_factor("Wk" if key == 0 else "Wd", fc)
            # coinciding curves stay visible: each its own marker and dash, later ones
            # thinner and on top
            ax.loglog(fc, vals, marker=_MARKERS[i % len(_MARKERS)], ms=4 - 0.4 * (i % 4),
                      ls=_DASHES[i % len(_DASHES)], lw=1.6 - 0.25 * (i % 4), label=label,
                      zorder=2 + i, fillstyle="none" if i % 2 else "full")
        for hours, style in ((2.5, "--"), (8.0, ":")):
            ax.loglog(fc[sel], iso2631.reduced_comfort_boundary(fc[sel], hours, axis), "k" + style,
                      label=f"ISO 2631 (1974) reduced comfort, {hours:g} h")
        ax.set_xlabel("one-third-octave band centre (Hz)")
        ax.set_ylabel(("weighted " if weighted else "") + "band RMS acceleration (m/s²)")
        ax.set_title(f"driver {axis}")
        ax.grid(True, which="both", alpha=0.3)
        ax.legend(fontsize=7)


def plot_analysis(cfg: VehicleConfig, report: dict[str, Any], out_dir: str | Path) -> list[Path]:
    """Write the analysis figures into ``out_dir``; returns the paths."""
    out = Path(out_dir)
    written: list[Path] = []
    model = build_model(cfg)
    f = default_grid_hz(0.1, 50.0, 2000)
    resp = frequency_response(model, [o for o, _ in _TF_OUTPUTS], f)

    fig, ax = new_figure(figsize=(7, 4.5))
    for (name, label) in _TF_OUTPUTS:
        ax.loglog(f, np.abs(resp[name][0]), label=label)
    ax.set_xlabel("frequency (Hz)")
    ax.set_ylabel("|H| acceleration per road displacement under axle 1 ((m/s²)/m)")
    ax.set_title(f"{cfg.name}: transfer functions at {cfg.operating.speed_m_s.value:.1f} m/s "
                 "(axle delays included)")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend()
    written.append(save_figure(fig, out / "transfer_functions.png"))

    fc = np.asarray(report["bands"]["fc_hz"])
    b = report["bands"]
    fig, (a1, a2) = new_figure(1, 2, figsize=(11, 4.5))
    plot_band_spectra(a1, a2, fc, {cfg.name: (b["driver_vertical_rms_m_s2"],
                                              b["driver_longitudinal_rms_m_s2"])})
    fig.suptitle(f"driver one-third-octave spectra (unweighted, {report['method']})")
    written.append(save_figure(fig, out / "driver_band_spectra.png"))

    fig, ax = new_figure(figsize=(6.5, 4.5))
    psd = road_psd(cfg.operating.road)
    ax.loglog(f, psd.temporal(f, cfg.operating.speed_m_s.value))
    ax.set_xlabel("frequency (Hz)")
    ax.set_ylabel("road displacement PSD (m²/Hz)")
    ax.set_title(f"{cfg.operating.road} at {cfg.operating.speed_m_s.value:.1f} m/s")
    ax.grid(True, which="both", alpha=0.3)
    written.append(save_figure(fig, out / "road_psd.png"))

    modes = report["modes"]
    fig, ax = new_figure(figsize=(7, 0.3 * len(modes) + 1))
    ax.axis("off")
    rows = [[str(i + 1), f"{m['f_hz']:.3f}", f"{m['zeta']:.3f}", ", ".join(m["dominant"])]
            for i, m in enumerate(modes)]
    tab = ax.table(cellText=rows, colLabels=["mode", "f (Hz)", "ζ", "dominant coordinates"],
                   loc="center", cellLoc="left")
    tab.auto_set_font_size(False)
    tab.set_fontsize(8)
    ax.set_title(f"{cfg.name}: modes (undamped natural frequency)")
    written.append(save_figure(fig, out / "modes.png"))
    return written
