"""Run every case study of the thesis's results chapter and write docs/CASE_STUDIES.md.

The studies (ride_env.studies.cases.CASE_STUDIES) use the thesis's ranges: ±30 % about
nominal for the tractor axle stiffness and damping, the tire stiffness and damping and
the trailer axle stiffness; 10–30 Hz for the beaming frequencies; 50,000–1,000,000 N/m
and 2,000–40,000 N s/m for the fifth-wheel suspension (rear-only and full cab). Then
the adjusted sets with and without the fifth-wheel suspension, the unloaded trailer, and
the driver's one-third-octave spectra against the ISO 2631 2.5 h and 8 h reduced-comfort
boundaries.

For every 2-D study: a sweep (heat maps, J at K1 = 0.5, 0.25, 0.75, 0.9, surfaces), the
best grid point with and without the constraints, and the continuous constrained optimum
(multi-start SLSQP seeded with the best grid points) at each weighting. J and the ride
height change are measured against the nominal vehicle.

Usage::

    python scripts/thesis_case_studies.py              # full run (about a minute)
    python scripts/thesis_case_studies.py --n 11 --no-optimize   # quick look
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
import time
from pathlib import Path
from typing import Any

from ride_env import load_config, ride_metrics
from ride_env._io import atomic_write_text, to_jsonable
from ride_env.plots.studies import axis_display, plot_band_spectra, plot_sweep
from ride_env.static import LOAD_LIMITS_LB
from ride_env.studies import THESIS_WEIGHTINGS, Constraints, describe_key, optimize, sweep
from ride_env.studies.cases import (
    ADJUSTED_SETS,
    CASE_STUDIES,
    CaseStudy,
    compare_configs,
    driver_band_spectra,
)

ROOT = Path(__file__).resolve().parent.parent
#: Studies that also report the rollover threshold (ride_env.rollover) at every point and
#: at the optima (thesis recommendation 5: ride against roll stability).
ROLLOVER_STUDIES = ("axle_stiffness",)


def _git(*args: str) -> str:
    try:
        return subprocess.run(["git", *args], cwd=ROOT, capture_output=True, text=True,
                              check=True).stdout.strip()
    except (OSError, subprocess.CalledProcessError):
        return ""


def _fmt_value(cfg: Any, key: str, v: Any) -> str:
    info = describe_key(cfg, key)
    if not info.numeric:
        return f"{info.label} = {v}"
    f, _ = axis_display(info)
    unit = info.unit if f == 1.0 else "k" + info.unit
    short = info.label.split(" ")[-1] if info.label.split(" ")[-1][:1] in "kc" else info.label
    unit_txt = "" if unit in ("1", "") else f" {unit}"
    return f"{short} = {float(v) * f:.4g}{unit_txt}"


def _fmt_point(cfg: Any, values: dict[str, Any], keys: list[str]) -> str:
    return ", ".join(_fmt_value(cfg, k, values[k]) for k in keys)


def _md_table(header: list[str], rows: list[list[str]]) -> list[str]:
    out = ["| " + " | ".join(header) + " |", "|" + "|".join("---" for _ in header) + "|"]
    out += ["| " + " | ".join(r) + " |" for r in rows]
    return out


def run_study(study: CaseStudy, nominal: Any, cons: Constraints, n: int, figdir: Path,
              do_opt: bool, method: str) -> dict[str, Any]:
    """One study: sweep, figures, grid optima and continuous optima at every weighting."""
    t0 = time.perf_counter()
    base = study.base_config(nominal)
    axes = study.axes(base, n)
    roll = study.name in ROLLOVER_STUDIES
    res = sweep(base, x=axes[0], y=axes[1] if len(axes) > 1 else None, links=study.links,
                reference=nominal, method=method, constraints=cons, progress=False,
                rollover=roll)
    figs = plot_sweep(res, figdir / study.name, title=study.name.replace("_", " "), dpi=90,
                      compact=True)
    keys = [a[0] for a in axes]
    bounds = {k: (lo, hi) for k, lo, hi in study.bounds(base)}
    per_k1: list[dict[str, Any]] = []
    for k1 in THESIS_WEIGHTINGS:
        best, free = res.best(k1), res.best(k1, constrained=False)
        entry: dict[str, Any] = {"K1": k1, "grid_constrained": best, "grid_unconstrained": free}
        if do_opt:
            seeds = [{k: p["values"][k] for k in keys} for p in (best, free) if p is not None]
            o = optimize(base, bounds, links=study.links, weights=k1, constraints=cons,
                         reference=nominal, method=method, n_samples=16, n_starts=3,
                         initial=seeds)
            entry["optimum"] = o.to_dict()
        per_k1.append(entry)
    if roll and do_opt:  # the optima's thresholds, one batch (the optima are unconstrained)
        from ride_env.rollover import roll_params_batch, rollover_thresholds

        opts = [e["optimum"] for e in per_k1]
        thr = rollover_thresholds(roll_params_batch(
            [base.with_values(o["x"]) for o in opts])).threshold_g
        for o, t in zip(opts, thr, strict=True):
            o["metrics"]["rollover_threshold_g"] = float(t)
    roll_opt = None
    if roll and do_opt:  # the ride optimum that keeps the nominal vehicle's roll stability
        from dataclasses import replace

        from ride_env.rollover import roll_params, rollover_thresholds

        limit = float(rollover_thresholds(roll_params(nominal)).threshold_g[0])
        e = per_k1[0]
        seeds = [{k: p["values"][k] for k in keys}
                 for p in (e["grid_constrained"], e["grid_unconstrained"]) if p is not None]
        roll_opt = optimize(base, bounds, links=study.links, weights=e["K1"],
                            constraints=replace(cons, min_rollover_g=round(limit, 3)),
                            reference=nominal, method=method, n_samples=16, n_starts=3,
                            initial=seeds).to_dict()
    dt = time.perf_counter() - t0
    print(f"  {study.name}: {res.shape[0] * res.shape[1]} points, {len(figs) // 2} figures, "
          f"{dt:.1f} s", flush=True)
    return {"study": study, "result": res, "per_k1": per_k1, "keys": keys, "base": base,
            "rollover_optimum": roll_opt,
            "figures": [p for p in figs if p.suffix == ".png"], "elapsed_s": dt}


def study_markdown(r: dict[str, Any], docs: Path, cons: Constraints) -> list[str]:
    """The markdown section of one study."""
    st: CaseStudy = r["study"]
    res = r["result"]
    base = r["base"]
    keys = r["keys"]
    lines = [f"### {st.title}", "",
             f"Thesis program `{st.program}`. Base: nominal"
             + (" with " + ", ".join(f"`{k}: {v}`" for k, v in st.base_overrides.items())
                if st.base_overrides else "")
             + f"; grid {res.shape[1]}" + (f" × {res.shape[0]}" if res.y is not None else "")
             + "; " + "; ".join(f"`{k}` {lo:.6g} … {hi:.6g}" for k, lo, hi in st.bounds(base))
             + (("; links: " + ", ".join(f"`{t}` = `{s}`" for t, s in st.links.items()))
                if st.links else "") + ".", ""]
    if st.note:
        lines += [f"*{st.note}*", ""]
    b = res.base
    lines.append(f"Base point: a_v {b['driver_a_v_m_s2']:.3f} m/s², trailer a_wz "
                 f"{b['trailer_a_wz_m_s2']:.3f} m/s², J(0.5) = {b['J']:.3f}"
                 + ("" if b["feasible"] else " — violates " + ", ".join(b["violated"])) + ". "
                 f"Feasible grid points: {int(res.feasible.sum())} of {res.feasible.size}"
                 + "".join(f"; {k} violated at {v}" for k, v in res.violation_counts().items()
                           if v) + ".")
    lines.append("")
    for p in r["figures"]:
        lines.append(f"![{st.name} {p.stem}]({p.relative_to(docs).as_posix()})")
    lines.append("")
    header = ["K1", "grid best within constraints", "J", "continuous optimum", "J",
              "J below nominal", "active constraints", "grid best, unconstrained", "J"]
    rows = []
    for e in r["per_k1"]:
        g, f, o = e["grid_constrained"], e["grid_unconstrained"], e.get("optimum")
        rows.append([
            f"{e['K1']:g}",
            _fmt_point(base, g["values"], keys) if g else "none feasible",
            f"{g['J']:.4f}" if g else "–",
            (_fmt_point(base, o["x"], keys) + ("" if o["feasible"] else " (INFEASIBLE)"))
            if o else "–",
            f"{o['J']:.4f}" if o else "–",
            f"{100 * (1 - o['J']):.2f} %" if o else "–",
            ", ".join(a.replace("bound:", "bound ") for a in o["active"]) or "none" if o else "–",
            _fmt_point(base, f["values"], keys) + (" (violates " + ", ".join(f["violated"]) + ")"
                                                   if f["violated"] else ""),
            f"{f['J']:.4f}",
        ])
    lines += _md_table(header, rows)
    lines.append("")
    # ride height and loads at the optima
    header = ["K1", "point", "a_v (m/s²)", "trailer a_wz (m/s²)", "max ride height change (mm)",
              "steer (lb)", "drive tandem (lb)", "trailer tandem (lb)", "stroke RMS (mm)"]
    rows = []
    points = [("–", "base point", res.base)]
    for e in r["per_k1"]:
        o = e.get("optimum")
        if o is not None:
            points.append((f"{e['K1']:g}", "continuous optimum", o["metrics"]))
        elif e["grid_constrained"] is not None:
            points.append((f"{e['K1']:g}", "grid, constrained", e["grid_constrained"]))
    for k1, label, p in points:
        gl = p["group_load_lb"]
        rows.append([k1, label, f"{p['driver_a_v_m_s2']:.3f}", f"{p['trailer_a_wz_m_s2']:.3f}",
                     f"{1000 * p['max_abs_ride_height_change_m']:.1f}",
                     f"{gl['steer']:,.0f}", f"{gl['drive_tandem']:,.0f}",
                     f"{gl['trailer_tandem']:,.0f}",
                     f"{1000 * p['fifth_wheel_stroke_rms_m']:.3g}"])
    lines += ["Ride height change (vs nominal, largest over the five axles), axle-group loads "
              f"({cons.load_limits} limits) and fifth-wheel stroke at the optima:", ""]
    lines += _md_table(header, rows)
    lines.append("")
    if res.has_rollover:
        lines += rollover_study_markdown(r, points)
    return lines


def rollover_study_markdown(r: dict[str, Any], points: list[tuple[str, str, dict[str, Any]]]
                            ) -> list[str]:
    """The rollover part of a study: the threshold over the grid, at the optima, and the
    optimum that keeps the nominal vehicle's threshold (thesis recommendation 5)."""
    res, base, keys = r["result"], r["base"], r["keys"]
    thr = res.rollover_threshold_g
    lines = ["Steady-cornering rollover threshold (`ride_env.rollover`, batched over the grid; "
             f"nominal {res.base['rollover_threshold_g']:.3f} g): {thr.min():.3f}–"
             f"{thr.max():.3f} g over the grid. The J optima above are not constrained by it:",
             ""]
    rows = [[k1, label, f"{p['rollover_threshold_g']:.3f}"
             if p.get("rollover_threshold_g") is not None else "–"] for k1, label, p in points]
    o = r.get("rollover_optimum")
    if o is not None:
        lim = o["constraints"]["min_rollover_g"]
        rows.append([f"{o['weights'][0]:g}", f"continuous optimum with `--min-rollover-g {lim:g}`"
                     f": {_fmt_point(base, o['x'], keys)}, J = {o['J']:.4f}"
                     + ("" if o["feasible"] else " (INFEASIBLE)"),
                     f"{o['metrics']['rollover_threshold_g']:.3f}"])
    lines += _md_table(["K1", "point", "rollover threshold (g)"], rows)
    lines.append("")
    return lines


