"""Build an ensemble of plausible vehicles (``configs/ensembles/<name>.yaml``).

Candidates are drawn around a base vehicle in the documented ranges of its calibrated
parameters, weighted by the calibration's priors: the proposal is the Gaussian (Laplace)
approximation of the calibration's posterior at the base, N(u_base, (JᵀJ)⁻¹) in the
normalised coordinates u (0..1 in each range), where J is the Jacobian of the
calibration's residuals *including the prior rows* (``PRIOR_WEIGHT`` · (u − u_estimate),
half a range per standard deviation); a draw outside a range is reflected at the bound
back into it. A candidate is
accepted when it meets every acceptance target within its tolerance: the calibration
targets the base vehicle itself meets (point values within the tests' ±0.01 / ±0.03 m/s²,
trends in their intervals, the full-cab fifth-wheel minimum interior in the thesis's box,
the modal facts the base meets, the gross weight over 80,000 and within 90,000 lb).

Two kinds (``--kind``):

* ``nominal``: around ``configs/vehicle/nominal.yaml`` (round 3), its 22 calibrated
  parameters, every round-3 target (points, trends, Table 4.25);
* ``benchmark``: around the frozen ``benchmark_v1`` (round 1, the RL tasks' vehicle) for
  the controller study (issue 21): round 1's 8 calibrated parameters and round 1's targets
  (the point values, the gross weight): benchmark_v1 was calibrated to those only.

Two acceptance sets (``--acceptance``, for ``--kind nominal``):

* ``strict`` (default): every target the base meets (above);
* ``cv``: only what the model predicts: the targets that the leave-one-target-out
  cross-validation (``docs/figures/reconstruction/cv_round3.json``, read here) says hold
  unfitted, the four point values within the tests' tolerance *plus the model's own
  error* (the modal truncation: the nominal's values with the most frame bending modes
  studied against one, ``docs/figures/reconstruction/frame_modes.json``), and the physical
  checks the base meets (tractor beaming below its input, one seat mode, gross weight).
  The targets that hold only when fitted are reported per member (a band and the number
  of members meeting each, under ``targets.reported_not_required``), not required.

Usage::

    python scripts/build_ensemble.py --kind nominal --name nominal_r3 --n 32 --seed 2026
    python scripts/build_ensemble.py --kind nominal --name nominal_r3_cv --n 32 --seed 2026 \\
        --scale 0.5 --acceptance cv
    python scripts/build_ensemble.py --kind benchmark --name benchmark_v1 --n 32 --seed 2026

Cheap screen first (points, trends without the two fifth-wheel surfaces, modes), then the
surfaces for the survivors; the draws go in batches (one ``ride_metrics`` call each) and
show progress.
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path
from typing import Any

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))

import calibrate_nominal as cn

from ride_env import load_config
from ride_env._io import atomic_write_text
from ride_env.ensemble import ensemble_dir, load_ensemble, spread_of
from ride_env.studies.trends import TRENDS, trend_values_batch

POINT_TOL = {"driver_a_wz": 0.01, "driver_a_wx": 0.01, "driver_a_v": 0.01,
             "trailer_a_wz": 0.03}
GROSS_LB = (80000.0, 90000.0)
ROOT = Path(__file__).resolve().parents[1]
#: the leave-one-target-out cross-validation (``calibrate_nominal.py --cv``)
CV_JSON = ROOT / "docs" / "figures" / "reconstruction" / "cv_round3.json"
#: the frame-modes study (``frame_modes_study.py``): the nominal's point values with 1 … n
#: frame bending modes, whose spread is the modal-truncation error of the thesis's model
MODEL_ERROR_JSON = ROOT / "docs" / "figures" / "reconstruction" / "frame_modes.json"
ACCEPTANCE = ("strict", "cv")
MODAL_FACTS = ("body modes in 1.5-4 Hz", "wheel hop in 10-12.5 Hz",
               "trailer beaming 0-3 Hz above its input", "tractor beaming below its input",
               "one seat mode")
#: the physical checks of both acceptance sets (required when the base meets them)
PHYSICAL = (*MODAL_FACTS, "gross weight over 80,000 and within 90,000 lb")


def cv_targets(path: Path = CV_JSON, held: bool = True) -> list[str]:
    """The targets the cross-validation says hold unfitted (``held``; else those that hold
    only when fitted), in the file's order: each fold's left-out target whose ``held`` is
    ``held`` (the baseline fold, target ``(none)``, has ``held: null`` and is skipped)."""
    folds = json.loads(Path(path).read_text())["folds"]
    known = set(cn.TARGETS) | {tr.name for tr in TRENDS}
    out = []
    for f in folds:
        if f.get("held") is None:
            continue
        if f["target"] not in known:
            raise ValueError(f"{path}: fold target {f['target']!r} is not a calibration "
                             "target or trend")
        if bool(f["held"]) == held:
            out.append(str(f["target"]))
    if held and not out:
        raise ValueError(f"{path}: no target holds unfitted")
    return out


def model_error_m_s2(base: Any, path: Path = MODEL_ERROR_JSON) -> dict[str, float]:
    """The model's own error in each point value (m/s²): the modal truncation, |value with
    the most frame bending modes studied − value with one (the thesis's model)| on the
    nominal (docs/RECONSTRUCTION.md, 'Higher frame bending modes'). The study's one-mode
    values must be ``base``'s (thesis band method) to 1e-6 m/s², else it is stale."""
    d = json.loads(Path(path).read_text())
    n = sorted(int(k) for k in d)
    if len(n) < 2:
        raise ValueError(f"{path}: needs at least two n_modes, got {n}")
    one, most = d[str(n[0])]["nominal"], d[str(n[-1])]["nominal"]
    now = dict(zip(cn.TARGETS, map(float, cn.metric_vector([base])[0]), strict=True))
    for k in POINT_TOL:
        if abs(now[k] - one[k]) > 1e-6:
            raise ValueError(f"{path}: stale: its n_modes={n[0]} {k} is {one[k]:.6f} m/s², "
                             f"the base's {now[k]:.6f}; re-run scripts/frame_modes_study.py")
    return {k: abs(float(most[k]) - float(one[k])) for k in POINT_TOL}


def point_tolerance(acceptance: str, base: Any) -> dict[str, float]:
    """Point tolerance (m/s²) per point value: the tests' (``POINT_TOL``) for ``strict``;
    for ``cv`` widened by the model's own error (:func:`model_error_m_s2`)."""
    if acceptance == "strict":
        return dict(POINT_TOL)
    if acceptance != "cv":
        raise ValueError(f"acceptance {acceptance!r}: expected one of {ACCEPTANCE}")
    err = model_error_m_s2(base)
    return {k: POINT_TOL[k] + err[k] for k in POINT_TOL}


def checks(cfg: Any, t: dict[str, float], surfaces: bool,
           point_tol: dict[str, float] | None = None) -> dict[str, bool]:
    """Every acceptance check of one vehicle: name -> met (``point_tol``: m/s² per point
    value, default the tests' ``POINT_TOL``)."""
    tol = POINT_TOL if point_tol is None else point_tol
    out = {n: abs(t[n] - cn.TARGETS[n][0]) <= tol[n] + 1e-12 for n in cn.TARGETS}
    for tr in TRENDS:
        if tr.name in t:
            out[tr.name] = tr.met(t[tr.name])
    if surfaces and "fw_full_cab_interior" in t:
        out["fw_full_cab_minimum_interior"] = bool(t["fw_full_cab_interior"])
    mod = cn.modal_residuals(cfg)
    for name, r in zip(MODAL_FACTS, mod, strict=True):
        out[name] = bool(r <= 1e-12)
    gw = cn.gross_weight_lb(cfg)
    out["gross weight over 80,000 and within 90,000 lb"] = GROSS_LB[0] < gw <= GROSS_LB[1]
    return out


def _draw(ub: np.ndarray, L: np.ndarray, rng: np.random.Generator) -> np.ndarray:
    """One candidate in normalised coordinates: the base plus a correlated Gaussian step,
    reflected into [0, 1] at both bounds (a triangle wave)."""
    u = np.abs(ub + L @ rng.standard_normal(len(ub)))  # reflect at 0
    return 1.0 - np.abs(1.0 - np.mod(u, 2.0))  # and at 1


def _cheap_values(cfgs: list[Any], trends: bool) -> list[dict[str, float]]:
    """The cheap screen's values of each candidate: the points and the trends without the
    two fifth-wheel surfaces (``trends``), else the point values only."""
    if trends:
        return trend_values_batch(cfgs, surfaces=False)
    m = cn.metric_vector(cfgs)
    return [dict(zip(cn.TARGETS, map(float, row), strict=True)) for row in m]


def _diagnose(args: argparse.Namespace, obj: Any, ub: np.ndarray, L: np.ndarray,
              rng: np.random.Generator, trends: bool, required: list[str],
              point_tol: dict[str, float]) -> int:
    """Which targets reject the draws (the cheap screen: points, trends without the two
    fifth-wheel surfaces, modes, gross weight): per target the candidates failing it
    and those failing it alone."""
    from tqdm import tqdm

    fails = {k: 0 for k in required}
    alone = {k: 0 for k in required}
    passed = drawn = 0
    bar = tqdm(total=args.max_draws, desc="diagnose", file=sys.stderr)
    while drawn < args.max_draws:
        us = [_draw(ub, L, rng) for _ in range(min(args.batch, args.max_draws - drawn))]
        drawn += len(us)
        cfgs = [obj.cfg_at(u) for u in us]
        cheap = _cheap_values(cfgs, trends)
        for c, t in zip(cfgs, cheap, strict=True):
            bad = [k for k, v in checks(c, t, False, point_tol).items()
                   if k in required and not v]
            for k in bad:
                fails[k] += 1
            if len(bad) == 1:
                alone[bad[0]] += 1
            passed += not bad
        bar.update(len(us))
    bar.close()
    rows = sorted(required, key=lambda k: -fails[k])
    out = {"kind": args.kind, "acceptance": args.acceptance, "scale": args.scale,
           "seed": args.seed, "drawn": drawn, "passed_cheap_screen": passed,
           "targets": {k: {"fail": fails[k], "fail_alone": alone[k]} for k in rows}}
    atomic_write_text(Path(args.diagnose), json.dumps(out, indent=1))
    print(f"{drawn} drawn at scale {args.scale}, {passed} pass the cheap screen", file=sys.stderr)
    print("| target | candidates failing it | failing it alone |\n|---|---:|---:|")
    for k in rows:
        if fails[k]:
            print(f"| {k} | {fails[k]} ({100 * fails[k] / drawn:.0f} %) | {alone[k]} |")
    return 0


def _cv_report(base: Any, reported: list[str], ck: list[dict[str, bool]],
               vals: list[dict[str, float]]) -> dict[str, Any]:
    """The ``cv`` acceptance set's record: where its parts come from, and each target it
    does not require (they hold only when fitted) as a band over the members with the
    number of members meeting it."""
    err = model_error_m_s2(base)
    intervals = {tr.name: [tr.lo, tr.hi] for tr in TRENDS}
    value_of = {"fw_full_cab_minimum_interior": "fw_full_cab_interior"}
    rep: dict[str, Any] = {}
    for k in reported:
        v = np.array([m[value_of.get(k, k)] for m in vals if value_of.get(k, k) in m])
        row: dict[str, Any] = {"members_meeting_it": int(sum(c.get(k, False) for c in ck))}
        if k in intervals:
            row["allowed"] = intervals[k]
        if len(v):
            row.update(min=round(float(v.min()), 6), median=round(float(np.median(v)), 6),
                       max=round(float(v.max()), 6))
        rep[k] = row
    # the points at the tests' (strict) tolerance, for comparison
    for k, tol in POINT_TOL.items():
        rep[f"{k} within the tests' ±{tol:g} m/s²"] = {"members_meeting_it": int(sum(
            abs(m[k] - cn.TARGETS[k][0]) <= tol + 1e-12 for m in vals))}
    return {
        "acceptance": "cv",
        "cv_source": str(CV_JSON.relative_to(ROOT)),
        "held_unfitted": cv_targets(),
        "only_when_fitted": cv_targets(held=False),
        "model_error_m_s2": {k: round(v, 6) for k, v in err.items()},
        "model_error_source": (
            f"{MODEL_ERROR_JSON.relative_to(ROOT)}: |nominal with the most frame bending "
            "modes studied - with one| (modal truncation); added to the tests' tolerance"),
        "reported_not_required": rep,
    }


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--kind", choices=("nominal", "benchmark"), required=True)
    ap.add_argument("--name", required=True, help="ensemble name (file stem)")
    ap.add_argument("--n", type=int, default=32, help="members to accept (default 32)")
    ap.add_argument("--seed", type=int, default=2026)
    ap.add_argument("--batch", type=int, default=48, help="candidates per batch")
    ap.add_argument("--max-draws", type=int, default=3000)
    ap.add_argument("--max-seconds", type=float, default=1500.0,
                    help="stop drawing after this long (default 1500 s)")
    ap.add_argument("--jac-cache", default=None, metavar="JSON",
                    help="keep the proposal's Jacobian here (reused when present)")
    ap.add_argument("--scale", type=float, default=1.0,
                    help="scale of the proposal's standard deviations (default 1)")
    ap.add_argument("--diagnose", default=None, metavar="JSON",
                    help="accept nothing: draw --max-draws candidates, count per target how "
                         "many fail it and how many fail it alone (the cheap screen's "
                         "targets), write the counts to this JSON and print them")
    ap.add_argument("--acceptance", choices=ACCEPTANCE, default="strict",
                    help="strict (default): every target the base meets, points within the "
                         "tests' tolerance; cv (--kind nominal): the targets the "
                         "cross-validation says hold unfitted, the points within the tests' "
                         "tolerance plus the modal-truncation error, the physical checks; "
                         "the other targets are reported per member, not required")
    args = ap.parse_args(argv)
    if args.acceptance == "cv" and args.kind != "nominal":
        ap.error("--acceptance cv needs --kind nominal (the cross-validation is round 3's)")
    if args.n < 1 or args.batch < 1 or args.max_draws < args.n or args.scale <= 0:
        ap.error("--n, --batch >= 1, --max-draws >= --n, --scale > 0")
    base_name = "nominal" if args.kind == "nominal" else "benchmark_v1"
    base = load_config(base_name)
    keys = cn.CALIBRATED if args.kind == "nominal" else cn.CALIBRATED_ROUND1
    trends = args.kind == "nominal"
    obj = cn.Objective(base, keys, trends=trends, prior_weight=cn.PRIOR_WEIGHT)
    params = base.params()
    ub = np.clip((np.array([params[k].value for k in keys]) - obj.lo) / (obj.hi - obj.lo),
                 0.0, 1.0)
    # the base's own checks decide which targets the ensemble must meet
    tb = (trend_values_batch([base])[0] if trends
          else dict(zip(cn.TARGETS, map(float, cn.metric_vector([base])[0]), strict=True)))
    point_tol = point_tolerance(args.acceptance, base)
    base_checks = checks(base, tb, surfaces=trends, point_tol=point_tol)
    if args.acceptance == "strict":
        required = [k for k, ok in base_checks.items() if ok]
    else:  # the cross-validated targets, the points, the physical checks the base meets
        held = cv_targets()
        required = ([k for k in base_checks if k in cn.TARGETS or k in held]
                    + [k for k in PHYSICAL if base_checks[k]])
        missed = [k for k in required if not base_checks[k]]
        if missed:
            raise SystemExit(f"base {base_name} misses cv acceptance targets {missed}")
    not_met = [k for k, ok in base_checks.items() if not ok]
    reported = [k for k in base_checks if k not in required and k not in PHYSICAL]
    print(f"base {base_name}: {len(required)} acceptance targets; not met by the base "
          f"(not required): {not_met}", file=sys.stderr)
    cache = Path(args.jac_cache) if args.jac_cache else None
    if cache is not None and cache.is_file():
        J = np.array(json.loads(cache.read_text())["jac"])
    else:
        print("proposal: Jacobian at the base ...", file=sys.stderr)
        J = obj.jac(ub)
        if cache is not None:
            atomic_write_text(cache, json.dumps({"base": base_name, "keys": list(keys),
                                                 "jac": J.tolist()}))
    cov = np.linalg.inv(J.T @ J)
    sd = np.sqrt(np.diag(cov))
    L = np.linalg.cholesky(cov) * args.scale
    rng = np.random.default_rng(args.seed)
    if args.diagnose:
        return _diagnose(args, obj, ub, L, rng, trends, required, point_tol)
    accepted: list[dict[str, float]] = []
    accepted_checks: list[dict[str, bool]] = []
    accepted_values: list[dict[str, float]] = []
    drawn = 0
    screened = 0
    from tqdm import tqdm

    bar = tqdm(total=args.n, desc=f"ensemble {args.name}", file=sys.stderr)
    t_start = time.monotonic()
    while (len(accepted) < args.n and drawn < args.max_draws
           and time.monotonic() - t_start < args.max_seconds):
        us = []
        for _ in range(args.batch):
            us.append(_draw(ub, L, rng))
        drawn += len(us)
        cfgs = [obj.cfg_at(u) for u in us]
        cheap = _cheap_values(cfgs, trends)
        keep = [i for i, (c, t) in enumerate(zip(cfgs, cheap, strict=True))
                if all(v for k, v in checks(c, t, False, point_tol).items()
                       if k in required)]
        screened += len(keep)
        print(f"  batch: {len(keep)} of {len(us)} pass the cheap screen", file=sys.stderr)
        if trends and keep:
            full = dict(zip(keep, trend_values_batch([cfgs[i] for i in keep]), strict=True))
        else:
            full = {i: cheap[i] for i in keep}
        for i in keep:
            ck = checks(cfgs[i], full[i], trends, point_tol)
            if len(accepted) < args.n and all(v for k, v in ck.items() if k in required):
                accepted.append(obj.values(us[i]))
                accepted_checks.append(ck)
                accepted_values.append(full[i])
                bar.update(1)
        bar.set_postfix(drawn=drawn, screened=screened)
    bar.close()
    if not accepted:
        print(f"no candidate accepted in {drawn} draws", file=sys.stderr)
        return 1
    rate = len(accepted) / drawn
    spread = spread_of(accepted, base)
    what = ("round 3, the thesis reconstruction" if trends else
            "round 1, the frozen RL benchmark vehicle, for the controller study (issue 21)")
    doc = {
        "name": args.name, "base": base_name,
        "description": (
            f"{len(accepted)} plausible vehicles around {base_name} ({what}): "
            "drawn from the calibrated parameters' documented ranges weighted by the "
            "calibration's priors, each meeting every acceptance target "
            + ("of the cv set (the targets that hold unfitted in the cross-validation, the "
               "points within the tests' tolerance plus the modal-truncation error, the "
               "physical checks; the others reported under targets) "
               if args.acceptance == "cv" else "")
            + "(scripts/build_ensemble.py; docs/RECONSTRUCTION.md, 'Ensembles')."),
        "seed": args.seed,
        "acceptance": {"drawn": drawn, "accepted": len(accepted), "rate": round(rate, 6),
                       "passed_cheap_screen": screened},
        "targets": {"required": required, "not_met_by_base": not_met,
                    "point_tolerance_m_s2": ({k: round(v, 6) for k, v in point_tol.items()}
                                             if args.acceptance == "cv" else POINT_TOL),
                    "trend_intervals": {t.name: [t.lo, t.hi] for t in TRENDS} if trends else {}},
        "proposal": {"kind": "Laplace approximation of the calibration posterior at the base "
                             "(prior weight per unit of normalised range "
                             f"{cn.PRIOR_WEIGHT}), reflected into the ranges",
                     "scale": args.scale, "keys": list(keys),
                     "sd_fraction_of_range": {k: round(float(s), 6) for k, s in
                                              zip(keys, sd * args.scale, strict=True)}},
        "spread": spread,
        "members": [{k: round(float(v), 6) for k, v in m.items()} for m in accepted],
    }
    if args.acceptance == "cv":
        doc["targets"].update(_cv_report(base, reported, accepted_checks, accepted_values))
    import yaml

    path = ensemble_dir() / f"{args.name}.yaml"
    path.parent.mkdir(parents=True, exist_ok=True)
    text = ("# Written by scripts/build_ensemble.py; rebuild with\n"
            f"#   python scripts/build_ensemble.py --kind {args.kind} --name {args.name} "
            f"--n {args.n} --seed {args.seed}"
            + (f" --scale {args.scale}" if args.scale != 1.0 else "")
            + (f" --batch {args.batch}" if args.batch != 48 else "")
            + (f" --acceptance {args.acceptance}" if args.acceptance != "strict" else "")
            + "\n"
            + yaml.safe_dump(doc, sort_keys=False, width=100, allow_unicode=True))
    atomic_write_text(path, text)
    load_ensemble(path)  # strict round trip
    print(f"wrote {path}: {len(accepted)} accepted of {drawn} drawn ({100 * rate:.1f} %)",
          file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main())
