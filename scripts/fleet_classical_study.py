"""Issue 21: the classical laws on vehicles they were not designed on, from the sensors.

Sub-commands:

* ``diagnose``: why the full-state ISO LQR breaks when the fifth-wheel station and the
  frame CG move: the gain's size along the penalty-spring directions, with and without the
  static condensation, and the phantom penalty-spring deflection the nominal model reads
  in a state of a moved vehicle.
* ``stations``: the adaptive ISO LQR designed on the nominal on the corners of the
  fifth-wheel × frame-CG ranges, before and after the condensation.
* ``loss``: where the sensor laws lose on the training fleet (a ladder from the full-state
  law to the tuned LQGs: the noise per channel, the filter's stroke rate, the design
  vehicle, the stroke rule).
* ``tune``: a small search of one sensor family's parameters on the training fleet
  (``fleet_train``) and validation roads, the sensors with the documented noise, the stroke
  rule with the tuning margin (0.4 %); ``--refine`` searches finer around an earlier best.
* ``frontier``: single changes around the tuned fleet LQG (usage-schedule power and window,
  ρ, stroke weight, w_x, severity gain and window, road pole) on the tuning's cell
  (training fleet, validation roads): where each lands on the comfort-stroke trade-off.
* ``record``: the searches' best parameters into ``configs/baselines/tuned.yaml``.
* ``evaluate``: every law (designed on the nominal ``benchmark_v1`` vehicle: the rollout's
  design core) on the held-out roads and the held-out fleet (or the nominal vehicle), the
  full-state rows clean, the sensor rows with the documented noise, paired by episode
  against each vehicle's own passive dampers. Writes a JSON next to the printed table.

Usage::

    python scripts/fleet_classical_study.py diagnose
    python scripts/fleet_classical_study.py tune --task SeatDamper --family adaptive_lqg_iso \
        --out docs/benchmark/issue21
    python scripts/fleet_classical_study.py record
    python scripts/fleet_classical_study.py evaluate --task SeatDamper --vehicles fleet \
        --out docs/benchmark/issue21
"""

from __future__ import annotations

import argparse
import contextlib
import json
import time
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import numpy as np

from ride_env.envs.core import RideBatch
from ride_env.envs.scenarios import validation_scenarios
from ride_env.envs.tasks import make_task
from ride_env_agents.evaluation import (
    ControllerSpec,
    cell_scenarios,
    cell_task,
    paired_change,
    rollout,
    vehicle_passive_spec,
)
from ride_env_agents.iso_lqr import AdaptiveISOLQR, penalty_elements
from ride_env_agents.tuning import FLEET_FAMILIES, SENSOR_FAMILIES, load_tuned, make_spec


def family_full_state(family: str) -> bool:
    """Whether a fleet-tuned family reads the full state (else the sensors)."""
    return family not in SENSOR_FAMILIES


def _rows(task_name: str) -> dict[str, tuple[str, ControllerSpec]]:
    """Row label -> (information level, spec); every spec designs on the core it is given
    (the nominal design core on a fleet)."""
    tuned = load_tuned()[task_name]["controllers"]
    p_iso = tuned["adaptive_iso_lqr"]["params"]
    full = {"full_state": True, "observation_version": 1}
    rows: dict[str, tuple[str, ControllerSpec]] = {
        "passive (each vehicle's own)": ("sensors", vehicle_passive_spec()),
        "best constant damping": ("sensors", make_spec("passive_best",
                                                       tuned["passive_best"]["params"])),
        "adaptive ISO LQR, full state, before the fix": ("full_state", ControllerSpec(
            "adaptive_iso_lqr (no condensation)",
            lambda core: AdaptiveISOLQR(core, **p_iso, slow_state=False), **full)),
        "clipped ISO LQR, full state (condensed)": ("full_state", make_spec(
            "clipped_iso_lqr", tuned["clipped_iso_lqr"]["params"])),
        "adaptive ISO LQR, full state (condensed)": ("full_state", make_spec(
            "adaptive_iso_lqr", p_iso)),
    }
    if "fleet_iso_lqr" in tuned:
        rows["adaptive ISO LQR, full state (condensed, fleet-tuned)"] = ("full_state", make_spec(
            "fleet_iso_lqr", tuned["fleet_iso_lqr"]["params"]))
    for fam in ("skyhook_sensor", "lqg_iso", "adaptive_lqg_iso", "fleet_lqg_iso",
                "receding_lqg_iso"):
        params = tuned.get(fam, {}).get("params")
        if fam in ("fleet_lqg_iso", "receding_lqg_iso") and params is None:
            continue
        rows[f"{fam}, sensors" + ("" if params else " (defaults)")] = (
            "sensors", make_spec(fam, params))
    return rows


