"""Comfort versus stroke exceedance: each controller family's Pareto front.

A single table at the 0.5 % stroke rule can flip on a hair: tuning pushes every controller
to the rule's edge, so a controller at 0.52 % drops out while another at 0.50 % stays in.
This module sweeps one **aggressiveness** knob per family around its tuned parameters
(:data:`KNOBS`: the stroke weight of an LQR, the gain of a skyhook-type law, the "off"
coefficient of an on-off law), evaluates each point on the same episodes, and reports

* the points (target metric relative to passive, paired by episode, and the exceedance:
  the largest damper's mean fraction of samples beyond its usable stroke);
* the family's **front**: the non-dominated points (lower ratio and lower exceedance);
* the comparison **at equal exceedance**: the best ratio each front reaches at a given
  exceedance level, linearly interpolated between front points (None below the front's
  least exceedance).

Knob values multiply the tuned per-damper parameters (coefficients clipped to each
damper's range); for the LQRs they multiply the stroke weight. Nothing here feeds back
into tuning: the fronts are a report.
"""

from __future__ import annotations

import itertools
from collections.abc import Callable, Mapping, Sequence
from typing import Any

import numpy as np

from ride_env.envs.core import RideBatch
from ride_env.envs.tasks import RideTask, make_task
from ride_env.metrics import metric
from ride_env_agents.evaluation import rollout
from ride_env_agents.tuning import (
    PREVIEW_FAMILIES,
    default_params,
    load_tuned,
    make_spec,
    physics_twin,
)

__all__ = ["FACTORS", "KNOBS", "front", "interpolate_front", "pareto_task", "plot_fronts"]

#: Family -> (parameter swept, what it means).
KNOBS: dict[str, tuple[str, str]] = {
    "skyhook_on_off": ("c_off_N_s_per_m", "off coefficient × factor"),
    "skyhook_continuous": ("c_sky_N_s_per_m", "sky-hook coefficient × factor"),
    "groundhook": ("c_ground_N_s_per_m", "ground-hook coefficient × factor"),
    "hybrid": ("c_h_N_s_per_m", "hybrid coefficient × factor"),
    "add": ("c_off_N_s_per_m", "off coefficient × factor"),
    "mixed_sh_add": ("c_off_N_s_per_m", "off coefficient × factor"),
    "clipped_lqr": ("q_stroke", "stroke weight × factor"),
    "clipped_iso_lqr": ("q_stroke", "stroke weight × factor"),
    "adaptive_iso_lqr": ("q_stroke", "stroke weight × factor"),
    "preview_iso_lqr": ("q_stroke", "stroke weight × factor"),
}

#: Default factors of the sweep (1 = the tuned controller).
FACTORS = (0.25, 0.5, 0.7, 1.0, 1.4, 2.0, 4.0)


def _scaled(family: str, task: RideTask, params: Mapping[str, Any], factor: float
            ) -> dict[str, Any]:
    name = KNOBS[family][0]
    p = {k: (list(v) if isinstance(v, list) else v) for k, v in params.items()}
    v = p.get(name)
    if name == "q_stroke":
        base = np.asarray(v if v is not None else 0.1, dtype=float)
        base = np.where(base > 0, base, 0.01)  # a zero weight has no scale: start at 0.01
        p[name] = (base * factor).tolist() if base.ndim else float(base * factor)
        return p
    vals = np.asarray(v, dtype=float).reshape(-1) * factor
    lo = np.array([d.c_min_N_s_per_m for d in task.dampers])
    hi = np.array([d.c_max_N_s_per_m for d in task.dampers])
    p[name] = np.clip(vals, lo, hi).tolist()
    return p


def front(points: Sequence[Mapping[str, float]]) -> list[dict[str, float]]:
    """Non-dominated points (lower ``ratio`` and lower ``exceedance`` are better), sorted
    by exceedance."""
    pts = sorted((dict(p) for p in points), key=lambda p: (p["exceedance"], p["ratio"]))
    out: list[dict[str, float]] = []
    best = np.inf
    for p in pts:
        if p["ratio"] < best - 1e-12:
            out.append(p)
            best = p["ratio"]
    return out


def interpolate_front(fr: Sequence[Mapping[str, float]], exceedance: float) -> float | None:
    """Best ratio the front reaches at this exceedance: linear between front points, the
    last point's ratio beyond them, None below the front's least exceedance."""
    if not fr or exceedance < fr[0]["exceedance"]:
        return None
    for a, b in itertools.pairwise(fr):
        if a["exceedance"] <= exceedance <= b["exceedance"]:
            span = b["exceedance"] - a["exceedance"]
            w = 0.0 if span <= 0 else (exceedance - a["exceedance"]) / span
            return float(a["ratio"] + w * (b["ratio"] - a["ratio"]))
    return float(fr[-1]["ratio"])


