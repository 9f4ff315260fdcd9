"""Calibrate the roll-model parameters of the nominal vehicle to the thesis's rollover result.

The thesis (sec. 4.8, ROLL10WB3.m) gives for the nominal vehicle: trailer axle 5 lifts off
first, axle 4 at about 0.42 g, and from there the roll angles grow rapidly (the
threshold). Only the ``rollover`` section is fitted (heights, tracks, spring spacing,
auxiliary roll stiffness, lash, fifth-wheel rocking); the ride model's masses, axle loads
and vertical tire and suspension stiffnesses are used as they are.

The fit is bounded least squares (scipy.optimize.least_squares), each parameter group
inside its documented plausible range (the ``range`` of its YAML line), with residuals

* (threshold − 0.42 g) / 0.005 g,
* (axle-4 lift-off − 0.42 g) / 0.03 g (weak: the thesis's "about"; an axle that has not
  lifted by the threshold counts as lifting later in proportion to its remaining inside
  load, so the residual is continuous),
* max(0, axle-5 lift-off − axle-4 lift-off + 0.002 g) / 0.002 g (axle 5 first),
* ``PRIOR_WEIGHT`` · (u − u_estimate) per group, u the position in its range (0..1),

so the data, and no optimiser whim, decide what moves: the result is close to the
smallest normalised change from the estimates that meets the target. Axles 2 and 3 and
axles 4 and 5 keep equal values (one group each). The Jacobian is one batched
continuation (:func:`ride_env.rollover.rollover_thresholds`) of 2n configurations.

Usage::

    python scripts/calibrate_rollover.py            # fit, report, write back
    python scripts/calibrate_rollover.py --dry-run  # fit and report only
    python scripts/calibrate_rollover.py --report   # the current file's result and the
                                                    # sensitivities, no fit

The start of the fit is each parameter's *estimate* (kept in its source text once
calibrated), so re-running reproduces the values. Only the ``rollover`` lines of the
YAML are rewritten; the rest of the file is left byte for byte.
"""

from __future__ import annotations

import argparse
import json
import re
import sys
from pathlib import Path
from typing import Any

import numpy as np
from scipy.optimize import least_squares

from ride_env import load_config
from ride_env._io import atomic_write_text
from ride_env.config import VehicleConfig, config_dir
from ride_env.rollover import roll_params_batch, rollover_thresholds

#: The thesis's nominal result (tests/data/thesis_reference.json, rollover_*).
TARGET_THRESHOLD_G = 0.42
TARGET_AXLE4_LIFTOFF_G = 0.42
SIGMA_THRESHOLD_G = 0.005
SIGMA_AXLE4_G = 0.03
PRIOR_WEIGHT = 0.05
STEP_DEG = 0.1

#: Parameter groups: one value per group, every key of a group set to it.
GROUPS: dict[str, tuple[str, ...]] = {
    "trailer_cg": ("rollover.trailer_loaded_cg_height_m",),
    "tractor_cg": ("rollover.tractor_cg_height_m",),
    "fw_height": ("rollover.fifth_wheel_height_m",),
    "fw_width": ("rollover.fifth_wheel_width_m",),
    "fw_k": ("rollover.fifth_wheel_roll_k_N_m_per_rad",),
    **{f"{what}_{grp}": tuple(f"rollover.axle{i}_{key}" for i in axles)
       for grp, axles in (("steer", (1,)), ("drive", (2, 3)), ("trailer", (4, 5)))
       for what, key in (("track", "track_m"), ("spacing", "spring_spacing_m"),
                         ("rc", "roll_centre_height_m"), ("aux", "aux_roll_N_m_per_rad"),
                         ("lash", "lash_deg"))},
}
_EST_RE = re.compile(r"from the estimate ([-+0-9.eE]+)")
_SRC_TAG = "calibrated by scripts/calibrate_rollover.py"


def estimate_of(cfg: VehicleConfig, key: str) -> float:
    """The pre-calibration estimate of a parameter (kept in its source once calibrated)."""
    p = cfg.params()[key]
    if p.provenance == "calibrated":
        m = _EST_RE.search(p.source)
        if m:
            return float(m.group(1))
    return float(p.value)


def group_range(cfg: VehicleConfig, name: str) -> tuple[float, float]:
    """The documented range of a group (the intersection of its keys' ranges)."""
    params = cfg.params()
    lo = max(params[k].range[0] for k in GROUPS[name])  # type: ignore[index]
    hi = min(params[k].range[1] for k in GROUPS[name])  # type: ignore[index]
    return float(lo), float(hi)


def values_of(u: np.ndarray, cfg: VehicleConfig) -> dict[str, float]:
    """Config values of the unit-range coordinates of every group."""
    out: dict[str, float] = {}
    for ui, name in zip(u, GROUPS, strict=True):
        lo, hi = group_range(cfg, name)
        for k in GROUPS[name]:
            out[k] = float(lo + np.clip(ui, 0.0, 1.0) * (hi - lo))
    return out