def evaluate(args: argparse.Namespace) -> dict[str, Any]:
    """Every row on the held-out roads and the cell's vehicles (``--vehicles``), paired by
    episode against each vehicle's own passive dampers."""
    base = make_task(args.task)
    rows = _rows(args.task)
    t0 = time.time()
    res: dict[str, Any] = {}
    scen = None
    for label, (info, spec) in rows.items():
        task = cell_task(base, info, args.vehicles, split="held_out")
        scen = (cell_scenarios(args.episodes, task, roads=args.roads, held_out_set=args.set)
                if scen is None else scen)
        r = rollout(task, spec, scen)
        res[label] = r.metrics
        print(f"{label}: {time.time() - t0:.0f} s", flush=True)
    ref = res["passive (each vehicle's own)"][base.target_metric]
    els = [d.element for d in base.dampers]
    table = {}
    for label, m in res.items():
        ch = paired_change(m[base.target_metric], ref)
        exc = max(float(np.mean(m[f"{e}_exceedance"])) for e in els)
        table[label] = {"information": rows[label][0], "mean": float(np.mean(
            m[base.target_metric])), "vs_passive": ch["mean"], "ci": ch["ci"],
            "max_exceedance": exc, "within_stroke_rule": bool(exc <= 0.005)}
    out = {"task": args.task, "target_metric": base.target_metric, "vehicles": args.vehicles,
           "held_out_set": args.set,
           "episodes": args.episodes, "roads": args.roads, "sensors": "datasheet noise "
           "(ride_env_agents.evaluation.SENSORS)", "rows": table,
           "command": f"python scripts/fleet_classical_study.py evaluate --task {args.task} "
                      f"--vehicles {args.vehicles} --episodes {args.episodes} "
                      f"--roads {args.roads}" + (f" --set {args.set}" if args.set != 1 else ""),
           "wall_clock_s": round(time.time() - t0, 1)}
    print(f"| {args.task} ({base.target_metric}), {args.vehicles} | information | mean | "
          "vs passive | max exceedance |")
    print("|---|---|---|---|---|")
    for label, r in table.items():
        print(f"| {label} | {r['information']} | {r['mean']:.4f} | {100 * r['vs_passive']:+.1f} "
              f"± {100 * r['ci']:.1f} % | {100 * r['max_exceedance']:.2f} % |")
    if args.out:
        _write_json(Path(args.out) / (f"{args.task}_{args.vehicles}_{args.roads}"
                                      + (f"_set{args.set}" if args.set != 1 else "") + ".json"),
                    out)
    return out


def diagnose(args: argparse.Namespace) -> None:
    p = load_tuned()["SeatDamper"]["controllers"]["adaptive_iso_lqr"]["params"]
    t = make_task("SeatDamper", full_state=True, observation_version=1)
    nom = RideBatch(t, 1)
    rigid = penalty_elements(nom.model)
    print("rigid joints (penalty springs):", rigid)
    a = AdaptiveISOLQR(nom, **p, slow_state=False)
    b = AdaptiveISOLQR(nom, **p, slow_state=True)
    for lab, c in (("full design", a), ("condensed (slow_state)", b)):
        K = c.gain[0, 0, 0, :15]  # loaded, lowest stroke weight, displacement block (N/m)
        G = np.stack([nom.model.elements[e].g[0] for e in rigid])
        Q, _ = np.linalg.qr(G.T)  # orthonormal basis of the penalty directions in X
        along = np.abs(K @ Q).max()
        rest = np.abs(K - (K @ Q) @ Q.T).max()
        print(f"{lab}: |K·g_r/|g_r|| up to {along:.3g} N/m along the penalty directions, "
              f"{rest:.3g} N/m on the rest")
    # the phantom deflection: a state of a moved vehicle read through the nominal g_r
    moved = make_task(t, overrides=(("geometry.b_fw_m", 5.2), ("geometry.a1_m", 3.0)))
    core = RideBatch(moved, 4)
    scen = validation_scenarios(4, t)
    rngs = [np.random.default_rng(s) for s, _ in scen]
    core.reset(list(range(4)), rngs, [o for _, o in scen])
    pa = np.stack([core.passive_action(s["trailer_load"]) for s in core.scenario])
    phantom, true = [], []
    for _ in range(500):
        core.step(pa, rngs)
        X = core.sim.state[:, :15]
        ci = core.config_index  # each member's own load (nominal: the same load)
        phantom.append([np.einsum("nj,nj->n", X, nom.model.elements[e].g[ci % 2])
                        for e in rigid])
        true.append([np.einsum("nj,nj->n", X, core.model.elements[e].g[ci]) for e in rigid])
    ph = np.sqrt((np.array(phantom) ** 2).mean(axis=(0, 2)))
    tr = np.sqrt((np.array(true) ** 2).mean(axis=(0, 2)))
    for e, x, y in zip(rigid, ph, tr, strict=True):
        print(f"{e}: RMS deflection read through the nominal g {x * 1e3:.3f} mm "
              f"(the moved vehicle's own {y * 1e3:.2e} mm), i.e. "
              f"{x * nom.model.elements[e].k_N_per_m[0]:.3g} N of phantom spring force")


