"""Benchmark plots (matplotlib, Agg): bars per metric, driver band spectra, bump traces.

Each takes one task's result of :func:`ride_env_agents.benchmark.run_task`; the numbers plotted are
in ``benchmark.json`` beside the PNGs.
"""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path
from typing import Any

import numpy as np

from ride_env.metrics import A_V, A_WX, A_WZ, STROKE_PEAK_RATIO, TRAILER_A_WZ, VDV_Z
from ride_env.plots import new_figure, save_figure
from ride_env.plots.analysis import plot_band_spectra

__all__ = ["plot_bars", "plot_bump", "plot_spectra"]

_BAR_METRICS = (A_WZ, A_WX, A_V, TRAILER_A_WZ, VDV_Z, STROKE_PEAK_RATIO)


def _highlight(res: Mapping[str, Any]) -> list[Mapping[str, Any]]:
    """Passive, best classical, learned and the reference rows (for line plots)."""
    keep = {"passive", res.get("best_classical"), "thesis nominal passive"}
    return [r for r in res["rows"] if r["label"] in keep or r["kind"] == "learned"]


def plot_bars(res: Mapping[str, Any], path: str | Path) -> Path:
    """One panel per metric: mean ± 95 % interval of every controller."""
    rows = res["rows"]
    labels = [r["label"] for r in rows]
    fig, axes = new_figure(2, 4, figsize=(16, 7.5))
    axes = axes.ravel()
    metrics = [*_BAR_METRICS, None]  # None: the power panel
    y = np.arange(len(rows))
    colours = ["tab:red" if r["kind"] == "learned" else "tab:orange" if r["kind"] == "rl"
               else "tab:purple" if r["kind"] == "oracle"
               else "tab:green" if r["label"] ==
               res.get("best_classical") else "tab:gray" if r["kind"] in ("passive",
                                                                         "reference")
               else "tab:blue" for r in rows]
    for ax, mt in zip(axes, metrics, strict=False):
        if mt is None:
            vals = [r["power_W"] for r in rows]
            err = None
            title, unit = "dissipated power (all dampers)", "W"
        else:
            vals = [r["summary"][mt.key]["mean"] for r in rows]
            err = [r["summary"][mt.key]["ci"] for r in rows]
            title, unit = mt.label, mt.unit
        ax.barh(y, vals, xerr=err, color=colours, capsize=3)
        ax.set_yticks(y, labels if ax in (axes[0], axes[4]) else [""] * len(rows), fontsize=8)
        ax.invert_yaxis()
        ax.set_title(f"{title} ({unit})", fontsize=9)
        ax.grid(True, axis="x", alpha=0.3)
    axes[-1].axis("off")
    fig.suptitle(f"{res['task']}: {res['episodes']} held-out episodes, mean ± 95 % CI "
                 "(red: learned, orange: RL leaderboard, green: best classical, purple: "
                 "clairvoyant ceiling)")
    return save_figure(fig, path)


def plot_spectra(res: Mapping[str, Any], path: str | Path) -> Path:
    """Driver one-third-octave band RMS (unweighted) against the ISO 2631 (1974)
    reduced-comfort boundaries, for passive, best classical, learned and reference."""
    rows = _highlight(res)
    fc = np.asarray(rows[0]["spectra"]["fc_hz"])
    curves = {r["label"]: (r["spectra"]["driver_vertical_acc"],
                           r["spectra"]["driver_longitudinal_acc"]) for r in rows}
    fig, (az, ax) = new_figure(1, 2, figsize=(12, 4.5))
    plot_band_spectra(az, ax, fc, curves)
    fig.suptitle(f"{res['task']}: driver one-third-octave spectra (mean PSD over the "
                 "held-out episodes)")
    return save_figure(fig, path)


def plot_bump(res: Mapping[str, Any], path: str | Path,
              bump: Mapping[str, float] | None = None) -> Path:
    """Driver vertical acceleration and the first damper's stroke over a bump.

    ``bump``: the bump's ``height_m``, ``length_m`` and ``speed_m_s`` for the title and
    ``delay_s`` (when axle 1 reaches it) for the marked span
    (:data:`ride_env_agents.benchmark.BUMP`;
    passed in, so that the plots do not import the benchmark)."""
    rows = _highlight(res)
    fig, (a1, a2) = new_figure(2, 1, figsize=(10, 6), sharex=True)
    for r in rows:
        b = r["bump"]
        a1.plot(b["time_s"], b["driver_vertical_acc"], label=r["label"], lw=1)
        if b["stroke_element"] == res["elements"][0]:  # the reference vehicle may differ
            key = f"{b['stroke_element']}_stroke"
            a2.plot(b["time_s"], 1000 * np.asarray(b[key]), label=r["label"], lw=1)
    a1.set_ylabel("driver vertical acc. (m/s²)")
    el = res["elements"][0]
    a2.set_ylabel(f"{el} stroke (mm)")
    a2.set_xlabel("time from episode start (s)")
    for a in (a1, a2):
        a.grid(True, alpha=0.3)
        if bump is not None and "delay_s" in bump:  # the front axle on the bump
            t0 = float(bump["delay_s"])
            a.axvspan(t0, t0 + float(bump["length_m"]) / float(bump["speed_m_s"]),
                      color="tab:orange", alpha=0.25, lw=0, label="bump under axle 1")
        a.legend(fontsize=7)
    what = ("a bump" if bump is None else
            f"{1000 * bump['height_m']:.0f} mm × {bump['length_m']:g} m bump at "
            f"{bump['speed_m_s']:g} m/s")
    fig.suptitle(f"{res['task']}: {what} on a smooth highway (loaded)")
    return save_figure(fig, path)
