"""Behaviour cloning of the clairvoyant oracle on training roads (agents/imitation.py).

Loads oracle chunks (``scripts/oracle_training_data.py``; training seeds only), replays
them through the policy task's environment to record its observations, fits an SB3 PPO
``MlpPolicy`` (optionally a residual on a tuned classical law) and writes a policy
directory; then evaluates it, and the tuned classical laws named by ``--compare``, on the
VALIDATION roads (never the held-out ones) and stores the numbers in ``meta.json``.

``--information sensors`` trains a student on the truck's sensors (issue 21): the
version-1 sensor observation with the documented datasheet noise
(``ride_env_agents.evaluation.SENSORS``), drawn from each episode's generator as in every
evaluation. Oracle chunks computed on a fleet (``ride-env oracle-data --vehicles
fleet_train``: episode i on vehicle i mod 64, its ``options["vehicle"]``) are replayed on
each episode's own vehicle (``--vehicles fleet_train``; the replay's target metric is
checked against the chunk's), the base law designed on the nominal vehicle (the
rollout's design core) and fed the noisy observation. The student is then selected on
validation roads x ``--val-vehicles`` (default ``fleet_validation``; never held out).

Example::

    python scripts/train_imitation.py --task AllDampersPreview \\
        --data 'data/oracle_train/AllDampers_*.npz' --residual preview_iso_lqr --scale 2 \\
        --compare preview_iso_lqr --out runs/bc/AllDampersPreview_res

    python scripts/train_imitation.py --task SeatDamper --information sensors \
        --vehicles fleet_train --data 'data/oracle_fleet_train/SeatDamper_*.npz' \
        --residual adaptive_lqg_iso --estimate --force --alphas 0.25,0.5 \
        --compare adaptive_lqg_iso --out runs/bc/SeatDamper_sensors
"""

from __future__ import annotations

import argparse
import glob
import io
import json
import shlex
import sys
import time
from pathlib import Path

import numpy as np

from ride_env.envs.tasks import TASKS, make_task
from ride_env_agents.evaluation import (
    INFORMATION,
    cell_scenarios,
    cell_task,
    paired_change,
    rollout,
    summarize,
    vehicle_passive_spec,
)
from ride_env_agents.imitation import (
    build_model,
    fit_policy,
    load_oracle_chunks,
    record_observations,
    save_policy,
)
from ride_env_agents.policies import policy_spec
from ride_env_agents.train import TrainConfig, default_config_path, load_train_config
from ride_env_agents.tuning import load_tuned, make_spec


def _validation_task(task_name: str, information: str, vehicles: str | None):
    """The validation cell: validation roads, the sensors' noise (``sensors``), the
    validation fleet (``vehicles``, a fleet name; None: the nominal vehicle)."""
    task = cell_task(TASKS[task_name], information, "nominal")
    if vehicles:
        task = make_task(task, vehicles=vehicles)
    return task


def _validate(task, spec, episodes: int) -> tuple[dict, np.ndarray]:
    r = rollout(task, spec, cell_scenarios(episodes, task, roads="validation"))
    s = summarize(r.metrics)
    m = task.target_metric
    exc = {e: float(np.mean(r.metrics[f"{e}_exceedance"])) for e in r.elements}
    return ({"target_mean": s[m]["mean"], "target_ci": s[m]["ci"], "exceedance": exc,
             "max_exceedance": max(exc.values())}, np.asarray(r.metrics[m]))