TUNING_LIMIT = 0.004  # ride_env_agents.tuning.TUNING_EXCEEDANCE_LIMIT: a margin below 0.5 %


def _grid_candidates(family: str, task_name: str) -> tuple[dict[str, Any], list[dict[str, Any]],
                                                          list[tuple[str, list[Any]]]]:
    """(start parameters, joint start grid, coordinates) of the small fleet search."""
    tuned = load_tuned()[task_name]["controllers"]
    if family in ("lqg_iso", "adaptive_lqg_iso"):
        src = "adaptive_iso_lqr" if family.startswith("adaptive") else "clipped_iso_lqr"
        start = dict(tuned[src]["params"])
        start["model_noise_m_s"] = 3e-3
        q0 = np.asarray(start["q_stroke"], float)
        if family.startswith("adaptive"):
            # the stroke rule cuts (q_stroke, q_stroke_gain, end stop) diagonally: a joint grid
            grid = [{**start, "q_stroke": (q0 * f).tolist(), "q_stroke_gain": g, "end_stop": e}
                    for f in (1.0, 2.0) for g in (0.3, 1.0) for e in (0.6, 0.8)]
        else:
            grid = [{**start, "q_stroke": (q0 * f).tolist(), "end_stop": e}
                    for f in (1.0, 2.0, 3.0) for e in (0.6, 0.8)]
        coords: list[tuple[str, list[Any]]] = [("end_stop", [0.0, 0.5, 0.7, 0.9]),
                                               ("model_noise_m_s", [1e-3, 1e-2])]
        return start, grid, coords
    if family == "fleet_lqg_iso":
        # the fleet LQG (issue 21, part 3): from the nominal ISO weights, designed on the
        # training fleet's centre, the filter's stroke rate, the stroke weight scheduled on
        # the measured stroke usage (1 + g ū⁶); the two ablations are single coordinates
        start = {**tuned["adaptive_iso_lqr"]["params"], "model_noise_m_s": 3e-3,
                 "usage_gain": 1500.0, "usage_power": 3.0}
        grid = [{**start, "usage_gain": g, "q_stroke_gain": qg}
                for g in (1000.0, 1500.0, 2500.0) for qg in (0.1, 0.3)]
        coords = [("rate_source", ["measured"]), ("design_vehicle", ["nominal"]),
                  ("model_noise_m_s", [1e-2]), ("noise_floor", [0.02]),
                  ("rate_pole_hz", [2.0, 10.0]), ("usage_tau_s", [1.0, 4.0])]
        return start, grid, coords
    if family == "receding_lqg_iso":
        # the receding-horizon LQG (ride_env_agents.receding): the tuned fleet LQG's
        # estimate and schedules; planning under the constraint spends less stroke at the
        # same weights, so the joint grid lowers the stroke weight and moves the schedule
        start = {**tuned["fleet_lqg_iso"]["params"], "horizon_steps": 8}
        q0 = np.asarray(start["q_stroke"], float)
        g0 = float(start["usage_gain"])
        # (the filter's model-error allowance interacts with the lower stroke weight: a
        # first pass without it in the grid ended at 0.6544 at 0.39 %)
        grid = [{**start, "q_stroke": (q0 * f).tolist(), "usage_gain": g0 * gf,
                 "model_noise_m_s": mn}
                for f in (0.32, 0.4, 0.5) for gf in (1.6, 1.76) for mn in (3e-3, 1e-2)]
        coords = [("model_noise_m_s", [7e-3, 1.4e-2]), ("horizon_steps", [6, 10]),
                  ("usage_gain", [g0 * 1.5, g0 * 1.9])]
        return start, grid, coords
    if family == "fleet_iso_lqr":
        # the full-state adaptive ISO LQR's stroke weights on the training fleet
        start = dict(tuned["adaptive_iso_lqr"]["params"])
        q0 = np.asarray(start["q_stroke"], float)
        grid = [{**start, "q_stroke": (q0 * f).tolist(), "q_stroke_gain": g}
                for f in (1.0, 1.5, 2.0) for g in (0.5, 1.0, 2.0)]
        return start, grid, [("rho", [start["rho"] * 3, start["rho"] * 10]),
                             ("q_stroke_gain", [0.7, 1.4])]
    if family == "skyhook_sensor":
        h = tuned["hybrid"]["params"]
        start = {"alpha": h["alpha"], "c_h_N_s_per_m": list(h["c_h_N_s_per_m"]),
                 "integrator_hz": 0.3, "end_stop": 0.7}
        c0 = np.asarray(start["c_h_N_s_per_m"], float)
        grid = [{**start, "c_h_N_s_per_m": (c0 * f).tolist(), "integrator_hz": fi}
                for f in (0.5, 1.0, 2.0) for fi in (0.1, 0.3, 1.0)]
        return start, grid, [("end_stop", [0.0, 0.5, 0.6, 0.8, 0.9]),
                             ("alpha", [0.75, 0.9, 1.0])]
    raise ValueError(f"no fleet search for family {family!r}")


