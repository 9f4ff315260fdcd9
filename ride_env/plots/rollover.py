"""The five panels of the thesis's Figure 4.21 against lateral acceleration (g)."""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING

from ride_env.plots import new_figure, save_figure

if TYPE_CHECKING:  # pragma: no cover
    from ride_env.rollover import RollResult

__all__ = ["plot_rollover"]


def plot_rollover(result: RollResult, out_dir: str | Path) -> list[Path]:
    """Write ``rollover_<panel>.png`` (five files) and ``rollover.png`` (all panels)."""
    out = Path(out_dir)
    ay = result.ay_g
    axles = [f"axle {i + 1}" for i in range(5)]
    panels = [
        ("inside_wheel_load", "inside wheel load (N)",
         [(result.inside_load_N[:, i], axles[i]) for i in range(5)]),
        ("unit_roll", "roll angle (deg)",
         [(result.tractor_roll_deg, "tractor"), (result.trailer_roll_deg, "trailer")]),
        ("axle_roll", "axle roll angle (deg)",
         [(result.axle_roll_deg[:, i], axles[i]) for i in range(5)]),
        ("relative_roll", "trailer − tractor roll (deg)", [(result.relative_roll_deg, None)]),
        ("fifth_wheel_moment", "fifth-wheel moment (N m)",
         [(result.fifth_wheel_moment_N_m, None)]),
    ]
    written: list[Path] = []
    fig_all, axes_all = new_figure(5, 1, figsize=(6.0, 14.0), constrained_layout=True)
    for (key, ylabel, curves), ax_all in zip(panels, axes_all, strict=True):
        fig, ax = new_figure(figsize=(6.0, 3.6), constrained_layout=True)
        for a in (ax, ax_all):
            for y, label in curves:
                a.plot(ay, y, label=label)
            a.axvline(result.threshold_g, color="0.5", ls="--", lw=0.8)
            a.set_xlabel("lateral acceleration (g)")
            a.set_ylabel(ylabel)
            a.grid(True, lw=0.3)
            if any(label for _, label in curves):
                a.legend(fontsize=7)
        ax.set_title(f"{result.name}: threshold {result.threshold_g:.3f} g")
        written.append(save_figure(fig, out / f"rollover_{key}.png"))
    axes_all[0].set_title(f"{result.name}: threshold {result.threshold_g:.3f} g")
    written.append(save_figure(fig_all, out / "rollover.png"))
    return written