def evaluate(cfg: VehicleConfig, U: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Threshold (m,) and lift-off (m, 5) of configurations at unit coordinates U (m, n);
    an axle that has not lifted by the threshold gets ``threshold + its inside load at the
    peak over half its axle load × 0.1 g`` (continuous: 0.1 g late with full inside load)."""
    cfgs = [cfg.with_values(values_of(u, cfg)) for u in np.atleast_2d(U)]
    params = roll_params_batch(cfgs)
    res = rollover_thresholds(params, step_deg=STEP_DEG)
    half = np.stack([p.axle_load_N for p in params]) / 2.0
    late = res.threshold_g[:, None] + 0.1 * res.inside_load_at_peak_N / half
    return res.threshold_g, np.where(np.isnan(res.liftoff_g), late, res.liftoff_g)


def _resid(thr: np.ndarray, lo: np.ndarray, u: np.ndarray, u0: np.ndarray) -> np.ndarray:
    head = np.stack([(thr - TARGET_THRESHOLD_G) / SIGMA_THRESHOLD_G,
                     (lo[:, 3] - TARGET_AXLE4_LIFTOFF_G) / SIGMA_AXLE4_G,
                     # axle 5 before axle 4 (the thesis's order): a hinge on the margin
                     np.maximum(0.0, lo[:, 4] - lo[:, 3] + 0.002) / 0.002], axis=1)
    return np.concatenate([head, PRIOR_WEIGHT * (u - u0)], axis=1)


def fit(cfg: VehicleConfig) -> dict[str, Any]:
    """Fit every group from its estimate; returns values, estimates, result and the fit."""
    est = {k: estimate_of(cfg, k) for ks in GROUPS.values() for k in ks}
    u0 = []
    for name, keys in GROUPS.items():
        lo, hi = group_range(cfg, name)
        u0.append((est[keys[0]] - lo) / (hi - lo))
    u0a = np.clip(np.array(u0), 0.0, 1.0)
    start = cfg.with_values(values_of(u0a, cfg))

    def fun(u: np.ndarray) -> np.ndarray:
        thr, lo = evaluate(start, u[None, :])
        return _resid(thr, lo, u[None, :], u0a[None, :])[0]

    def jac(u: np.ndarray) -> np.ndarray:
        h = 0.02
        n = u.size
        up = np.clip(u + h * np.eye(n), 0.0, 1.0)
        dn = np.clip(u - h * np.eye(n), 0.0, 1.0)
        thr, lo = evaluate(start, np.vstack([up, dn]))
        U = np.vstack([up, dn])
        R = _resid(thr, lo, U, np.broadcast_to(u0a, U.shape))
        width = (up - dn).diagonal()
        return ((R[:n] - R[n:]) / width[:, None]).T

    sol = least_squares(fun, u0a, jac=jac, bounds=(0.0, 1.0), x_scale=1.0, max_nfev=60)
    u = prune(start, sol.x, u0a)
    values = values_of(u, start)
    moved = [k for i, (name, keys) in enumerate(GROUPS.items()) if u[i] != u0a[i]
             for k in keys]
    fitted = start.with_values(values)
    return {"values": {k: values[k] for k in moved}, "estimates": est, "u": u, "u0": u0a,
            "config": fitted, "cost": float(sol.cost), "nfev": int(sol.nfev),
            "message": str(sol.message), "kept_estimates": [
                name for i, name in enumerate(GROUPS) if u[i] == u0a[i]]}


def prune(cfg: VehicleConfig, u: np.ndarray, u0: np.ndarray) -> np.ndarray:
    """Put back at its estimate every group the fit moved by less than 2 % of its range or
    whose move does not matter at the fit (its own reset changes the threshold by less
    than 2e-4 g and the axle-4 lift-off by less than 1e-3 g), provided all those resets
    together keep the fit's result within 1e-3 g: a value the data do not inform stays
    an estimate instead of being called calibrated."""
    n = u.size
    trials = np.repeat(u[None, :], n, axis=0)
    trials[np.arange(n), np.arange(n)] = u0
    thr, lo = evaluate(cfg, np.vstack([u[None, :], trials]))
    lo4 = lo[:, 3]
    idle = (np.abs(u - u0) < 0.02) | ((np.abs(thr[1:] - thr[0]) < 2e-4)
                                      & (np.abs(lo4[1:] - lo4[0]) < 1e-3))
    cand = np.where(idle, u0, u)
    t2, l2 = evaluate(cfg, cand[None, :])
    l24 = l2[0, 3]
    if abs(t2[0] - thr[0]) < 1e-3 and abs(l24 - lo4[0]) < 1e-3:
        return cand
    return u


def report(cfg: VehicleConfig) -> dict[str, Any]:
    """Threshold and lift-off order of a configuration (batched path, fine step)."""
    res = rollover_thresholds(roll_params_batch([cfg]), step_deg=0.02)
    lo = res.liftoff_dict(0)
    order = sorted((v, k) for k, v in lo.items() if v is not None)
    return {"threshold_g": float(res.threshold_g[0]), "liftoff_g": lo,
            "rocking_g": None if np.isnan(res.rocking_g[0]) else float(res.rocking_g[0]),
            "liftoff_order": [k for _, k in order]}


def sensitivities(cfg: VehicleConfig) -> dict[str, dict[str, float]]:
    """Threshold change (g) when each group (and each lateral tire stiffness) moves up by a
    tenth of its range (clipped at the top), one batch."""
    params = cfg.params()
    groups = {**GROUPS, **{f"lateral_{g}": (f"rollover.{g}_tire_lateral_stiffness_N_per_m",)
                           for g in ("steer", "drive", "trailer")}}
    cfgs, rows = [cfg], []
    for name, keys in groups.items():
        lo, hi = params[keys[0]].range  # type: ignore[misc]
        v0 = params[keys[0]].value
        v = min(hi, v0 + 0.1 * (hi - lo))
        cfgs.append(cfg.with_values({k: v for k in keys}))
        rows.append((name, v0, v))
    thr = rollover_thresholds(roll_params_batch(cfgs)).threshold_g
    out = {name: {"from": v0, "to": v, "delta_threshold_g": float(t - thr[0])}
           for (name, v0, v), t in zip(rows, thr[1:], strict=True)}
    return dict(sorted(out.items(), key=lambda kv: -abs(kv[1]["delta_threshold_g"])))


def write_back(path: Path, cfg: VehicleConfig, values: dict[str, float],
               estimates: dict[str, float], kept: list[str] = ()) -> None:  # type: ignore[assignment]
    """Rewrite only the fitted ``rollover`` lines of the YAML (value, provenance, source);
    the groups in ``kept`` go back to their estimate, provenance ``estimated``."""
    params = cfg.params()
    text = path.read_text(encoding="utf-8")
    for name in kept:
        for key in GROUPS[name]:
            p = params[key]
            if p.provenance != "calibrated":
                continue
            short = key.split(".", 1)[1]
            lo, hi = p.range  # type: ignore[misc]
            line = (f"  {short}: {{value: {estimates[key]!r}, unit: {json.dumps(p.unit)}, "
                    f"provenance: estimated, range: [{float(lo)!r}, {float(hi)!r}], source: "
                    + json.dumps(p.source.split(" || ")[-1], ensure_ascii=False) + "}")
            pat = re.compile(rf"^  {re.escape(short)}: \{{.*\}}$", re.MULTILINE)
            text = pat.sub(lambda _m, line=line: line, text)
    for key, value in values.items():
        name = key.split(".", 1)[1]
        p = params[key]
        src = p.source.split(" || ")[-1]
        lo, hi = p.range  # type: ignore[misc]
        line = (f"  {name}: {{value: {round(float(value), 6)!r}, unit: {json.dumps(p.unit)}, "
                f"provenance: calibrated, range: [{float(lo)!r}, {float(hi)!r}], source: "
                + json.dumps(f"{_SRC_TAG} (thesis sec. 4.8: threshold about 0.42 g, axle 5 "
                             f"before axle 4) from the estimate {estimates[key]!r} || {src}",
                             ensure_ascii=False) + "}")
        pat = re.compile(rf"^  {re.escape(name)}: \{{.*\}}$", re.MULTILINE)
        if len(pat.findall(text)) != 1:
            raise SystemExit(f"{path}: expected exactly one line for rollover.{name}")
        text = pat.sub(lambda _m, line=line: line, text)
    atomic_write_text(path, text)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--dry-run", action="store_true", help="fit and report, do not write")
    ap.add_argument("--report", action="store_true", help="report the current file only")
    ap.add_argument("--config", default=str(config_dir() / "vehicle" / "nominal.yaml"))
    args = ap.parse_args(argv)
    path = Path(args.config)
    cfg = load_config(path)
    if args.report:
        print(json.dumps({**report(cfg), "sensitivity_tenth_of_range": sensitivities(cfg)},
                         indent=2))
        return 0
    print(f"fitting {len(GROUPS)} roll-parameter groups ...", file=sys.stderr)
    res = fit(cfg)
    for name, keys in GROUPS.items():
        k = keys[0]
        lo, hi = group_range(cfg, name)
        new = (f"{res['values'][k]:>12.6g}" if k in res["values"]
               else f"{'(estimate)':>12s}")
        print(f"  {name:14s} {res['estimates'][k]:>12.6g} -> {new}   range [{lo:g}, {hi:g}]",
              file=sys.stderr)
    print(f"  {res['nfev']} evaluations, cost {res['cost']:.4g}: {res['message']}",
          file=sys.stderr)
    rep = report(res["config"])
    print(json.dumps({"estimate": report(cfg.with_values(
        {k: v for k, v in res["estimates"].items()})), "calibrated": rep}, indent=2))
    if not args.dry_run:
        write_back(path, cfg, res["values"], res["estimates"], res["kept_estimates"])
        print(f"wrote {path}", file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main())