def tune(args: argparse.Namespace) -> dict[str, Any]:
    """A small search of one family on the **training fleet** (``fleet_train``) and
    validation roads, the sensors with the documented noise; feasible when every damper is
    beyond its usable stroke at most 0.4 % of the time over the episodes."""
    info = "full_state" if family_full_state(args.family) else "sensors"
    task = cell_task(args.task, info, "fleet", split="train")
    scen = cell_scenarios(args.episodes, task, roads="validation")
    ref = rollout(task, vehicle_passive_spec(), scen).metrics[task.target_metric]
    els = [d.element for d in task.dampers]
    cache: dict[str, dict[str, Any]] = {}
    t0 = time.time()

    def score(p: dict[str, Any]) -> dict[str, Any]:
        key = json.dumps(p, sort_keys=True)
        if key not in cache:
            try:
                m = rollout(task, make_spec(args.family, p), scen).metrics
                exc = max(float(np.mean(m[f"{e}_exceedance"])) for e in els)
                ratio = float(np.mean(m[task.target_metric] / ref))
                obj = (ratio if exc <= TUNING_LIMIT
                       else 1.0 + ratio + (exc - TUNING_LIMIT) / TUNING_LIMIT)
            except ValueError as exc_:
                ratio, exc, obj = float("nan"), float("nan"), float("inf")
                print(f"  {exc_}")
            cache[key] = {"params": p, "objective": obj, "ratio_to_passive": ratio,
                          "exceedance": exc}
            print(f"{args.family}: {obj:.4f} (ratio {ratio:.4f}, exceedance {exc:.4f}) {p} "
                  f"{time.time() - t0:.0f} s", flush=True)
        return cache[key]

    start, grid, coords = _grid_candidates(args.family, args.task)
    if args.refine:  # a finer pass from an earlier search's best (its JSON)
        prev = json.loads(Path(args.refine).read_text())
        start, grid = prev["params"], []
        if "usage_gain" in start:
            g = float(start["usage_gain"])
            coords = [("usage_gain", [g * f for f in (0.6, 0.8, 1.25, 1.5)])]
        elif "q_stroke" in start:
            q = np.asarray(start["q_stroke"], float)
            coords = [("q_stroke", [(q * f).tolist() for f in (0.6, 0.7, 0.8, 0.9)])]
        else:
            c = np.asarray(start["c_h_N_s_per_m"], float)
            coords = [("c_h_N_s_per_m", [(c * f).tolist() for f in (0.7, 0.85, 1.2, 1.4)])]
        for k in ("evaluations",):
            prev.pop(k, None)
    best = score(start)
    for p in grid:
        c = score(p)
        if c["objective"] < best["objective"] - 1e-9:
            best = c
    for name, values in coords:
        for v in values:
            c = score({**best["params"], name: v})
            if c["objective"] < best["objective"] - 1e-9:
                best = c
    # the same margin on vehicles and roads the search did not see: the validation fleet on
    # the next validation roads; the best training candidates in order until one keeps it
    # (the stroke rule is decided by a few harsh episodes, so one fleet's margin is thin)
    vtask = cell_task(args.task, info, "fleet", split="validation")
    vscen = cell_scenarios(args.episodes, vtask, roads="validation", offset=args.episodes)
    vref = rollout(vtask, vehicle_passive_spec(), vscen).metrics[vtask.target_metric]
    checks = []
    ranked = sorted((c for c in cache.values() if c["objective"] < 1.0),
                    key=lambda c: c["objective"])
    for cand in ranked[:args.checks]:
        vm = rollout(vtask, make_spec(args.family, cand["params"]), vscen).metrics
        check = {"fleet": "fleet_validation", "seeds": [sd for sd, _ in vscen],
                 "params": cand["params"], "objective": cand["objective"],
                 "ratio_to_passive": float(np.mean(vm[vtask.target_metric] / vref)),
                 "exceedance": max(float(np.mean(vm[f"{e}_exceedance"])) for e in els)}
        checks.append(check)
        print(f"check on fleet_validation: ratio {check['ratio_to_passive']:.4f}, exceedance "
              f"{check['exceedance']:.4f} {cand['params']}", flush=True)
        if check["exceedance"] <= TUNING_LIMIT:
            best = cand
            break
    check = next((c for c in checks if c["params"] == best["params"]), None)
    out = {**best, "exceedance_limit": TUNING_LIMIT, "evaluations": len(cache),
           "validation_check": check, "validation_checks": checks,
           "candidates": list(cache.values()),
           "fleet": "fleet_train", "episodes": len(ref), "seeds": [sd for sd, _ in scen],
           "sensor_noise": ("none (full state)" if info == "full_state"
                            else "datasheet (ride_env_agents.evaluation.SENSORS)"),
           "command": f"python scripts/fleet_classical_study.py tune --task {args.task} "
                      f"--family {args.family} --episodes {args.episodes}"
                      + (f" --refine {args.refine}" if args.refine else ""),
           "wall_clock_s": round(time.time() - t0, 1)}
    if args.out:
        refined = "_refined" if args.refine else ""
        _write_json(Path(args.out) / f"tune_{args.task}_{args.family}{refined}.json", out)
    return out