def _alpha(text: str, n_act: int, ap: argparse.ArgumentParser) -> float | list[float]:
    """One --alphas entry: a number, or n_act numbers joined by ':' (one per damper)."""
    try:
        vals = [float(v) for v in text.split(":")]
    except ValueError:
        ap.error(f"--alphas entry {text!r}: a number or {n_act} numbers joined by ':'")
    if len(vals) == 1:
        return vals[0]
    if len(vals) != n_act:
        ap.error(f"--alphas entry {text!r}: {len(vals)} values, the task has {n_act} dampers")
    return vals


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--task", required=True, choices=list(TASKS))
    ap.add_argument("--data", nargs="+", required=True, help="oracle chunk files (globs)")
    ap.add_argument("--residual", default=None, help="base family (tuned parameters)")
    ap.add_argument("--scale", type=float, default=2.0, help="residual scale")
    ap.add_argument("--residual-params", default=None,
                    help="JSON: base parameters replacing some tuned ones (e.g. a larger "
                         "stroke weight, so that the clone has stroke to spend)")
    ap.add_argument("--severity", action="store_true",
                    help="residual on adaptive_iso_lqr: also observe its road-severity "
                         "estimate (ride_env_agents.residual)")
    ap.add_argument("--history", type=int, default=0,
                    help="residual: a frame stack of this many past observations")
    ap.add_argument("--history-stride", type=int, default=1,
                    help="control steps between the stacked observations")
    ap.add_argument("--estimate", action="store_true",
                    help="residual on an LQG (lqg_iso, adaptive_lqg_iso, fleet_lqg_iso): also "
                         "observe its Kalman-filter estimate (ride_env_agents.residual)")
    ap.add_argument("--information", default="full_state", choices=list(INFORMATION),
                    help="full_state: the -v1 model state, clean; sensors: the -v1 sensor "
                         "observation with the datasheet noise (module docstring)")
    ap.add_argument("--vehicles", default=None,
                    help="the fleet the oracle chunks were computed on (e.g. fleet_train; "
                         "needed when their episodes name a vehicle)")
    ap.add_argument("--val-vehicles", default=None,
                    help="the fleet of the validation (default: fleet_validation with "
                         "--vehicles, else the nominal vehicle)")
    ap.add_argument("--record-cache", default=None,
                    help="folder keeping the recorded observations (keyed by the data files, "
                         "the residual and the cell), so that refits skip the replay")
    ap.add_argument("--max-episodes", type=int, default=0,
                    help="use only the first N training episodes (0: all)")
    ap.add_argument("--net-arch", type=int, nargs="+", default=[256, 256])
    ap.add_argument("--epochs", type=int, default=40)
    ap.add_argument("--batch-size", type=int, default=1024)
    ap.add_argument("--lr", type=float, default=1e-3)
    ap.add_argument("--holdout-episodes", type=int, default=6)
    ap.add_argument("--compare", default="", help="comma-separated tuned families")
    ap.add_argument("--eval-episodes", type=int, default=30)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--force", action="store_true",
                    help="the force-feedback policy (ride_env_agents.imitation.force_policy_class)")
    ap.add_argument("--stroke-weight", type=float, default=0.0,
                    help="force policy: sample weight 1 + k (|stroke|/limit)^2")
    ap.add_argument("--end-stop-weight", type=float, default=0.0,
                    help="force policy: one-sided weight of a too-soft force near an end "
                         "stop moving outward (ride_env_agents.imitation.fit_policy)")
    ap.add_argument("--end-stop-from", type=float, default=0.7,
                    help="... beyond this fraction of the usable stroke")
    ap.add_argument("--alphas", default="1",
                    help="comma-separated alphas (share of the network's force) tried on "
                         "the validation roads; the best within --select-limit is kept; "
                         "an entry a1:a2:... gives one alpha per damper (task order)")
    ap.add_argument("--select-limit", type=float, default=0.004,
                    help="model selection: the largest validation exceedance allowed")
    ap.add_argument("--select-vs-base", action="store_true",
                    help="where the base law (--residual, also in --compare) is itself beyond "
                         "--select-limit on the validation cell, allow up to its exceedance")
    ap.add_argument("--unweighted", action="store_true",
                    help="plain command MSE instead of the force-weighted loss")
    ap.add_argument("--out", required=True)
    args = ap.parse_args(argv)
    import torch

    torch.set_num_threads(1)
    t_start = time.perf_counter()
    paths = sorted({p for g in args.data for p in glob.glob(g)})
    actions, scen = load_oracle_chunks(paths)
    if args.max_episodes:
        actions, scen = actions[:args.max_episodes], scen[:args.max_episodes]
    if any("vehicle" in o for _, o in scen) and not args.vehicles:
        ap.error("the chunks' episodes name vehicles of a fleet: give --vehicles (the "
                 "fleet of `ride-env oracle-data --vehicles`, e.g. fleet_train)")
    if args.vehicles and args.vehicles.startswith("fleet_") and "held_out" in args.vehicles:
        ap.error("--vehicles: never train on the held-out fleet")
    val_vehicles = args.val_vehicles or ("fleet_validation" if args.vehicles else None)
    if val_vehicles and "held_out" in val_vehicles:
        ap.error("--val-vehicles: never select on the held-out fleet")
    sensors = args.information == "sensors"
    print(f"{len(paths)} chunk files, {len(scen)} training episodes "
          f"(seeds {scen[0][0]}..{scen[-1][0]})", flush=True)
    tuned = load_tuned().get(args.task, {}).get("controllers", {})
    residual = None
    if args.residual:
        params = {**tuned[args.residual]["params"],
                  **json.loads(args.residual_params or "{}")}
        residual = {"family": args.residual, "params": params, "scale": args.scale}
        if args.severity:
            residual["severity"] = True
        if args.estimate:
            residual["estimate"] = True
        if args.history:
            residual["history"] = args.history
            if args.history_stride != 1:
                residual["history_stride"] = args.history_stride
    base_cfg = load_train_config(default_config_path(args.task))
    raw = base_cfg.to_dict()
    raw["env_kwargs"] = {**raw["env_kwargs"], "full_state": not sensors,
                         "observation_version": 1}
    raw["residual"] = residual
    raw.pop("constraint", None)
    raw["policy_kwargs"] = {**raw["policy_kwargs"], "net_arch": list(args.net_arch)}
    raw["seed"] = args.seed
    cfg = TrainConfig.from_dict(raw)
    task = cfg.make_task()
    # the replay: each episode's own (training) vehicle, the cell's noise
    rec_task = cell_task(task, args.information, "nominal")
    if args.vehicles:
        rec_task = make_task(rec_task, vehicles=args.vehicles)
    t0 = time.perf_counter()
    m = task.target_metric
    data = _record(args.record_cache, paths, rec_task, actions, scen, sensors, residual, m)
    rec_s = time.perf_counter() - t0
    replay_check = _check_replay(paths, scen, data.rollout.metrics[m])
    print(f"recorded {data.obs.shape} observations in {rec_s:.0f} s; oracle replay "
          f"{m} {np.mean(data.rollout.metrics[m]):.4f} (largest relative departure from "
          f"the chunks' {replay_check:.1e}), exceedance max "
          f"{np.max(data.rollout.metrics['exceedance']):.4f}", flush=True)
    model, vn = build_model(cfg, force=args.force)
    hist = fit_policy(model, vn, data.obs, data.actions, base=data.base,
                      weights=None if args.unweighted else data.weights,
                      scale=args.scale if residual else 1.0, epochs=args.epochs,
                      batch_size=args.batch_size, learning_rate=args.lr,
                      holdout_episodes=args.holdout_episodes, seed=args.seed, task=task,
                      stroke_weight=args.stroke_weight,
                      end_stop_weight=args.end_stop_weight,
                      end_stop_from=args.end_stop_from,
                      log=lambda s: print(s, flush=True))
    out = Path(args.out)
    meta = {"policy_class": "ForcePolicy" if args.force else cfg.policy,
            "command": "python " + " ".join(shlex.quote(a) for a in sys.argv),
            "data": paths, "episodes": len(scen), "record_s": rec_s,
            "information": args.information, "train_vehicles": args.vehicles,
            "validation_vehicles": val_vehicles, "replay_departure": replay_check,
            "fit": {"train_loss": hist.train_loss, "val_loss": hist.val_loss,
                    "wall_s": hist.wall_s, "best_epoch": hist.best_epoch},
            "date": time.strftime("%Y-%m-%d")}
    save_policy(out, model, vn, cfg, meta)
    train_wall = time.perf_counter() - t_start
    print(f"fit {hist.wall_s:.0f} s (best epoch {hist.best_epoch + 1}, train loss "
          f"{hist.train_loss[hist.best_epoch]:.4f}, held-back "
          f"{hist.val_loss[hist.best_epoch] if hist.val_loss else float('nan'):.4f}); "
          f"wrote {out}; "
          f"training wall clock {train_wall:.0f} s", flush=True)
    alphas = [_alpha(a, len(task.dampers), ap) for a in args.alphas.split(",")]
    if len(alphas) > 1 and not args.force:
        ap.error("--alphas needs --force (the force policy's alpha)")
    val_task = _validation_task(args.task, args.information, val_vehicles)
    # the comparison rows first: the selection may need the base law's exceedance
    compare = [(f, make_spec(f, tuned[f]["params"])) for f in args.compare.split(",") if f]
    if val_vehicles:
        compare.append(("passive", vehicle_passive_spec()))
    rows: dict[str, tuple[dict, np.ndarray]] = {}
    for fam, spec in compare:
        rows[fam] = _validate(val_task, spec, args.eval_episodes)
        print(f"validation {fam}: {m} {rows[fam][0]['target_mean']:.4f}, max exceedance "
              f"{rows[fam][0]['max_exceedance']:.4f}", flush=True)
    limit = args.select_limit
    if args.select_vs_base:
        if not residual or residual["family"] not in rows:
            ap.error("--select-vs-base needs --residual F and F in --compare")
        limit = max(limit, rows[residual["family"]][0]["max_exceedance"])
    tried = []
    for alpha in alphas:
        if args.force:
            with torch.no_grad():
                model.policy.alpha = torch.as_tensor(alpha, dtype=torch.float32)
            save_policy(out, model, vn, cfg)
        res, vals = _validate(val_task, policy_spec(out, "bc"), args.eval_episodes)
        res["alpha"] = alpha
        res["changes"] = {fam: paired_change(vals, v) for fam, (_, v) in rows.items()}
        tried.append((res, vals))
        print(f"validation bc (alpha {alpha}): {m} {res['target_mean']:.4f} ± "
              f"{res['target_ci']:.4f}, exceedance {res['exceedance']}; "
              + ", ".join(f"vs {f} {100 * c['mean']:+.2f} ± {100 * c['ci']:.2f} %"
                          for f, c in res["changes"].items()), flush=True)
    ok = [i for i, (r, _) in enumerate(tried) if r["max_exceedance"] <= limit]
    pick = (min(ok, key=lambda i: tried[i][0]["target_mean"]) if ok
            else min(range(len(tried)), key=lambda i: tried[i][0]["max_exceedance"]))
    res, vals = tried[pick]
    if args.force:
        with torch.no_grad():
            model.policy.alpha = torch.as_tensor(res["alpha"], dtype=torch.float32)
        save_policy(out, model, vn, cfg)
    meta["validation"] = {"bc": res, "alphas": [r for r, _ in tried],
                          "select_limit": limit,
                          "information": args.information, "vehicles": val_vehicles,
                          "roads": "validation", "episodes": args.eval_episodes}
    print(f"selected alpha {res['alpha']} (limit {limit:.4f}): {m} {res['target_mean']:.4f}, "
          f"max exceedance {res['max_exceedance']:.4f}", flush=True)
    for fam, (r2, v2) in rows.items():
        r2["bc_change"] = paired_change(vals, v2)
        meta["validation"][fam] = r2
    meta["training_wall_s"] = train_wall
    meta["selection_wall_s"] = time.perf_counter() - t_start - train_wall  # validation
    (out / "meta.json").write_text(json.dumps(meta, indent=1, default=float))
    return 0