def rollover_markdown(rows: list[dict[str, Any]]) -> list[str]:
    """The rollover table of a set of configurations (compare_configs(rollover=True))."""
    def g(v: float | None) -> str:
        return "–" if v is None else f"{v:.3f}"

    lines = ["Steady-cornering rollover (`ride_env.rollover`; threshold and inside-wheel lift-off "
             "in g, – = not before the threshold):", ""]
    lines += _md_table(
        ["config", "threshold", "axle 1", "axle 2", "axle 3", "axle 4", "axle 5",
         "fifth wheel rocks"],
        [[f"`{r['config']}`", g(r["rollover"]["threshold_g"]),
          *[g(r["rollover"]["liftoff_g"][f"axle{i}"]) for i in range(1, 6)],
          g(r["rollover"]["rocking_g"])] for r in rows])
    lines.append("")
    return lines


def compare_markdown(rows: list[dict[str, Any]], ref: str) -> list[str]:
    """Metrics, axle-load and ride-height tables of a set of configurations."""
    lines = _md_table(
        ["config", "a_wz (m/s²)", "a_wx (m/s²)", "a_v (m/s²)", "comfort", "trailer a_wz (m/s²)",
         *[f"J (K1 = {k:g})" for k in THESIS_WEIGHTINGS], "stroke RMS (mm)"],
        [[f"`{r['config']}`", f"{r['driver_a_wz_m_s2']:.3f}", f"{r['driver_a_wx_m_s2']:.3f}",
          f"{r['driver_a_v_m_s2']:.3f}", r["comfort"], f"{r['trailer_a_wz_m_s2']:.3f}",
          *[f"{r['J_by_K1'][f'{k:g}']:.3f}" for k in THESIS_WEIGHTINGS],
          f"{1000 * r['fifth_wheel_stroke_rms_m']:.3g}"] for r in rows])
    lines += ["", f"Static axle loads (lb) and legal-limit checks (J and ride height vs `{ref}`):",
              ""]
    lines += _md_table(
        ["config", "axle 1", "axle 2", "axle 3", "axle 4", "axle 5", "steer", "drive tandem",
         "trailer tandem", "gross", "federal", "SC"],
        [[f"`{r['config']}`", *[f"{v:,.0f}" for v in r["axle_load_lb"]],
          *[f"{r['group_load_lb'][g]:,.0f}" for g in ("steer", "drive_tandem", "trailer_tandem",
                                                       "gross")],
          *[("ok" if all(r["limits_ok"][lim].values()) else "over: " + ", ".join(
              g for g, ok in r["limits_ok"][lim].items() if not ok)) for lim in ("federal", "sc")]]
         for r in rows])
    lines += ["", f"Static ride height change above each axle vs `{ref}` (mm, positive = lower):",
              ""]
    lines += _md_table(["config", "axle 1", "axle 2", "axle 3", "axle 4", "axle 5", "largest"],
                       [[f"`{r['config']}`", *[f"{1000 * v:+.1f}" for v in
                                               r["ride_height_change_m"]],
                         f"{1000 * r['max_abs_ride_height_change_m']:.1f}"] for r in rows])
    lines.append("")
    return lines