def _write_json(path: Path, obj: object) -> None:
    """``obj`` as JSON (indent 1) at ``path``, written atomically (folders created)."""
    from ride_env._io import atomic_write_text

    path.parent.mkdir(parents=True, exist_ok=True)
    atomic_write_text(path, json.dumps(obj, indent=1))

def record(args: argparse.Namespace) -> None:
    """Write the fleet searches' best parameters (``tune_<task>_<family>[_refined].json``
    in ``--from``) into ``configs/baselines/tuned.yaml`` (those families' entries only)."""
    import yaml

    from ride_env._io import atomic_write_text, to_jsonable
    from ride_env_agents.tuning import default_tuned_path

    path = Path(args.tuned) if args.tuned else default_tuned_path()
    doc = yaml.safe_load(path.read_text())
    src = Path(args.source)
    done = []
    for task in args.tasks:
        for fam in args.families:
            cands = [src / f"tune_{task}_{fam}_refined.json", src / f"tune_{task}_{fam}.json"]
            found = [json.loads(c.read_text()) for c in cands if c.exists()]
            if not found:
                continue
            best = min(found, key=lambda r: r["objective"])
            entry = {k: best[k] for k in ("params", "objective", "ratio_to_passive",
                                          "exceedance", "exceedance_limit")}
            entry["evaluations"] = sum(r["evaluations"] for r in found)
            entry["tuned_on"] = {"vehicles": best["fleet"], "roads": "validation",
                                 "seeds": best["seeds"], "sensor_noise": best["sensor_noise"],
                                 "commands": [r["command"] for r in found]}
            if best.get("validation_check"):
                entry["validation_check"] = {k: best["validation_check"][k] for k in (
                    "fleet", "seeds", "ratio_to_passive", "exceedance")}
            doc["tasks"][task]["controllers"][fam] = entry
            done.append(f"{task}/{fam}")
    gb = doc.get("generated_by", [])
    gb = gb if isinstance(gb, list) else [gb]
    gb.append("python scripts/fleet_classical_study.py tune ... then record (issue 21: the "
              f"fleet-tuned families {', '.join(done)} on training vehicles and validation roads)")
    doc["generated_by"] = gb
    atomic_write_text(path, yaml.safe_dump(to_jsonable(doc), sort_keys=False, width=100))
    print("recorded", ", ".join(done))


