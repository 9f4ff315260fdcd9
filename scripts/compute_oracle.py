"""Compute the clairvoyant oracle ceiling of tasks on the held-out episodes (agents/oracle.py).

``--split validation`` computes it on the validation episodes instead
(``validation_scenarios``, into ``agents/oracle/validation/``): the reference of the
normalised score of training curves, which are measured there (issue 23).

For each task: record the init controllers (tuned parameters of
``configs/baselines/tuned.yaml``) on ``evaluation_scenarios(episodes, task)``, start each
episode from the best of them (by the oracle's objective), optimise the damper commands
with L-BFGS-B, replay them through :func:`ride_env_agents.evaluation.rollout` (the real simulator)
and write ``<out>/<Task>.npz`` + ``<Task>.json``. Episodes whose replay exceeds the
stroke limit are re-optimised with a raised penalty automatically.

Example::

    python scripts/compute_oracle.py --tasks SeatDamper --rekey   # new key scheme, verified

    python scripts/compute_oracle.py --tasks SeatDamper AllDampers --maxiter 400 \\
        --init clipped_lqr,hybrid,passive_best
"""

from __future__ import annotations

import argparse
import shlex
import sys
import time

import numpy as np

from ride_env.envs import evaluation_scenarios, validation_scenarios
from ride_env.envs.tasks import TASKS, make_task
from ride_env_agents.evaluation import STROKE_EXCEEDANCE_LIMIT
from ride_env_agents.oracle import (
    cache_key,
    compute_oracle,
    default_cache_dir,
    load_oracle,
    rekey_oracle,
    save_oracle,
)
from ride_env_agents.tuning import FAMILIES


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--tasks", nargs="+", default=["SeatDamper", "AllDampers"],
                    choices=list(TASKS))
    ap.add_argument("--episodes", type=int, default=30)
    ap.add_argument("--episode-s", type=float, default=None,
                    help="episode length (s); default: the task's (20 s)")
    ap.add_argument("--maxiter", type=int, default=400, help="L-BFGS-B iterations")
    ap.add_argument("--init", default="clipped_lqr,hybrid,passive_best",
                    help="comma-separated controller families to start from "
                         f"(passive, {', '.join(FAMILIES)}); the best per episode is used")
    ap.add_argument("--margin", type=float, default=0.9)
    ap.add_argument("--penalty", type=float, default=100.0)
    ap.add_argument("--split", choices=("held_out", "validation"), default="held_out",
                    help="the episodes: the benchmark's held-out set 1 (default) or the "
                         "validation episodes (training curves)")
    ap.add_argument("--out", default=None,
                    help="cache folder (default agents/oracle, agents/oracle/validation "
                         "with --split validation)")
    ap.add_argument("--force", action="store_true", help="recompute even if cached")
    ap.add_argument("--rekey", action="store_true",
                    help="compute nothing: give each task's existing cache file the current "
                         "key if replaying its actions reproduces its stored metrics")
    args = ap.parse_args(argv)
    if args.out is None:
        args.out = str(default_cache_dir() / ("validation" if args.split == "validation"
                                              else ""))
    episodes_of = validation_scenarios if args.split == "validation" else evaluation_scenarios
    init = [f.strip() for f in args.init.split(",") if f.strip()]
    bad = [f for f in init if f not in ("passive", *FAMILIES)]
    if bad:
        ap.error(f"unknown --init family {bad[0]!r}; allowed: passive, {', '.join(FAMILIES)}")
    from tqdm import tqdm

    command = "python " + " ".join(shlex.quote(a) for a in sys.argv)
    if args.rekey:
        status = 0
        for name in args.tasks:
            task = make_task(name) if args.episode_s is None else make_task(
                name, episode_s=args.episode_s)
            try:
                print(rekey_oracle(task, episodes_of(args.episodes, task), args.out))
            except ValueError as exc:
                print(f"error: {exc}", file=sys.stderr)
                status = 1
        return status
    for name in args.tasks:
        task = make_task(name) if args.episode_s is None else make_task(
            name, episode_s=args.episode_s)
        scen = episodes_of(args.episodes, task)
        if not args.force and load_oracle(task, scen, args.out) is not None:
            print(f"{name}: cached in {args.out} (key matches); --force recomputes")
            continue
        t0 = time.perf_counter()
        bar = tqdm(total=args.maxiter, desc=f"{name} L-BFGS-B", unit="it", mininterval=5.0)

        def progress(it: int, f: float, bar: tqdm = bar) -> None:
            if it > bar.n:
                bar.update(it - bar.n)
            bar.set_postfix(objective=f"{f:.4f}", refresh=False)

        res = compute_oracle(task, scen, init=init, maxiter=args.maxiter, margin=args.margin,
                             penalty=args.penalty, progress=progress,
                             log=lambda s: tqdm.write(s))
        bar.close()
        wall = time.perf_counter() - t0
        rep = res["report"]
        m = task.target_metric
        p, i0, o = res["passive"], res["init"], res["oracle"]
        exc = res["exceedance"]
        replay = res["replay"]
        damper_exc = {e: float(np.mean(replay.metrics[f"{e}_exceedance"]))
                      for e in replay.elements}
        ok = bool(exc.max() <= STROKE_EXCEEDANCE_LIMIT)
        print(f"{name} ({m}, {len(scen)} episodes of {task.episode_s:g} s):")
        print(f"  passive {p.mean():.4f}   init (best of {', '.join(init)} per episode) "
              f"{i0.mean():.4f}   oracle {o.mean():.4f}  "
              f"(ratio to passive {np.mean(o / p):.3f}, to init {np.mean(o / i0):.3f})")
        for fam, v in res["init_means"].items():
            print(f"    init {fam}: {v:.4f}")
        print(f"  replayed exceedance: max per episode {exc.max():.5f}, mean per damper "
              f"{damper_exc} (limit {STROKE_EXCEEDANCE_LIMIT}; "
              f"{'ok' if ok else 'NOT within the limit'})")
        print(f"  iterations {res['iterations']} (last run: {rep.iterations}, "
              f"{rep.evaluations} evaluations, {rep.message}); wall clock {wall:.0f} s")
        meta = {
            "command": command,
            "split": args.split,
            "target_metric": m,
            "episode_s": task.episode_s,
            "init_families": init,
            "init_family_per_episode": res["init_family"],
            "maxiter": args.maxiter, "margin": args.margin, "penalty": args.penalty,
            "penalty_per_episode": res["penalty"],
            "objective_init": res["objective_init"],
            "objective_final": res["objective_final"],
            "iterations": res["iterations"],
            "last_run": rep.to_dict() | {"objective_before": None, "objective_after": None,
                                         "comfort_ratio_after": None},
            "wall_clock_s": wall,
            "replay": {"passive": p, "init": i0, "oracle": o, "exceedance": exc,
                       "passive_mean": float(p.mean()), "init_mean": float(i0.mean()),
                       "oracle_mean": float(o.mean()), "init_means": res["init_means"],
                       "damper_exceedance_mean": damper_exc,
                       "within_stroke_limit": ok},
            "date": time.strftime("%Y-%m-%d"),
        }
        npz, js = save_oracle(task, scen, res["actions"], meta, args.out,
                              key=cache_key(task, scen))
        print(f"  wrote {npz} ({npz.stat().st_size / 1e6:.2f} MB) and {js}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