def main(argv: list[str] | None = None) -> int:
    """Run the case studies and write the report."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--n", type=int, default=21, help="grid points per axis (default 21)")
    ap.add_argument("--method", default="thesis_bands", choices=("thesis_bands", "exact"))
    ap.add_argument("--max-ride-height-change", type=float, default=0.0254, metavar="M",
                    help="ride-height limit of the constraints (m; default 0.0254 = 1 in)")
    ap.add_argument("--load-limits", default="sc", choices=tuple(LOAD_LIMITS_LB))
    ap.add_argument("--no-optimize", action="store_true", help="grid optima only")
    ap.add_argument("--out", default=str(ROOT / "docs" / "CASE_STUDIES.md"))
    ap.add_argument("--figures", default=str(ROOT / "docs" / "figures" / "case_studies"))
    args = ap.parse_args(argv)
    t0 = time.perf_counter()
    out = Path(args.out)
    docs = out.parent
    figdir = Path(args.figures)
    nominal = load_config("nominal")
    cons = Constraints(args.load_limits, max_ride_height_change_m=args.max_ride_height_change)
    calibrated = [ln for ln in _git("log", "--oneline").splitlines() if "calibrat" in ln.lower()]
    print(f"case studies: grid {args.n} per axis, method {args.method}, constraints "
          f"{cons.limits()}", flush=True)

    results = []
    for st in CASE_STUDIES:
        results.append(run_study(st, nominal, cons, args.n, figdir, not args.no_optimize,
                                 args.method))

    print("  adjusted sets, unloaded trailer, spectra", flush=True)
    adjusted = compare_configs(["nominal", *ADJUSTED_SETS], nominal, args.method, cons,
                               rollover=True)
    unl = load_config("unloaded")
    unloaded_cfgs = [unl] + [load_config(n, overrides={"options.trailer_load": "unloaded"})
                             for n in ("adjusted_full", "adjusted_full_fifth_wheel")]
    unloaded_cfgs = [c if i == 0 else c.replace({"name": f"{c.name} (unloaded)"})
                     for i, c in enumerate(unloaded_cfgs)]
    unloaded = compare_configs(unloaded_cfgs, unl, args.method, cons)
    spectra_cfgs = ["nominal", "adjusted_axle", "adjusted_tires", "adjusted_full",
                    "adjusted_full_fifth_wheel"]
    spectra = driver_band_spectra(spectra_cfgs, args.method)
    spec_figs = []
    for weighted in (True, False):
        stem = "driver_spectra_weighted" if weighted else "driver_spectra_unweighted"
        spec_figs += [p for p in plot_band_spectra(spectra, figdir / f"{stem}.png", weighted,
                                                   title="nominal vs adjusted", dpi=90,
                                                   compact=True)
                      if p.suffix == ".png"]
    spectra_u = driver_band_spectra(unloaded_cfgs, args.method)
    spec_figs += [p for p in plot_band_spectra(spectra_u, figdir / "driver_spectra_unloaded.png",
                                               True, title="unloaded trailer", dpi=90,
                                               compact=True)
                  if p.suffix == ".png"]
    nm = ride_metrics(nominal, method=args.method).to_dict()

    # ----------------------------------------------------------------- report
    commit = _git("rev-parse", "--short", "HEAD")
    lines = [
        "# Case studies of the thesis, reproduced",
        "",
        "Generated by `scripts/thesis_case_studies.py` (do not edit by hand; re-run it)"
        + (f" at commit `{commit}`" if commit else "") + ". "
        + ("The nominal vehicle's calibration has landed ("
           + "; ".join(f"`{c}`" for c in calibrated[:2]) + ")."
           if calibrated else "**The nominal vehicle was not yet calibrated when this was run.**"),
        "",
        "Every number below comes from our reconstructed model (configs/vehicle/nominal.yaml "
        "and the adjusted sets configs/vehicle/adjusted_*.yaml), not from the thesis. "
        f"Method `{args.method}` (the thesis's one-third-octave band method unless stated), "
        f"road `{nominal.operating.road}`, {nominal.operating.speed_m_s.value:.2f} m/s.",
        "",
        "## Tools",
        "",
        "The same machinery is available for any parameters:",
        "",
        "```",
        "ride-env sweep --x suspension.axle1_k_N_per_m=406910:755690:21 \\",
        "    --y suspension.axle2_k_N_per_m=410830:762970:21 \\",
        "    --link suspension.axle3_k_N_per_m=suspension.axle2_k_N_per_m \\",
        "    --max-ride-height-change 0.0254 --plots results/axle_k",
        "ride-env optimize --vary frames.tractor_beaming_hz=10:30 \\",
        "    --vary frames.trailer_beaming_hz=10:30 --weights 0.75,0.25",
        "ride-env sweep --set options.fifth_wheel=suspension --reference nominal \\",
        "    --x suspension.fifth_wheel_k_N_per_m=5e4:1e6:21 \\",
        "    --y suspension.fifth_wheel_c_N_s_per_m=2e3:4e4:21 --json",
        "```",
        "",
        "In Python: `ride_env.studies.sweep`, `ride_env.studies.optimize` and "
        "`ride_env.studies.cases` (the study definitions below); plots in "
        "`ride_env.plots.studies`. Re-run this report with "
        "`python scripts/thesis_case_studies.py` (options: `--n`, `--method`, "
        "`--max-ride-height-change`, `--load-limits`, `--no-optimize`).",
        "",
        "## Definitions",
        "",
        "* J = K1 · a_v / a_v,0 + K2 · a_wz,trailer / a_wz,trailer,0 with K1 + K2 = 1, the "
        "0-values those of the **nominal** vehicle (J = 1 there), at K1 = 0.5, 0.25, 0.75, 0.9.",
        f"* Constraints: axle-group loads within the `{cons.load_limits}` limits "
        f"({', '.join(f'{g} {v:,.0f} lb' for g, v in LOAD_LIMITS_LB[cons.load_limits].items())})"
        "; static ride height change at every axle within "
        f"±{1000 * args.max_ride_height_change:.1f} mm of the nominal vehicle's. "
        "The ride-height limit is **our choice** (1 in); the "
        "thesis checked ride height by eye and prints no limit. South Carolina limits are "
        "used because the nominal vehicle is, as the thesis says, over the federal gross "
        "limit (every design would be infeasible). The fifth-wheel stroke is reported, not "
        "constrained (`ride-env optimize --max-stroke-rms` adds it).",
        "* Grid optima: the best point of the sweep grid; continuous optima: `optimize` "
        "(Sobol screen + multi-start SLSQP, seeded with the grid optima) within the study's "
        "bounds. Active constraints are those within 0.1 % of their limit; 'bound' marks a "
        "variable at the edge of its range.",
        "* Figures: `heatmaps` (driver a_v, trailer a_wz, fifth-wheel stroke RMS, largest "
        "ride-height change), `J_weightings` (J at the four weightings, ★ best within the "
        "constraints, ◆ best without), `surfaces` (grey: infeasible). The red dot is the "
        "study's base point; hatched regions violate a constraint. Each PNG has a JSON file "
        "of its numbers beside it.",
        "",
        "## Nominal vehicle",
        "",
        f"Driver a_wz {nm['driver']['a_wz_m_s2']:.3f}, a_wx {nm['driver']['a_wx_m_s2']:.3f}, "
        f"a_v {nm['driver']['a_v_m_s2']:.3f} m/s² ({nm['driver']['comfort']}); trailer a_wz "
        f"{nm['trailer']['a_wz_m_s2']:.3f} m/s². Thesis: 0.28, 0.35, 0.45 (a little "
        "uncomfortable), trailer about 0.32 m/s².",
        "",
        "## Parameter studies",
        "",
    ]
    for r in results:
        lines += study_markdown(r, docs, cons)
    lines += ["## Adjusted sets, with and without the fifth-wheel suspension", "",
              "The thesis's adjusted sets (configs/vehicle/adjusted_*.yaml): tractor axle "
              "suspension (k −30 %, c +30 %), tractor tires (steer −27 %, drive −30 %), trailer "
              "axles (k4 = k5 = 700,000 N/m), fifth-wheel suspension with the full cab "
              "(kfw 800,000 N/m, cfw 14,000 N s/m), and the full set with the conventional "
              "fifth wheel and with the fifth-wheel suspension. J against the nominal vehicle.",
              ""]
    lines += compare_markdown(adjusted, "nominal")
    lines += rollover_markdown(adjusted)
    lines += ["The fifth-wheel suspension sets have no thesis rollover result (the thesis had no "
              "roll program for them). The roll model takes the suspended plate as two springs "
              "of the ride model's k_fw (800,000 N/m) `rollover.fifth_wheel_spring_spacing_m` "
              "(0.9 m, estimated) apart in series with the plate, rocking once the inside "
              "spring unloads, and no roll stop: a lower bound of its threshold "
              "(docs/ROLLOVER.md).", ""]
    lines += ["## Unloaded trailer", "",
              "The nominal vehicle and the full adjusted sets with the trailer unloaded; J and "
              "the ride height change against the unloaded nominal vehicle.", ""]
    lines += compare_markdown(unloaded, "unloaded")
    lines += ["## Driver one-third-octave spectra", "",
              "Driver vertical and longitudinal one-third-octave band RMS of the nominal and "
              "adjusted vehicles against the ISO 2631 (1974) reduced-comfort boundaries for "
              "2.5 h and 8 h. The boundaries are defined for *unweighted* band values; the "
              "thesis plots *weighted* band values (band RMS × ISO 2631-1 Table 3 factor) "
              "against them. Both are shown: `driver_spectra_weighted` (the thesis's way) and "
              "`driver_spectra_unweighted` (the standard's).", ""]
    for p in spec_figs:
        lines.append(f"![{p.stem}]({p.relative_to(docs).as_posix()})")
    total = time.perf_counter() - t0
    lines += ["", "## Limitations", "",
              "* The ride-height limit (1 in) is an assumption; re-run with "
              "`--max-ride-height-change` to use another.",
              "* With the conventional (rigid) fifth wheel the 'stroke' is that of the penalty "
              "spring (nanometres), not a physical stroke.",
              "", f"Run time: {total:.0f} s.", ""]
    atomic_write_text(out, "\n".join(lines))
    case_json = {
        "method": args.method, "constraints": cons.to_dict(), "grid_n": args.n,
        "studies": {r["study"].name: {"per_k1": r["per_k1"]} for r in results},
        "adjusted": adjusted, "unloaded": unloaded, "spectra": spectra,
        "elapsed_s": total}
    atomic_write_text(figdir / "case_studies.json",
                      json.dumps(to_jsonable(case_json), allow_nan=False,
                                 separators=(",", ":")) + "\n")
    print(f"wrote {out} and {figdir} in {total:.0f} s", flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