@contextlib.contextmanager
def _only_channel(channel: str | None) -> Iterator[None]:
    """The datasheet noise on one sensor channel only (the others' σ set to 0) while the
    rollouts (their cores and the filter's design) are built; None: every channel."""
    from ride_env.envs import sensors

    saved = dict(sensors.SENSOR_NOISE)
    try:
        if channel is not None:
            for k, (v, unit) in saved.items():
                sensors.SENSOR_NOISE[k] = (v if k == channel else 0.0, unit)
        yield
    finally:
        sensors.SENSOR_NOISE.clear()
        sensors.SENSOR_NOISE.update(saved)


def loss(args: argparse.Namespace) -> dict[str, Any]:
    """Where the sensor laws lose against the full-state law on the **training** fleet and
    validation roads (never the held-out vehicles): a ladder from the full-state adaptive
    ISO LQR (nominal weights) to the LQG with the same weights, without and with the sensor
    noise (all channels, then one channel at a time), with the filter's stroke rate, on the
    training fleet's centre, and the tuned laws (their stroke rule)."""
    from ride_env.envs.sensors import SENSOR_NOISE

    tuned = load_tuned()[args.task]["controllers"]
    iso = dict(tuned["adaptive_iso_lqr"]["params"])
    lqg = {**iso, "model_noise_m_s": 3e-3}
    sens = cell_task(args.task, "sensors", "fleet", split="train")
    clean = cell_task(args.task, "full_state", "fleet", split="train")
    quiet = make_task(sens, sensor_noise=0.0)
    scen = cell_scenarios(args.episodes, sens, roads="validation")
    ladder: list[tuple[str, Any, str, dict[str, Any], str | None]] = [
        ("adaptive ISO LQR, full state, nominal weights", clean, "adaptive_iso_lqr", iso, None),
        ("LQG, the same weights, no sensor noise", quiet, "adaptive_lqg_iso", lqg, None),
        ("+ the datasheet noise", sens, "adaptive_lqg_iso", lqg, None)]
    ladder += [(f"  noise on {ch} only", sens, "adaptive_lqg_iso", lqg, ch) for ch in SENSOR_NOISE]
    ladder += [
        ("+ the filter's stroke rate", sens, "adaptive_lqg_iso",
         {**lqg, "rate_source": "estimate"}, None),
        ("+ designed on the training fleet's centre", sens, "adaptive_lqg_iso",
         {**lqg, "rate_source": "estimate", "design_vehicle": "fleet_train_mean"}, None)]
    for fam, lab, t in (("adaptive_lqg_iso", "adaptive_lqg_iso (tuned, before)", sens),
                        ("fleet_lqg_iso", "fleet_lqg_iso (tuned)", sens),
                        ("fleet_iso_lqr", "adaptive ISO LQR, full state, fleet-tuned", clean)):
        if fam in tuned:
            ladder.append((lab, t, fam, tuned[fam]["params"], None))
    ref = rollout(sens, vehicle_passive_spec(), scen).metrics[sens.target_metric]
    els = [d.element for d in sens.dampers]
    rows = {}
    print(f"| {args.task}, fleet_train, {args.episodes} validation episodes | vs passive | "
          "max exceedance |\n|---|---|---|")
    for label, t, fam, p, ch in ladder:
        with _only_channel(ch):
            m = rollout(t, make_spec(fam, p), scen).metrics
        ch_ = paired_change(m[t.target_metric], ref)
        exc = max(float(np.mean(m[f"{e}_exceedance"])) for e in els)
        rows[label] = {"family": fam, "params": p, "vs_passive": ch_["mean"], "ci": ch_["ci"],
                       "max_exceedance": exc}
        print(f"| {label} | {100 * ch_['mean']:+.1f} ± {100 * ch_['ci']:.1f} % | "
              f"{100 * exc:.2f} % |", flush=True)
    out = {"task": args.task, "vehicles": "fleet_train", "roads": "validation",
           "episodes": args.episodes, "seeds": [sd for sd, _ in scen], "rows": rows,
           "command": f"python scripts/fleet_classical_study.py loss --task {args.task} "
                      f"--episodes {args.episodes}"}
    if args.out:
        _write_json(Path(args.out) / f"loss_{args.task}.json", out)
    return out


