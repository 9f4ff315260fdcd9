"""Which estimated unknowns drive the thesis's published trends (issue 13)?

For each candidate parameter (the estimated quantities the lost tables held) the
script moves it by ±5 % of its plausible range about the nominal value (clipped to the
range) and reports the change of every trend of :data:`ride_env.studies.trends.TRENDS`
per 10 % of the range (percentage points), plus the value of each trend at both ends
of the range. Frequency domain, thesis band method, 60 mph, Smooth Highway.

Usage::

    python scripts/trend_sensitivities.py                  # table to stdout
    python scripts/trend_sensitivities.py --summary        # strongest drivers per trend
    python scripts/trend_sensitivities.py --json out.json  # and the numbers as JSON
    python scripts/trend_sensitivities.py --config configs/vehicle/benchmark_v1.yaml
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

from tqdm import tqdm

from ride_env import load_config
from ride_env._io import atomic_write_text
from ride_env.config import VehicleConfig
from ride_env.studies.trends import TRENDS, trend_values

#: Candidate unknowns: key -> (lo, hi, linked keys that move with it, what it stands
#: for). None bounds take the parameter's documented range.
CANDIDATES: dict[str, tuple[float | None, float | None, tuple[str, ...], str]] = {
    "suspension.axle4_c_N_s_per_m": (None, None, ("suspension.axle5_c_N_s_per_m",),
                                     "trailer axle damping c4 = c5"),
    "tires.trailer_k_scale": (950e3 / 1194.1e3, 1400e3 / 1194.1e3, (),
                              "trailer tire stiffness (XTA k_ref 950-1400 kN/m)"),
    "tires.trailer_c_scale": (100 / 261, 2000 / 261, (),
                              "trailer tire damping (100-2000 N s/m per tire)"),
    "tires.steer_c_scale": (100 / 261, 2000 / 261, (), "steer tire damping"),
    "tires.drive_c_scale": (100 / 261, 2000 / 261, (), "drive tire damping"),
    "mass.trailer_loaded_kg": (None, None, (), "trailer mass"),
    "mass.trailer_loaded_pitch_inertia_kg_m2": (None, None, (), "trailer pitch inertia"),
    "geometry.trailer_cg_loaded_m": (None, None, (), "trailer CG station"),
    "geometry.b_a4_m": (None, None, ("geometry.b_a5_m",), "trailer tandem station"),
    "mass.axle4_kg": (None, None, ("mass.axle5_kg",), "trailer axle masses"),
    "geometry.b_fw_m": (None, None, (), "fifth-wheel station"),
    "cab_mounts.full_front_k_N_per_m": (100e3, 600e3, (), "full-cab front mount spring"),
    "cab_mounts.full_rear_k_N_per_m": (30e3, 400e3, (), "full-cab rear mount spring"),
    "cab_mounts.full_front_c_N_s_per_m": (2000.0, 20000.0, (), "full-cab front damper"),
    "cab_mounts.full_rear_c_N_s_per_m": (2000.0, 20000.0, (), "full-cab rear damper"),
    "cab_mounts.rear_k_N_per_m": (None, None, (), "cab rear mount spring (rear-only cab)"),
    "mass.axle2_kg": (None, None, ("mass.axle3_kg",), "drive axle masses"),
    "mass.axle1_kg": (None, None, (), "steer axle mass"),
    "frames.frame_damping_ratio": (None, None, (), "frame structural damping"),
    "mass.tractor_frame_pitch_inertia_kg_m2": (None, None, (), "tractor pitch inertia"),
    "geometry.a1_m": (None, None, (), "tractor frame CG station"),
    "suspension.engine_c_N_s_per_m": (None, None, (), "engine mount damping"),
    "suspension.engine_k_N_per_m": (None, None, (), "engine mount stiffness"),
}


def _with(cfg: VehicleConfig, key: str, links: tuple[str, ...], v: float) -> VehicleConfig:
    upd = {key: v}
    for lk in links:  # followers keep their offset from the leader
        upd[lk] = float(cfg.get(lk)) + (v - float(cfg.get(key))) * (
            1.0 if lk.endswith("_m") else float(cfg.get(lk)) / float(cfg.get(key)))
    return cfg.with_values(upd)


def sensitivities(cfg: VehicleConfig, keys: list[str] | None = None) -> dict[str, dict]:
    """Trend sensitivities (points per 10 % of the range) and end values per candidate."""
    base = trend_values(cfg)
    params = cfg.params()
    out: dict[str, dict] = {"_base": {"trends": base}}
    for key in tqdm(keys or list(CANDIDATES), desc="candidates", file=sys.stderr):
        lo, hi, links, what = CANDIDATES[key]
        rng = params[key].range
        lo = lo if lo is not None else rng[0]
        hi = hi if hi is not None else rng[1]
        v = float(cfg.get(key))
        a, b = max(lo, v - 0.05 * (hi - lo)), min(hi, v + 0.05 * (hi - lo))
        ta, tb, tlo, thi = (trend_values(_with(cfg, key, links, x)) for x in (a, b, lo, hi))
        scale = 0.1 * (hi - lo) / (b - a)
        out[key] = {"meaning": what, "range": [lo, hi], "value": v,
                    "per_10pct": {t.name: (tb[t.name] - ta[t.name]) * scale for t in TRENDS},
                    "at_lo": tlo, "at_hi": thi}
    return out


def markdown(res: dict[str, dict]) -> str:
    """The sensitivity table (points per 10 % of range) and the range ends."""
    short = {"tires_driver_a_wz_pct": "tires a_wz", "tires_driver_a_wx_pct": "tires a_wx",
             "tires_driver_a_v_pct": "tires a_v", "trailer700_driver_a_v_pct": "700k a_v",
             "trailer700_trailer_a_wz_pct": "700k tlr", "trailer_sweep_driver_a_v_pct":
             "sweep a_v", "trailer_sweep_trailer_a_wz_pct": "sweep tlr",
             "fw_full_cab_gap_pct": "fw full-cab gap",
             "fw_rear_cab_stiff_end_gap_pct": "fw rear-cab stiff-end gap",
             "fw_rear_cab_best_vs_nominal_pct": "fw rear-cab best vs nominal"}
    base = res["_base"]["trends"]
    hdr = "| parameter | range | " + " | ".join(short[t.name] for t in TRENDS) + " |"
    lines = [hdr, "|" + "---|" * (len(TRENDS) + 2),
             "| *nominal value* | | " + " | ".join(f"{base[t.name]:+.1f}" for t in TRENDS)
             + " |",
             "| *thesis (allowed)* | | " + " | ".join(
                 ("–" if t.thesis is None else f"{t.thesis:+.1f}") + f" ({t.lo:g}…{t.hi:g})"
                 for t in TRENDS) + " |"]
    for key, r in res.items():
        if key.startswith("_"):
            continue
        cells = []
        for t in TRENDS:
            s = r["per_10pct"][t.name]
            cells.append(f"{s:+.2f} [{r['at_lo'][t.name]:+.1f}, {r['at_hi'][t.name]:+.1f}]")
        lo, hi = r["range"]
        lines.append(f"| `{key}` ({r['meaning']}) | {lo:.4g} – {hi:.4g} | "
                     + " | ".join(cells) + " |")
    return "\n".join(lines)


def summary(res: dict[str, dict], top: int = 4) -> str:
    """Per trend: its value, the allowed interval and the ``top`` strongest drivers
    (points per 10 % of range; in brackets the trend at the range end that helps most)."""
    base = res["_base"]["trends"]
    lines = ["| trend | ours | thesis (allowed) | strongest drivers: points per 10 % of range "
             "[trend at the better range end] |", "|---|---|---|---|"]
    for t in TRENDS:
        ranked = sorted((k for k in res if not k.startswith("_")),
                        key=lambda k: -abs(res[k]["per_10pct"][t.name]))[:top]
        cells = []
        for k in ranked:
            r = res[k]
            ends = (r["at_lo"][t.name], r["at_hi"][t.name])
            best = min(ends, key=t.residual)
            cells.append(f"`{k.split('.')[-1]}` {r['per_10pct'][t.name]:+.2f} [{best:+.1f}]")
        th = "–" if t.thesis is None else f"{t.thesis:+.1f}"
        lines.append(f"| `{t.name}` | {base[t.name]:+.1f} | {th} ({t.lo:g} … {t.hi:g}) | "
                     + "; ".join(cells) + " |")
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--config", default="nominal")
    ap.add_argument("--json", default=None, help="write the numbers to this JSON file")
    ap.add_argument("--keys", default=None, help="comma-separated subset of the candidates")
    ap.add_argument("--summary", action="store_true",
                    help="print the strongest drivers of each trend instead of the full table")
    args = ap.parse_args(argv)
    cfg = load_config(args.config)
    keys = args.keys.split(",") if args.keys else None
    if keys:
        bad = [k for k in keys if k not in CANDIDATES]
        if bad:
            ap.error(f"unknown candidate {bad[0]!r}; allowed: {', '.join(CANDIDATES)}")
    res = sensitivities(cfg, keys)
    print(summary(res) if args.summary else markdown(res))
    if args.json:
        atomic_write_text(Path(args.json), json.dumps(res, indent=1) + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
