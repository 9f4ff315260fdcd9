"""Learning curves of the RL leaderboard (matplotlib, Agg; imported only to plot).

:func:`plot_curves` draws, for one task × observation, the normalised score and the
largest stroke exceedance against env steps and against wall clock, one colour per
algorithm: the mean over seeds and the min–max band (seeds interpolated linearly on a
common grid over the range all of them cover; a single seed is drawn as measured). The
env-steps axis turns logarithmic when the algorithms' step counts differ by more than
:data:`LOG_STEPS_RATIO` (an equal wall clock gives PPO ≈ 10× SAC's steps).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from ride_env._io import atomic_write_bytes

#: Points of the common grid of a mean curve.
GRID_POINTS = 60
#: The env-steps axis is logarithmic when the algorithms' last steps differ more than this.
LOG_STEPS_RATIO = 5.0


def seed_band(curves: Sequence[Mapping[str, Any]], x_key: str, y_key: str
              ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray] | None:
    """(x, mean, min, max) over the seeds' curves of ``y_key`` against ``x_key``; None if a
    seed has no value of ``y_key``. One seed: its own points."""
    pts = []
    for c in curves:
        x = np.asarray(c[x_key], dtype=float)
        y = c[y_key]
        if any(v is None for v in y) or x.size == 0:
            return None
        pts.append((x, np.asarray(y, dtype=float)))
    if len(pts) == 1:
        x, y = pts[0]
        return x, y, y, y
    lo, hi = max(p[0][0] for p in pts), min(p[0][-1] for p in pts)
    if hi <= lo:  # no common range: the seeds' last values
        x = np.array([hi])
        ys = np.array([[p[1][-1]] for p in pts])
    else:
        x = np.linspace(lo, hi, GRID_POINTS)
        ys = np.array([np.interp(x, px, py) for px, py in pts])
    return x, ys.mean(axis=0), ys.min(axis=0), ys.max(axis=0)


def plot_curves(curves: Mapping[str, Sequence[Mapping[str, Any]]], path: str | Path, *,
                title: str, target_metric: str) -> Path:
    """Write a 2×2 PNG of the learning curves to ``path``. ``curves``: algo -> one curve
    per seed (``steps``, ``wall_clock_s``, ``score``, ``target``, ``exceedance`` lists, as
    in ``evaluations.json``). The score panels show the target metric (m/s²) when a seed
    has no score (no cached validation ceiling)."""
    import io

    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    have_score = all(all(v is not None for v in c["score"]) for cs in curves.values()
                     for c in cs)
    y_top = "score" if have_score else "target"
    top_label = ("normalised score (0 passive, 100 ceiling)" if have_score
                 else f"{target_metric} (m/s²)")
    fig, axes = plt.subplots(2, 2, figsize=(11, 7.5), sharex="col")
    for i, (algo, cs) in enumerate(curves.items()):
        colour = f"C{i}"
        for col, x_key in enumerate(("steps", "wall_clock_s")):
            for row, y_key in enumerate((y_top, "exceedance")):
                band = seed_band(cs, x_key, y_key)
                if band is None:
                    continue
                x, mean, lo, hi = band
                scale = 100.0 if y_key == "exceedance" else 1.0
                ax = axes[row, col]
                ax.plot(x, mean * scale, color=colour, marker="." if x.size < 15 else None,
                        label=f"{algo} ({len(cs)} seed{'s' if len(cs) > 1 else ''})")
                if len(cs) > 1:
                    ax.fill_between(x, lo * scale, hi * scale, color=colour, alpha=0.2,
                                    linewidth=0)
    ends = [max(c["steps"][-1] for c in cs) for cs in curves.values()]
    if min(ends) > 0 and max(ends) / min(ends) > LOG_STEPS_RATIO:  # e.g. PPO against SAC
        from matplotlib.ticker import NullFormatter

        axes[1, 0].set_xscale("log")
        axes[1, 0].xaxis.set_minor_formatter(NullFormatter())
    for col in range(2):
        axes[1, col].axhline(0.5, color="k", linestyle="--", linewidth=0.8,
                             label="stroke rule (0.5 %)")
        axes[1, col].set_xlabel(("env steps", "wall clock (s)")[col])
        axes[0, col].set_ylabel(top_label)
        axes[1, col].set_ylabel("largest time beyond the stroke (%)")
    axes[0, 0].legend(fontsize=8)
    axes[1, 0].legend(fontsize=8)
    fig.suptitle(title + "\nmean over seeds, band: min–max", fontsize=10)
    fig.tight_layout()
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=110)
    plt.close(fig)
    return atomic_write_bytes(path, buf.getvalue())
