"""Behaviour cloning of the clairvoyant oracle on training roads (agents/imitation.py).

Loads oracle chunks (``scripts/oracle_training_data.py``; training seeds only), replays
them through the policy task's environment to record its observations, fits an SB3 PPO
``MlpPolicy`` (optionally a residual on a tuned classical law) and writes a policy
directory; then evaluates it, and the tuned classical laws named by ``--compare``, on the
VALIDATION roads (never the held-out ones) and stores the numbers in ``meta.json``.

Example::

    python scripts/train_imitation.py --task AllDampersPreview \\
        --data 'data/oracle_train/AllDampers_*.npz' --residual preview_iso_lqr --scale 2 \\
        --compare preview_iso_lqr --out runs/bc/AllDampersPreview_res
"""

from __future__ import annotations

import argparse
import glob
import json
import shlex
import sys
import time
from pathlib import Path

import numpy as np

from ride_env.envs import validation_scenarios
from ride_env.envs.tasks import TASKS
from ride_env_agents.evaluation import paired_change, rollout, summarize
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


def _validate(task_name: str, spec, episodes: int) -> tuple[dict, np.ndarray]:
    task = TASKS[task_name]
    r = rollout(task, spec, validation_scenarios(episodes, task))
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
    ap.add_argument("--unweighted", action="store_true",
                    help="plain command MSE instead of the force-weighted loss")
    ap.add_argument("--out", required=True)
    args = ap.parse_args(argv)
    import torch

    torch.set_num_threads(1)
    t_start = time.perf_counter()
    paths = sorted({p for g in args.data for p in glob.glob(g)})
    actions, scen = load_oracle_chunks(paths)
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
        if args.history:
            residual["history"] = args.history
            if args.history_stride != 1:
                residual["history_stride"] = args.history_stride
    base_cfg = load_train_config(default_config_path(args.task))
    raw = base_cfg.to_dict()
    raw["env_kwargs"] = {**raw["env_kwargs"], "full_state": True, "observation_version": 1}
    raw["residual"] = residual
    raw.pop("constraint", None)
    raw["policy_kwargs"] = {**raw["policy_kwargs"], "net_arch": list(args.net_arch)}
    raw["seed"] = args.seed
    cfg = TrainConfig.from_dict(raw)
    task = cfg.make_task()
    t0 = time.perf_counter()
    data = record_observations(task, actions, scen, full_state=True, observation_version=1,
                               residual=residual)
    rec_s = time.perf_counter() - t0
    m = task.target_metric
    print(f"recorded {data.obs.shape} observations in {rec_s:.0f} s; oracle replay "
          f"{m} {np.mean(data.rollout.metrics[m]):.4f}, exceedance max "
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
    tried = []
    for alpha in alphas:
        if args.force:
            with torch.no_grad():
                model.policy.alpha = torch.as_tensor(alpha, dtype=torch.float32)
            save_policy(out, model, vn, cfg)
        res, vals = _validate(args.task, policy_spec(out, "bc"), args.eval_episodes)
        res["alpha"] = alpha
        tried.append((res, vals))
        print(f"validation bc (alpha {alpha}): {m} {res['target_mean']:.4f} ± "
              f"{res['target_ci']:.4f}, exceedance {res['exceedance']}", flush=True)
    ok = [i for i, (r, _) in enumerate(tried) if r["max_exceedance"] <= args.select_limit]
    pick = (min(ok, key=lambda i: tried[i][0]["target_mean"]) if ok
            else min(range(len(tried)), key=lambda i: tried[i][0]["max_exceedance"]))
    res, vals = tried[pick]
    if args.force:
        with torch.no_grad():
            model.policy.alpha = torch.as_tensor(res["alpha"], dtype=torch.float32)
        save_policy(out, model, vn, cfg)
    meta["validation"] = {"bc": res, "alphas": [r for r, _ in tried],
                          "select_limit": args.select_limit}
    print(f"selected alpha {res['alpha']}: {m} {res['target_mean']:.4f}, max exceedance "
          f"{res['max_exceedance']:.4f}", flush=True)
    for fam in [f for f in args.compare.split(",") if f]:
        r2, v2 = _validate(args.task, make_spec(fam, tuned[fam]["params"]), args.eval_episodes)
        ch = paired_change(vals, v2)
        r2["bc_change"] = ch
        meta["validation"][fam] = r2
        print(f"validation {fam}: {m} {r2['target_mean']:.4f}, max exceedance "
              f"{r2['max_exceedance']:.4f}; bc vs it {100 * ch['mean']:+.2f} ± "
              f"{100 * ch['ci']:.2f} %", flush=True)
    meta["training_wall_s"] = train_wall
    meta["selection_wall_s"] = time.perf_counter() - t_start - train_wall  # validation
    (out / "meta.json").write_text(json.dumps(meta, indent=1, default=float))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
