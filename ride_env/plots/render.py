"""``render_mode="rgb_array"``: a side view of the truck with exaggerated motion.

The bodies are drawn at their stations from the configuration; vertical motions (m) are
exaggerated ``EXAGGERATION`` times, pitch likewise. Beside it, the live signals: the
episode's running ISO 2631-1 a_wz (left axis, m/s²) and each damper's coefficient (right
axis, kN s/m).

:class:`SideViewRenderer` builds the figure once (an Agg canvas, no pyplot) with fixed
axes (the signals over the whole episode, a_wz up to 2.5 m/s², the coefficients up to the
largest damper's maximum), keeps the drawn background and, at each frame, draws only the
moving artists onto it (blitting): a frame costs a few lines, not a figure.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from ride_env.model import IDX

__all__ = ["EXAGGERATION", "SideViewRenderer", "render_side_view"]

EXAGGERATION = 20.0
_CAB = np.array([[-1.2, 0.0], [1.2, 0.0], [1.2, 2.2], [-1.2, 2.2], [-1.2, 0.0]])


class SideViewRenderer:
    """Frames (H, W, 3) uint8 of one environment of a :class:`~ride_env.envs.core.RideBatch`.

    Args:
        core: the batch; its task's dampers label the right axis.
        member: which environment.
    """

    def __init__(self, core: Any, member: int = 0) -> None:
        from matplotlib.backends.backend_agg import FigureCanvasAgg
        from matplotlib.figure import Figure
        from matplotlib.patches import Circle

        self.core, self.member = core, int(member)
        self.fig = Figure(figsize=(10, 3.2))
        self.canvas = FigureCanvasAgg(self.fig)
        ax, ax2 = self.fig.subplots(1, 2, gridspec_kw={"width_ratios": [3, 1]})
        self.ax, self.ax2 = ax, ax2
        (self.frame_t,) = ax.plot([], [], "k-", lw=3, label="tractor frame")
        (self.frame_l,) = ax.plot([], [], color="tab:blue", lw=3, label="trailer")
        self.body_l = None
        (self.cab,) = ax.plot([], [], color="tab:red", lw=2, label="cab")
        (self.seat,) = ax.plot([], [], "o", color="tab:orange", label="seat")
        self.wheels = [Circle((0.0, 0.5), 0.5, fill=False, lw=2) for _ in range(5)]
        for w in self.wheels:
            ax.add_patch(w)
        ax.axhline(0.0, color="0.5", lw=1)
        cfg = core.configs[core.scenario_of(self.member).get("trailer_load", "loaded")]
        x_end = cfg.geometry.b_fw_m.value + float(np.max(core.model.params["xl_axle5"])) + 2.0
        ax.set_xlim(-0.5, x_end)
        ax.set_ylim(-0.5, 5.0)
        ax.set_aspect("equal")
        ax.set_xlabel("station from the tractor front (m)")
        ax.set_ylabel(f"height (m), motion ×{EXAGGERATION:g}")
        ax.legend(fontsize=6, loc="upper right")
        (self.awz,) = ax2.plot([], [], label="running a_wz")
        ax2.set_xlabel("time (s)")
        ax2.set_ylabel("running a_wz (m/s²)", fontsize=7)
        ax2.set_xlim(0.0, core.task.episode_s)
        ax2.set_ylim(0.0, 2.5)  # ISO 2631-1 Annex C: above 2 m/s², extremely uncomfortable
        self.ax3 = ax2.twinx()
        self.c_lines = [self.ax3.plot([], [], "--", lw=1, label=f"{d.element} c")[0]
                        for d in core.task.dampers]
        self.ax3.set_ylabel("damper coefficient (kN s/m)", fontsize=7)
        self.ax3.set_ylim(0.0, max((d.c_max_N_s_per_m for d in core.task.dampers),
                                   default=1000.0) / 1000.0 * 1.05)
        self.ax3.legend(fontsize=6, loc="lower right")
        ax2.legend(fontsize=6, loc="upper left")
        self.clock = ax.text(0.5, 1.02, "", transform=ax.transAxes, ha="center", fontsize=8)
        self.fig.tight_layout()
        self._moving = [self.frame_t, self.frame_l, self.cab, self.seat, *self.wheels,
                        self.clock, self.awz, *self.c_lines]
        for a in self._moving:
            a.set_animated(True)
        self._background: Any = None

    def frame(self, history: list[dict[str, Any]]) -> np.ndarray:
        """The current frame, with ``history`` (dicts ``t`` (s), ``a_wz`` (m/s²), ``c``
        (N s/m per damper)) as the live signals."""
        core, member, k = self.core, self.member, EXAGGERATION
        cfg = core.configs[core.scenario_of(member).get("trailer_load", "loaded")]
        p = core.model.params
        ci = int(core.config_index[member])
        q = core.positions()[member]
        g = cfg.geometry
        b1, fw = g.b_a1_m.value, g.b_fw_m.value
        # tractor frame: a line through its points, heave + pitch (down positive → up)
        xt = np.linspace(0.0, p["xt_axle3"][ci], 20)
        zt = q[IDX["zt"]] - (p["beam_t_a"][ci] - xt) * q[IDX["tht"]]
        self.frame_t.set_data(b1 + xt, 1.0 - k * zt)
        xl = np.linspace(0.0, p["xl_axle5"][ci], 30)
        zl = q[IDX["ztlr"]] - (p["beam_l_a"][ci] - xl) * q[IDX["thtlr"]]
        self.frame_l.set_data(fw + xl, 1.4 - k * zl)
        if self.body_l is not None:
            self.body_l.remove()
        self.body_l = self.ax.fill_between(fw + xl, 1.4 - k * zl, 4.0 - k * zl,
                                           color="tab:blue", alpha=0.15, animated=True)
        th = -k * q[IDX["thc"]]
        rot = np.array([[np.cos(th), -np.sin(th)], [np.sin(th), np.cos(th)]])
        cc = _CAB @ rot.T
        self.cab.set_data(g.b_cab_cg_m.value + cc[:, 0], 1.5 - k * q[IDX["zc"]] + cc[:, 1])
        self.seat.set_data([g.b_seat_m.value], [2.0 - k * q[IDX["zs"]]])
        for n, (w, x) in enumerate(zip(self.wheels, (b1, g.b_a2_m.value, g.b_a3_m.value,
                                                     fw + g.b_a4_m.value,
                                                     fw + g.b_a5_m.value), strict=True),
                                   start=1):
            w.center = (x, 0.5 - k * q[IDX[f"z{n}"]])
        self.clock.set_text(f"t = {history[-1]['t']:.2f} s" if history else "reset")
        t = np.array([h["t"] for h in history])
        self.awz.set_data(t, [h["a_wz"] for h in history])
        c = (np.array([h["c"] for h in history]) / 1000.0 if history
             else np.zeros((0, len(self.c_lines))))
        for j, line in enumerate(self.c_lines):
            line.set_data(t, c[:, j])
        if self._background is None:  # the static parts, drawn once
            self.canvas.draw()
            self._background = self.canvas.copy_from_bbox(self.fig.bbox)
        self.canvas.restore_region(self._background)
        for a in (*self._moving, self.body_l):
            a.axes.draw_artist(a)
        return np.asarray(self.canvas.buffer_rgba())[..., :3].copy()


def render_side_view(core: Any, member: int, history: list[dict[str, Any]]) -> np.ndarray:
    """One frame of one environment (a new :class:`SideViewRenderer`; environments keep
    theirs)."""
    return SideViewRenderer(core, member).frame(history)
