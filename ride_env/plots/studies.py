"""Plots of the parameter studies: heat maps, surfaces, 1-D curves, band spectra.

Every figure is written as a PNG (atomically) next to a JSON file of the numbers it
shows (same stem; 7 significant digits). Axes carry the key's label and unit (N/m and
N s/m shown in kN/m and kN s/m), the base ("nominal") point is marked, and the
constraint regions are hatched: axle loads beyond the legal limits, ride height change
beyond its limit, fifth-wheel stroke RMS beyond its limit, a rollover threshold below its
minimum, a wheel lifted at rest (a negative static axle load).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from ride_env import iso2631
from ride_env.metrics import A_V, A_WX, A_WZ, TRAILER_A_WZ
from ride_env.plots import new_figure, save_figure
from ride_env.studies.core import THESIS_WEIGHTINGS, KeyInfo
from ride_env.studies.sweep import Axis, SweepResult

__all__ = ["axis_display", "length_display", "plot_band_spectra", "plot_sweep"]

_SHADES: tuple[tuple[str, str, str], ...] = (
    ("load", "////", "axle-group load over the legal limit"),
    ("ride_height_change", "\\\\\\\\", "ride height change over its limit"),
    ("stroke_rms", "xx", "fifth-wheel stroke RMS over its limit"),
    ("rollover", "..", "rollover threshold below its minimum"),
    ("axle_lift", "++", "a wheel lifted at rest (negative static axle load)"),
)
_SHADE_RGBA = (0.35, 0.35, 0.35, 0.30)


def _save(fig: Any, path: Path, dpi: int, compact: bool) -> Path:
    """Save a PNG atomically; ``compact`` quantises it to a 256-colour palette (≈ 3× smaller,
    for figures kept in the repository)."""
    if not compact:
        return save_figure(fig, path, dpi=dpi)
    import io

    from PIL import Image

    from ride_env._io import atomic_write_bytes
    from ride_env.plots import _pyplot

    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=dpi, bbox_inches="tight")
    _pyplot().close(fig)
    buf.seek(0)
    img = Image.open(buf).convert("RGB").quantize(colors=256, method=Image.Quantize.FASTOCTREE)
    out = io.BytesIO()
    img.save(out, format="PNG", optimize=True)
    return atomic_write_bytes(path, out.getvalue())


def axis_display(info: KeyInfo) -> tuple[float, str]:
    """Display factor and axis label of a key: N/m → kN/m, N s/m → kN s/m."""
    unit, factor = info.unit, 1.0
    if unit in ("N/m", "N s/m") and abs(float(info.base_value or 0.0)) >= 1e4:
        unit, factor = "k" + unit, 1e-3
    label = f"{info.label} ({unit})" if unit not in ("", "1") else info.label
    return factor, label


def length_display(values_m: Any) -> tuple[float, str]:
    """Display factor and unit for lengths in metres: mm, µm or nm by magnitude."""
    finite = np.abs(np.asarray(values_m, dtype=float))
    finite = finite[np.isfinite(finite)]
    peak = float(np.max(finite)) if finite.size else 0.0
    if peak >= 1e-3 or peak == 0.0:
        return 1e3, "mm"
    if peak >= 1e-6:
        return 1e6, "µm"
    return 1e9, "nm"


def _no_stroke(ax: Any) -> None:
    """The stroke panel of a study whose fifth wheel is rigid everywhere."""
    ax.set_title("fifth-wheel stroke")
    ax.text(0.5, 0.5, "rigid fifth wheel: no stroke\n(its penalty spring's deflection is a\n"
            "constraint artefact, left out)", ha="center", va="center",
            transform=ax.transAxes, fontsize=9)
    ax.set_xticks([])
    ax.set_yticks([])


def _coords(axis: Axis) -> tuple[np.ndarray, str, float]:
    if not axis.numeric:
        return axis.positions(), axis.info.label, 1.0
    f, label = axis_display(axis.info)
    return axis.positions() * f, label, f


def _set_categorical(ax: Any, axis: Axis, which: str) -> None:
    if axis.numeric:
        return
    ticks = np.arange(axis.n)
    labels = [str(v) for v in axis.values]
    if which == "x":
        ax.set_xticks(ticks, labels)
    else:
        ax.set_yticks(ticks, labels)


def _base_xy(res: SweepResult) -> tuple[float | None, float | None]:
    def pos(axis: Axis | None) -> float | None:
        if axis is None:
            return None
        b = axis.info.base_value
        if not axis.numeric:
            return float(list(axis.values).index(b)) if b in list(axis.values) else None
        f, _ = axis_display(axis.info)
        return float(b) * f

    return pos(res.x), pos(res.y)


def _in_range(v: float | None, c: np.ndarray) -> bool:
    if v is None:
        return False
    span = c.max() - c.min()
    return bool(c.min() - 0.02 * span <= v <= c.max() + 0.02 * span)


def _best_xy(res: SweepResult, best: dict[str, Any] | None) -> tuple[float, float] | None:
    if best is None:
        return None
    iy, ix = best["index"]
    xc = _coords(res.x)[0]
    yc = _coords(res.y)[0] if res.y is not None else np.zeros(1)
    return float(xc[ix]), float(yc[iy])


def _cell_coords(c: np.ndarray) -> np.ndarray:
    """Two points per cell at its edges (just inside the right one), so that contours of a
    cell-wise mask follow the cell edges of a ``shading="nearest"`` map."""
    if c.size < 2:
        return np.repeat(c, 2)
    mid = (c[1:] + c[:-1]) / 2
    edges = np.concatenate([[c[0] - (c[1] - c[0]) / 2], mid, [c[-1] + (c[-1] - c[-2]) / 2]])
    left, right = edges[:-1], edges[1:]
    return np.stack([left, right - 1e-6 * (right - left)], axis=1).ravel()


def _shade(ax: Any, X: np.ndarray, Y: np.ndarray, res: SweepResult) -> list[Any]:
    from matplotlib.patches import Patch

    handles = []
    Xc, Yc = np.meshgrid(_cell_coords(X[0]), _cell_coords(Y[:, 0]))
    for kind, hatch, text in _SHADES:
        mask = res.violation_mask(kind)
        if not mask.any():
            continue
        m2 = np.repeat(np.repeat(mask.astype(float), 2, axis=0), 2, axis=1)
        ax.contourf(Xc, Yc, m2, levels=[0.5, 1.5], colors=[_SHADE_RGBA], hatches=[hatch])
        if not mask.all():
            ax.contour(Xc, Yc, m2, levels=[0.5], colors="k", linewidths=0.8)
        lim = res.constraints.load_limits if kind == "load" else None
        handles.append(Patch(facecolor=_SHADE_RGBA, hatch=hatch, edgecolor="k",
                             label=text + (f" ({lim})" if lim else "")))
    return handles


def _heatmap(ax: Any, fig: Any, res: SweepResult, Z: np.ndarray, zlabel: str, title: str,
             best: dict[str, Any] | None = None, best_free: dict[str, Any] | None = None,
             contour_levels: Sequence[float] | None = None) -> list[Any]:
    from matplotlib.lines import Line2D

    assert res.y is not None
    xc, xlabel, _ = _coords(res.x)
    yc, ylabel, _ = _coords(res.y)
    X, Y = np.meshgrid(xc, yc)
    pc = ax.pcolormesh(X, Y, Z, shading="nearest", cmap="viridis")
    cb = fig.colorbar(pc, ax=ax)
    cb.set_label(zlabel, fontsize=8)
    cb.ax.tick_params(labelsize=7)
    if (Z.shape[0] >= 2 and Z.shape[1] >= 2 and res.x.numeric and res.y.numeric
            and np.ptp(Z) > 1e-9 * np.max(np.abs(Z))):
        cs = ax.contour(X, Y, Z, levels=contour_levels if contour_levels is not None else 8,
                        colors="w", linewidths=0.6, alpha=0.8)
        ax.clabel(cs, fontsize=6, fmt="%.3g")
    handles = _shade(ax, X, Y, res)
    x0, y0 = _base_xy(res)
    if _in_range(x0, xc) and _in_range(y0, yc):
        ax.plot([x0], [y0], marker="o", ms=8, mfc="red", mec="w", ls="none")
        handles.append(Line2D([], [], marker="o", ms=8, mfc="red", mec="w", ls="none",
                              label=f"base ({res.base.get('config', 'nominal')})"))
    for b, marker, color, text in ((best_free, "D", "orange", "best J, unconstrained"),
                                   (best, "*", "white", "best J within constraints")):
        xy = _best_xy(res, b)
        if xy is not None:
            ax.plot([xy[0]], [xy[1]], marker=marker, ms=11 if marker == "*" else 7, mfc=color,
                    mec="k", ls="none")
            handles.append(Line2D([], [], marker=marker, ms=9, mfc=color, mec="k", ls="none",
                                  label=text))
    ax.set_xlabel(xlabel, fontsize=8)
    ax.set_ylabel(ylabel, fontsize=8)
    _set_categorical(ax, res.x, "x")
    _set_categorical(ax, res.y, "y")
    ax.tick_params(labelsize=7)
    ax.set_title(title, fontsize=9)
    return handles


def _legend(fig: Any, handles: list[Any]) -> None:
    uniq: dict[str, Any] = {}
    for h in handles:
        uniq.setdefault(h.get_label(), h)
    if uniq:
        fig.legend(list(uniq.values()), list(uniq), loc="lower center",
                   ncol=min(3, len(uniq)), fontsize=7, frameon=False)


def _axis_json(axis: Axis | None) -> Any:
    if axis is None:
        return None
    d = axis.to_dict()
    if axis.numeric:
        f, label = axis_display(axis.info)
        d["display_factor"], d["display_label"] = f, label
    return d


def _round(obj: Any, digits: int = 7) -> Any:
    """Floats to ``digits`` significant digits (the sidecars hold plotted numbers)."""
    if isinstance(obj, float):
        return float(f"{obj:.{digits}g}")
    if isinstance(obj, dict):
        return {k: _round(v, digits) for k, v in obj.items()}
    if isinstance(obj, list | tuple):
        return [_round(v, digits) for v in obj]
    return obj


def _write_json(path: Path, obj: Any) -> Path:
    """Compact JSON (one line, 7 significant digits), atomically."""
    import json

    from ride_env._io import atomic_write_text, to_jsonable

    return atomic_write_text(path, json.dumps(_round(to_jsonable(obj)), allow_nan=False,
                                              separators=(",", ":")) + "\n")


def _sidecar(path: Path, res: SweepResult, panels: Mapping[str, Any], **extra: Any) -> Path:
    return _write_json(path.with_suffix(".json"), {
        "figure": path.name, "method": res.method, "weights": list(res.weights),
        "x": _axis_json(res.x), "y": _axis_json(res.y), "links": [lk.spec() for lk in res.links],
        "constraints": res.constraints.to_dict(),
        "masks": {kind: res.violation_mask(kind).tolist() for kind, _, _ in _SHADES},
        "base": res.base, "reference": res.reference, "panels": panels, **extra})


def plot_sweep(res: SweepResult, out_dir: str | Path, title: str = "",
               weightings: Sequence[float] = THESIS_WEIGHTINGS, dpi: int = 110,
               prefix: str = "", compact: bool = False) -> list[Path]:
    """Write the figures of a sweep into ``out_dir``; returns the PNG and JSON paths.

    2-D sweeps: ``heatmaps.png`` (driver a_v, trailer a_wz, fifth-wheel stroke RMS,
    largest ride height change), ``J_weightings.png`` (J at each K1 of ``weightings``),
    ``surfaces.png`` (driver a_v, trailer a_wz and J as 3-D surfaces), ``rollover.png`` when
    the sweep computed the rollover threshold. 1-D sweeps:
    ``curves.png``. ``prefix`` is prepended to the file names; ``compact`` writes
    palette PNGs (smaller files, for the repository's docs).
    """
    from ride_env._io import safe_filename

    out = Path(out_dir)
    prefix = safe_filename(prefix, default="") if prefix else ""
    if res.y is None:
        return _plot_1d(res, out, title, weightings, dpi, prefix, compact)
    written: list[Path] = []
    head = f"{title}: " if title else ""
    sub = f"{res.method}; J = 1 at {res.reference['config']}"

    # --- heat maps of the metrics (no stroke where the fifth wheel is rigid: there the
    # "stroke" is the joint's penalty spring, a constraint artefact)
    stroke = np.where(res.fifth_wheel_rigid, np.nan, res.fifth_wheel_stroke_rms_m)
    sf, su = length_display(stroke)
    rf, ru = length_display(res.max_abs_ride_height_change_m)
    fig, axes = new_figure(2, 2, figsize=(11, 8.6))
    panels = (
        (res.driver_a_v, A_V.title, A_V.description, None),
        (res.trailer_a_wz, TRAILER_A_WZ.title, TRAILER_A_WZ.description, None),
        (stroke * sf, f"fifth-wheel stroke RMS ({su})",
         "fifth-wheel stroke RMS" + (" (blank: rigid fifth wheel)"
                                     if res.fifth_wheel_rigid.any() else ""), None),
        (res.max_abs_ride_height_change_m * rf, f"max |ride height change| ({ru})",
         "largest static ride height change vs base", None),
    )
    handles: list[Any] = []
    best = res.best()
    for ax, (Z, zl, t, lev) in zip(axes.flat, panels, strict=True):
        if np.isnan(Z).all():
            _no_stroke(ax)
            continue
        handles += _heatmap(ax, fig, res, np.ma.masked_invalid(Z), zl, t, contour_levels=lev)
    fig.suptitle(f"{head}ride metrics ({sub})", fontsize=10)
    fig.tight_layout(rect=(0, 0.05, 1, 0.97))
    _legend(fig, handles)
    path = out / f"{prefix}heatmaps.png"
    written.append(_save(fig, path, dpi, compact))
    written.append(_sidecar(path, res, {
        A_V.study_key: res.driver_a_v.tolist(), TRAILER_A_WZ.study_key: res.trailer_a_wz.tolist(),
        "fifth_wheel_stroke_rms_m": res.fifth_wheel_stroke_rms_m.tolist(),
        "fifth_wheel_rigid": res.fifth_wheel_rigid.tolist(),
        "max_abs_ride_height_change_m": res.max_abs_ride_height_change_m.tolist()}))

    # --- the rollover threshold, when the sweep computed it
    if res.has_rollover:
        fig, axes = new_figure(1, 1, figsize=(6.2, 4.9), squeeze=False)
        lim = res.constraints.min_rollover_g
        handles = _heatmap(axes[0, 0], fig, res, res.rollover_threshold_g,
                           "rollover threshold (g)",
                           "steady-cornering rollover threshold"
                           + (f" (minimum {lim:g} g)" if lim is not None else ""),
                           contour_levels=None if lim is None else [lim])
        fig.suptitle(f"{head}rollover threshold (ride_env.rollover)", fontsize=10)
        fig.tight_layout(rect=(0, 0.08, 1, 0.96))
        _legend(fig, handles)
        path = out / f"{prefix}rollover.png"
        written.append(_save(fig, path, dpi, compact))
        written.append(_sidecar(path, res, {
            "rollover_threshold_g": res.rollover_threshold_g.tolist()},
            min_rollover_g=lim))

    # --- J at the weightings
    ws = list(weightings)[:4]
    nrow = 1 if len(ws) <= 2 else 2
    ncol = 1 if len(ws) == 1 else 2
    fig, axes = new_figure(nrow, ncol, figsize=(5.6 * ncol, 4.3 * nrow + 0.4), squeeze=False)
    handles = []
    jdata: dict[str, Any] = {}
    for ax, k1 in zip(axes.flat, ws, strict=False):
        Z = res.j(k1)
        b, bf = res.best(k1), res.best(k1, constrained=False)
        handles += _heatmap(ax, fig, res, Z, "J", f"J, K1 = {k1:g}, K2 = {1 - k1:g}", b, bf)
        jdata[f"{k1:g}"] = {"J": Z.tolist(), "best_constrained": b, "best_unconstrained": bf}
    for ax in list(axes.flat)[len(ws):]:
        ax.set_visible(False)
    fig.suptitle(f"{head}J = K1·a_v/a_v,0 + K2·a_wz,trailer/a_wz,trailer,0 ({sub})", fontsize=10)
    fig.tight_layout(rect=(0, 0.05, 1, 0.97))
    _legend(fig, handles)
    path = out / f"{prefix}J_weightings.png"
    written.append(_save(fig, path, dpi, compact))
    written.append(_sidecar(path, res, jdata))

    # --- surfaces
    written += _surfaces(res, out / f"{prefix}surfaces.png", head, sub, dpi, best, compact)
    return written


def _surfaces(res: SweepResult, path: Path, head: str, sub: str, dpi: int,
              best: dict[str, Any] | None, compact: bool) -> list[Path]:
    import matplotlib as mpl

    assert res.y is not None
    from ride_env.plots import _pyplot

    plt = _pyplot()
    xc, xlabel, _ = _coords(res.x)
    yc, ylabel, _ = _coords(res.y)
    X, Y = np.meshgrid(xc, yc)
    fig = plt.figure(figsize=(16, 5.2))
    infeasible = ~res.feasible
    k1 = res.weights[0]
    surf = ((res.driver_a_v, A_V.title, res.base[A_V.study_key]),
            (res.trailer_a_wz, TRAILER_A_WZ.title, res.base[TRAILER_A_WZ.study_key]),
            (res.J, f"J (K1 = {k1:g})", res.base["J"]))
    x0, y0 = _base_xy(res)
    for i, (Z, zl, z0) in enumerate(surf, 1):
        ax = fig.add_subplot(1, 3, i, projection="3d")
        norm = mpl.colors.Normalize(vmin=float(Z.min()), vmax=float(Z.max()))
        colors = mpl.colormaps["viridis"](norm(Z))
        colors[infeasible] = (0.55, 0.55, 0.55, 0.9)
        ax.plot_surface(X, Y, Z, facecolors=colors, rstride=1, cstride=1, linewidth=0.2,
                        edgecolor=(0, 0, 0, 0.15), antialiased=True, shade=False)
        if _in_range(x0, xc) and _in_range(y0, yc):
            ax.computed_zorder = False
            zfloor = float(Z.min()) - 0.05 * float(np.ptp(Z) or 1.0)
            ax.plot([x0, x0], [y0, y0], [zfloor, z0], color="red", lw=1.5, zorder=10)
            ax.scatter([x0], [y0], [z0], color="red", edgecolor="w", s=60, depthshade=False,
                       zorder=11)
        ax.set_xlabel(xlabel, fontsize=7, labelpad=6)
        ax.set_ylabel(ylabel, fontsize=7, labelpad=6)
        ax.set_zlabel(zl, fontsize=7, labelpad=6)
        ax.tick_params(labelsize=6)
        ax.set_title(zl + (" (grey: infeasible)" if infeasible.any() else ""), fontsize=8)
    fig.suptitle(f"{head}surfaces ({sub}; red dot and stem: base)", fontsize=10)
    fig.tight_layout(rect=(0, 0, 1, 0.92))
    written = [_save(fig, path, dpi, compact)]
    written.append(_sidecar(path, res, {
        A_V.study_key: res.driver_a_v.tolist(), TRAILER_A_WZ.study_key: res.trailer_a_wz.tolist(),
        "J": res.J.tolist(), "infeasible": infeasible.tolist(), "best_constrained": best}))
    return written


def _spans(ax: Any, x: np.ndarray, mask: np.ndarray, hatch: str) -> None:
    if x.size < 2:
        return
    edges = np.concatenate([[x[0] - (x[1] - x[0]) / 2], (x[1:] + x[:-1]) / 2,
                            [x[-1] + (x[-1] - x[-2]) / 2]])
    i = 0
    while i < mask.size:
        if mask[i]:
            j = i
            while j + 1 < mask.size and mask[j + 1]:
                j += 1
            ax.axvspan(edges[i], edges[j + 1], facecolor=_SHADE_RGBA, hatch=hatch,
                       edgecolor="k", lw=0)
            i = j + 1
        else:
            i += 1


def _plot_1d(res: SweepResult, out: Path, title: str, weightings: Sequence[float], dpi: int,
             prefix: str, compact: bool) -> list[Path]:
    from matplotlib.lines import Line2D
    from matplotlib.patches import Patch

    xc, xlabel, _ = _coords(res.x)
    x0, _ = _base_xy(res)
    fig, axes = new_figure(2, 3, figsize=(15, 8.2))
    a = list(axes.flat)
    a[0].plot(xc, res.driver_a_v[0], "-o", ms=3, label="a_v (combined)")
    a[0].plot(xc, res.driver_a_wz[0], "-", label="a_wz (Wk)")
    a[0].plot(xc, res.driver_a_wx[0], "-", label="a_wx (Wd)")
    a[0].set_ylabel("driver weighted RMS (m/s²)")
    a[0].set_title("driver")
    a[1].plot(xc, res.trailer_a_wz[0], "-o", ms=3, label="trailer a_wz (Wk)")
    a[1].set_ylabel("trailer CG weighted RMS (m/s²)")
    a[1].set_title("trailer")
    for k1 in weightings:
        jj = res.j(k1)[0]
        a[2].plot(xc, jj, label=f"K1 = {k1:g}")
        b = res.best(k1)
        if b is not None:
            a[2].plot([xc[b["index"][1]]], [b["J"]], "k*", ms=9)
    a[2].set_ylabel("J")
    a[2].set_title("J (★: best within constraints)")
    stroke = np.where(res.fifth_wheel_rigid, np.nan, res.fifth_wheel_stroke_rms_m)[0]
    if np.isnan(stroke).all():
        _no_stroke(a[3])
    else:
        sf, su = length_display(stroke)
        a[3].plot(xc, stroke * sf, "-o", ms=3)
        a[3].set_ylabel(f"fifth-wheel stroke RMS ({su})")
        a[3].set_title("fifth-wheel stroke" + (" (gaps: rigid fifth wheel)"
                                               if np.isnan(stroke).any() else ""))
    for k in range(5):
        a[4].plot(xc, res.ride_height_change_m[0, :, k] * 1e3, label=f"axle {k + 1}")
    lim = res.constraints.max_ride_height_change_m
    if lim is not None:
        for s in (1, -1):
            a[4].axhline(s * lim * 1e3, color="k", ls="--", lw=0.8)
    a[4].set_ylabel("ride height change vs base (mm, + = lower)")
    a[4].set_title("static ride height change")
    for g, v in res.group_load_lb.items():
        if g != "gross":
            a[5].plot(xc, v[0] / 1000, label=g.replace("_", " "))
    a[5].plot(xc, res.group_load_lb["gross"][0] / 1000 / 2, "k:", label="gross / 2")
    if res.constraints.load_limits:
        from ride_env.static import LOAD_LIMITS_LB

        lims = LOAD_LIMITS_LB[res.constraints.load_limits]
        for g in ("steer", "drive_tandem"):
            a[5].axhline(lims[g] / 1000, color="grey", ls="--", lw=0.8)
    a[5].set_ylabel("static load (1000 lb)")
    a[5].set_title("axle-group loads" + (f" (dashed: {res.constraints.load_limits} limits)"
                                         if res.constraints.load_limits else ""))
    handles: list[Any] = []
    for kind, hatch, text in _SHADES:
        mask = res.violation_mask(kind)[0]
        if mask.any():
            for ax in a:
                _spans(ax, xc, mask, hatch)
            handles.append(Patch(facecolor=_SHADE_RGBA, hatch=hatch, edgecolor="k", label=text))
    for ax in a:
        if _in_range(x0, xc):
            ax.axvline(x0, color="red", lw=1.0)
        ax.set_xlabel(xlabel, fontsize=8)
        _set_categorical(ax, res.x, "x")
        ax.grid(True, alpha=0.3)
        ax.tick_params(labelsize=7)
        if ax.get_legend_handles_labels()[0]:
            ax.legend(fontsize=7)
    handles.append(Line2D([], [], color="red", label="base config"))
    fig.suptitle((f"{title}: " if title else "")
                 + f"1-D sweep ({res.method}; J = 1 at {res.reference['config']})", fontsize=10)
    fig.tight_layout(rect=(0, 0.04, 1, 0.97))
    _legend(fig, handles)
    path = out / f"{prefix}curves.png"
    written = [_save(fig, path, dpi, compact)]
    written.append(_sidecar(path, res, {
        **{m.study_key: getattr(res, m.sim_key)[0].tolist()
           for m in (A_V, A_WZ, A_WX, TRAILER_A_WZ)},
        "J_by_K1": {f"{k1:g}": res.j(k1)[0].tolist() for k1 in weightings},
        "fifth_wheel_stroke_rms_m": res.fifth_wheel_stroke_rms_m[0].tolist(),
        "fifth_wheel_rigid": res.fifth_wheel_rigid[0].tolist(),
        "ride_height_change_m": res.ride_height_change_m[0].tolist(),
        "group_load_lb": {g: v[0].tolist() for g, v in res.group_load_lb.items()}}))
    return written


def plot_band_spectra(spectra: Mapping[str, Mapping[str, Any]], path: str | Path,
                      weighted: bool = True, exposures_h: Sequence[float] = (2.5, 8.0),
                      title: str = "", dpi: int = 110, compact: bool = False) -> list[Path]:
    """Driver one-third-octave band RMS of several vehicles against the ISO 2631 (1974)
    reduced-comfort boundaries (``exposures_h`` hours).

    Args:
        spectra: name → ``{"fc_hz", "vertical_band_rms_m_s2", "longitudinal_band_rms_m_s2"}``
            (unweighted band RMS, as :func:`ride_env.studies.cases.driver_band_spectra`
            returns).
        weighted: plot the bands multiplied by the ISO 2631-1 Table 3 factors (Wk vertical,
            Wd longitudinal) as the thesis does; False plots the unweighted bands, which is
            what the 1974 boundaries are defined for.
    """
    path = Path(path)
    fig, axes = new_figure(1, 2, figsize=(12, 4.8))
    data: dict[str, Any] = {}
    styles = ["-o", "-s", "-^", "-v", "-D", "-P", "-X"]
    fc_all = None
    for i, (name, sp) in enumerate(spectra.items()):
        fc = np.asarray(sp["fc_hz"], dtype=float)
        fc_all = fc
        entry: dict[str, Any] = {}
        for ax, key, axis, wname in ((axes[0], "vertical_band_rms_m_s2", "vertical", "Wk"),
                                     (axes[1], "longitudinal_band_rms_m_s2", "longitudinal",
                                      "Wd")):
            vals = np.asarray(sp[key], dtype=float)
            if weighted:
                vals = vals * iso2631.table3_factor(wname, fc)
            ax.loglog(fc, vals, styles[i % len(styles)], ms=3, lw=1, label=name)
            entry[axis] = vals.tolist()
        data[name] = entry
    bounds: dict[str, Any] = {}
    if fc_all is not None:
        sel = (fc_all >= 1.0) & (fc_all <= 80.0)
        for ax, axis in ((axes[0], "vertical"), (axes[1], "longitudinal")):
            for hours, ls in zip(exposures_h, ("--", ":", "-."), strict=False):
                bnd = iso2631.reduced_comfort_boundary(fc_all[sel], hours, axis)
                ax.loglog(fc_all[sel], bnd, "k" + ls, lw=1.2,
                          label=f"ISO 2631 reduced comfort, {hours:g} h")
                bounds[f"{axis}_{hours:g}h"] = bnd.tolist()
        data["_boundaries"] = {"fc_hz": fc_all[sel].tolist(), **bounds}
    kind = ("weighted (× ISO 2631-1 Table 3 factor, as the thesis plots)" if weighted
            else "unweighted (what the 1974 boundaries are defined for)")
    for ax, axis in ((axes[0], "vertical"), (axes[1], "longitudinal")):
        ax.set_xlabel("one-third-octave band centre frequency (Hz)")
        ax.set_ylabel(f"{'weighted' if weighted else 'unweighted'} band RMS (m/s²)")
        ax.set_title(f"driver {axis}", fontsize=9)
        ax.grid(True, which="both", alpha=0.3)
        ax.legend(fontsize=7)
    fig.suptitle((f"{title}: " if title else "") + f"driver one-third-octave spectra, {kind}",
                 fontsize=9)
    fig.tight_layout()
    written = [_save(fig, path, dpi, compact)]
    written.append(_write_json(path.with_suffix(".json"), {
        "figure": path.name, "weighted": weighted, "exposures_h": list(exposures_h),
        "fc_hz": None if fc_all is None else fc_all.tolist(), "spectra": data}))
    return written