def _record(cache: str | None, paths: list[str], task, actions: np.ndarray, scen: list,
            sensors: bool, residual: dict | None, metric: str):
    """:func:`record_observations`, kept in ``cache`` (an npz per key) when given."""
    import hashlib

    from ride_env_agents.imitation import ImitationData

    h = hashlib.sha256(np.ascontiguousarray(actions).tobytes())
    h.update(json.dumps([scen, task.name, task.vehicles, task.noise_model, task.sensor_noise,
                         task.sensor_latency_steps, sensors, residual], sort_keys=True,
                        default=str).encode())
    key = h.hexdigest()[:16]
    f = Path(cache) / f"record_{key}.npz" if cache else None
    if f is not None and f.is_file():
        with np.load(f, allow_pickle=False) as z:
            from ride_env_agents.evaluation import Rollout

            r = Rollout(scen, {metric: z["metric"], "exceedance": z["exceedance"]}, (), 0.0)
            return ImitationData(z["obs"], z["actions"], z["base"] if z["base"].size else None,
                                 z["weights"], r)
    data = record_observations(task, actions, scen, full_state=not sensors,
                               observation_version=1, residual=residual)
    if f is not None:
        from ride_env._io import atomic_write_bytes

        buf = io.BytesIO()
        np.savez(buf, obs=data.obs, actions=data.actions, weights=data.weights,
                 base=data.base if data.base is not None else np.zeros(0, np.float32),
                 metric=data.rollout.metrics[metric],
                 exceedance=data.rollout.metrics["exceedance"])
        f.parent.mkdir(parents=True, exist_ok=True)
        atomic_write_bytes(f, buf.getvalue())
    return data


def _check_replay(paths: list[str], scen: list, replayed: np.ndarray) -> float:
    """The largest relative departure of the replayed target metric from the one each
    chunk recorded (``oracle``): the replay ran on the oracle's vehicles and roads."""
    stored: dict[int, float] = {}
    for p in paths:
        with np.load(p, allow_pickle=False) as z:
            if "oracle" in z:
                stored.update(zip((int(s) for s in z["seeds"]),
                                  np.asarray(z["oracle"], dtype=float).tolist(), strict=True))
    dev = [abs(float(v) / stored[s] - 1.0) for (s, _), v in zip(scen, replayed, strict=True)
           if s in stored]
    worst = max(dev) if dev else 0.0
    if worst > 1e-3:
        raise SystemExit(f"the replay departs from the oracle chunks by {worst:.2e} (relative "
                         "target metric): wrong --vehicles, or the chunks are of another task")
    return worst


if __name__ == "__main__":
    raise SystemExit(main())