#: The changes ``frontier`` makes to the tuned ``fleet_lqg_iso`` parameters, one at a time
#: (``q_stroke_factor``: every damper's tuned stroke weight times the factor).
FRONTIER_CHANGES: tuple[dict[str, Any], ...] = (
    {},
    *({"usage_power": 4.0, "usage_gain": g} for g in (1e4, 2.5e4, 6e4)),
    *({"usage_power": 2.0, "usage_gain": g} for g in (250.0, 600.0)),
    *({"rho": r} for r in (3e-4, 5e-4)),
    *({"q_stroke_factor": 0.6, "usage_gain": g} for g in (2500.0, 5000.0)),
    {"w_x": 0.5}, {"w_x": 0.0}, {"usage_tau_s": 3.0}, {"severity_tau_s": 4.0},
    {"q_stroke_gain": 0.05}, {"road_pole_hz": 0.05},
)


def frontier(args: argparse.Namespace) -> dict[str, Any]:
    """Each of :data:`FRONTIER_CHANGES` applied alone to the tuned ``fleet_lqg_iso`` of the
    task, on the tuning's cell (``fleet_train``, validation roads, the datasheet noise):
    mean ratio to each vehicle's passive and the worst damper's exceedance."""
    task = cell_task(args.task, "sensors", "fleet", split="train")
    scen = cell_scenarios(args.episodes, task, roads="validation")
    pm = rollout(task, vehicle_passive_spec(), scen).metrics
    ref = pm[task.target_metric]
    tuned = dict(load_tuned()[args.task]["controllers"]["fleet_lqg_iso"]["params"])
    els = [d.element for d in task.dampers]
    # the episodes on which passive itself leaves the usable stroke (the harsh ones)
    passive_exc = np.max([pm[f"{e}_exceedance"] for e in els], axis=0)
    harsh = passive_exc > 0.0
    rows = []
    for change in FRONTIER_CHANGES:
        p = {**tuned, **change}
        if "q_stroke_factor" in p:
            p["q_stroke"] = (np.asarray(tuned["q_stroke"], float)
                             * p.pop("q_stroke_factor")).tolist()
        m = rollout(task, make_spec("fleet_lqg_iso", p), scen).metrics
        r = m[task.target_metric] / ref
        e = np.max([m[f"{d}_exceedance"] for d in els], axis=0)
        row = {"change": change, "ratio_to_passive": float(np.mean(r)),
               "exceedance": max(float(np.mean(m[f"{d}_exceedance"])) for d in els),
               "harsh_episodes": int(harsh.sum()),
               "ratio_harsh": float(np.mean(r[harsh])) if harsh.any() else None,
               "ratio_other": float(np.mean(r[~harsh])) if (~harsh).any() else None,
               "exceedance_share_harsh": float(e[harsh].sum() / len(e)),
               "passive_exceedance_harsh": [float(x) for x in passive_exc[harsh]],
               "exceedance_harsh": [float(x) for x in e[harsh]]}
        rows.append(row)
        print(f"{row['ratio_to_passive']:.4f} at {100 * row['exceedance']:.2f} % {change}",
              flush=True)
    out = {"task": args.task, "tuned": tuned, "fleet": "fleet_train", "episodes": len(ref),
           "rows": rows, "exceedance_limit": TUNING_LIMIT,
           "command": f"python scripts/fleet_classical_study.py frontier --task {args.task} "
                      f"--episodes {args.episodes}"}
    if args.out:
        _write_json(Path(args.out) / f"frontier_{args.task}_fleet_lqg_iso.json", out)
    return out