def pareto_task(task: RideTask | str, scenarios: Sequence[tuple[int, Mapping[str, Any]]], *,
                families: Sequence[str] | None = None, factors: Sequence[float] = FACTORS,
                tuned: Mapping[str, Any] | None = None,
                levels: Sequence[float] = (0.001, 0.002, 0.003, 0.004, 0.005),
                progress: Callable[[str], None] | None = None) -> dict[str, Any]:
    """Sweep every family's knob on ``scenarios``; a JSON-ready dict (module docstring)."""
    task = make_task(task) if isinstance(task, str) else task
    tuned = load_tuned() if tuned is None else tuned
    # a preview task's laws without preview are its twin's (ride_env_agents.tuning.controller_specs)
    entry = dict(tuned.get(physics_twin(task.name), {}).get("controllers", {}))
    entry.update(tuned.get(task.name, {}).get("controllers", {}))
    if families is None:  # every family the task's sensors allow
        families = [f for f in KNOBS if task.preview_s or f not in PREVIEW_FAMILIES]
    families = list(families)
    bad = [f for f in families if f not in KNOBS]
    if bad:
        raise ValueError(f"no aggressiveness knob for {bad[0]!r}; allowed: {', '.join(KNOBS)}")
    if not factors or any(not (np.isfinite(f) and f > 0) for f in factors):
        raise ValueError(f"factors must be positive numbers, got {list(factors)!r}")
    scen = [(int(s), dict(o)) for s, o in scenarios]
    tgt = task.target_metric
    passive = rollout(task, make_spec("passive"), scen).metrics[tgt]
    out: dict[str, Any] = {"task": task.name, "target_metric": tgt, "levels": list(levels),
                           "seeds": [s for s, _ in scen], "families": {}}
    for fam in families:
        params = entry.get(fam, {}).get("params")
        if not params:  # untuned: the search's starting point
            params = default_params(fam, task, RideBatch(make_task(task, exact_road=False),
                                                         1).c_passive[0])
        pts = []
        for f in factors:
            p = _scaled(fam, task, params, float(f))
            try:
                r = rollout(task, make_spec(fam, p), scen)
            except ValueError as exc:  # e.g. an LQR design without a stabilising solution
                if progress:
                    progress(f"{fam} ×{f}: {exc}")
                continue
            exc_frac = max(float(np.mean(r.metrics[f"{e}_exceedance"])) for e in r.elements)
            pts.append({"factor": float(f), "ratio": float(np.mean(r.metrics[tgt] / passive)),
                        "mean": float(np.mean(r.metrics[tgt])), "exceedance": exc_frac})
            if progress:
                progress(f"{fam} ×{f}: ratio {pts[-1]['ratio']:.3f}, exceedance "
                         f"{100 * exc_frac:.2f} %")
        fr = front(pts)
        out["families"][fam] = {
            "knob": KNOBS[fam][0], "meaning": KNOBS[fam][1], "params": params,
            "points": pts, "front": fr,
            "at_exceedance": {f"{lv:g}": interpolate_front(fr, lv) for lv in levels}}
    return out


def plot_fronts(res: Mapping[str, Any], path: Any) -> Any:
    """Every family's points and front: ratio to passive against exceedance (%)."""
    from ride_env.plots import new_figure, save_figure

    fig, ax = new_figure(1, 1, figsize=(8, 5.5))
    floor = 0.005  # % : points that never leave the stroke are drawn at this floor
    shown = []
    for fam, d in res["families"].items():
        if not d["points"]:
            continue
        x = [max(100 * p["exceedance"], floor) for p in d["points"]]
        y = [p["ratio"] for p in d["points"]]
        if min(y) > 1.1:  # e.g. groundhook on the seat: worse than passive everywhere
            continue
        shown += y
        line = ax.plot([max(100 * p["exceedance"], floor) for p in d["front"]],
                       [p["ratio"] for p in d["front"]], "-", lw=1.5, label=fam)[0]
        ax.plot(x, y, "o", ms=3.5, color=line.get_color(), alpha=0.7)
    ax.axvline(0.5, color="k", ls="--", lw=1, label="stroke rule (0.5 %)")
    ax.axvline(0.4, color="k", ls=":", lw=1, label="tuning margin (0.4 %)")
    ax.set_xscale("log")
    ax.set_xlim(floor * 0.8, 10.0)
    if shown:
        ax.set_ylim(min(shown) - 0.03, min(max(shown), 1.1) + 0.03)
    ax.set_xlabel(f"time beyond the usable stroke, largest damper (%; {floor} % = never)")
    ax.set_ylabel(f"{metric(res['target_metric']).label} / passive (paired mean)")
    ax.set_title(f"{res['task']}: comfort against stroke exceedance, per controller family "
                 "(lines: fronts)", fontsize=10)
    ax.grid(True, alpha=0.3, which="both")
    ax.legend(fontsize=7, ncol=2)
    return save_figure(fig, path)