def stations(args: argparse.Namespace) -> None:
    """The adaptive ISO LQR designed on the nominal, on the corners of the b_fw × a1
    ranges (validation roads), with and without the condensation, vs passive."""
    p = load_tuned()["SeatDamper"]["controllers"]["adaptive_iso_lqr"]["params"]
    nom = RideBatch(make_task("SeatDamper", observation_version=1, full_state=True), 1)
    scen = validation_scenarios(args.episodes, make_task("SeatDamper"))
    print("| b_fw_m | a1_m | passive a_wz | before the fix | condensed | exceedance before / "
          "after |")
    print("|---|---|---|---|---|---|")
    for bfw, a1 in ((5.45, 3.4), (5.2, 3.0), (5.7, 3.9), (5.2, 3.9), (5.7, 3.0)):
        t = make_task("SeatDamper", overrides=(("geometry.b_fw_m", bfw), ("geometry.a1_m", a1)))
        pas = rollout(t, make_spec("passive"), scen).metrics["a_wz_m_s2"]
        cells = []
        for slow in (False, True):
            spec = ControllerSpec("x", lambda core, s=slow: AdaptiveISOLQR(nom, **p,
                                                                           slow_state=s),
                                  full_state=True, observation_version=1)
            m = rollout(t, spec, scen).metrics
            cells.append((m["a_wz_m_s2"].mean(), paired_change(m["a_wz_m_s2"], pas)["mean"],
                          m["seat_exceedance"].mean()))
        print(f"| {bfw} | {a1} | {pas.mean():.3f} | {cells[0][0]:.3f} ({100 * cells[0][1]:+.1f} %)"
              f" | {cells[1][0]:.3f} ({100 * cells[1][1]:+.1f} %) | {100 * cells[0][2]:.2f} % / "
              f"{100 * cells[1][2]:.2f} % |", flush=True)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    sub = ap.add_subparsers(dest="cmd", required=True)
    sub.add_parser("diagnose")
    lo = sub.add_parser("loss")
    lo.add_argument("--task", default="SeatDamper")
    lo.add_argument("--episodes", type=int, default=30)
    lo.add_argument("--out", default="")
    st = sub.add_parser("stations")
    st.add_argument("--episodes", type=int, default=12)
    ev = sub.add_parser("evaluate")
    ev.add_argument("--task", default="SeatDamper")
    ev.add_argument("--vehicles", choices=("nominal", "fleet"), default="fleet")
    ev.add_argument("--episodes", type=int, default=30)
    ev.add_argument("--roads", choices=("validation", "held_out"), default="held_out")
    ev.add_argument("--set", type=int, default=1, choices=(1, 2),
                    help="the held-out road set (2: the second held-out set)")
    ev.add_argument("--out", default="")
    tu = sub.add_parser("tune")
    tu.add_argument("--task", default="SeatDamper")
    tu.add_argument("--family", default="adaptive_lqg_iso")
    tu.add_argument("--episodes", type=int, default=30)
    tu.add_argument("--refine", default="",
                    help="a tune JSON: search finer around its best instead")
    tu.add_argument("--checks", type=int, default=4,
                    help="training candidates checked on the validation fleet, best first")
    tu.add_argument("--out", default="")
    fr = sub.add_parser("frontier")
    fr.add_argument("--task", default="SeatDamper")
    fr.add_argument("--episodes", type=int, default=60)
    fr.add_argument("--out", default="")
    rc = sub.add_parser("record")
    rc.add_argument("--tasks", nargs="+", default=["SeatDamper", "AllDampers"])
    rc.add_argument("--source", default="docs/benchmark/issue21")
    rc.add_argument("--tuned", default="")
    rc.add_argument("--families", nargs="+", default=list(FLEET_FAMILIES),
                    choices=FLEET_FAMILIES)
    args = ap.parse_args()
    if args.cmd == "record":
        record(args)
    elif args.cmd == "stations":
        stations(args)
    elif args.cmd == "diagnose":
        diagnose(args)
    elif args.cmd == "loss":
        loss(args)
    elif args.cmd == "tune":
        tune(args)
    elif args.cmd == "frontier":
        frontier(args)
    else:
        evaluate(args)


if __name__ == "__main__":
    main()
