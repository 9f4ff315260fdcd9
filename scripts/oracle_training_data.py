"""Compute clairvoyant oracle commands on TRAINING roads, chunk by chunk (imitation data).

The episodes are :func:`ride_env_agents.imitation.imitation_scenarios` (training seeds from
``--seed-base``, far below the validation seeds; roads x loads cycled, speeds drawn
uniformly over the task's range). Each chunk of ``--chunk`` episodes is optimised by
:func:`ride_env_agents.oracle.compute_oracle` and written to ``<out>/<Task>_<first seed>.npz``
at once (actions float32 (n, steps, n_act), seeds, options as JSON, the replayed target
metric and exceedance), so an interrupted run keeps every finished chunk; finished chunks
are skipped on a rerun.

The oracle's physics does not depend on the observation, so one run of ``SeatDamper``
(``AllDampers``) serves ``SeatDamperPreview`` (``AllDampersPreview``) too.

Example::

    python scripts/oracle_training_data.py --task AllDampers --episodes 60 --chunk 10 \\
        --maxiter 300 --init adaptive_iso_lqr --out data/oracle_train
"""

from __future__ import annotations

import argparse
import json
import time
from pathlib import Path

import numpy as np

from ride_env.envs.tasks import TASKS, make_task
from ride_env_agents.imitation import imitation_scenarios
from ride_env_agents.oracle import compute_oracle


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--task", required=True, choices=list(TASKS))
    ap.add_argument("--episodes", type=int, default=60)
    ap.add_argument("--chunk", type=int, default=10)
    ap.add_argument("--seed-base", type=int, default=20_000)
    ap.add_argument("--maxiter", type=int, default=300)
    ap.add_argument("--init", default="adaptive_iso_lqr")
    ap.add_argument("--margin", type=float, default=0.9,
                    help="the stroke penalty starts at this fraction of each usable stroke")
    ap.add_argument("--out", default="data/oracle_train")
    args = ap.parse_args(argv)
    task = make_task(args.task)
    scen = imitation_scenarios(args.episodes, task, seed_base=args.seed_base)
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    init = [f.strip() for f in args.init.split(",") if f.strip()]
    for i0 in range(0, len(scen), args.chunk):
        part = scen[i0:i0 + args.chunk]
        path = out / f"{task.name}_{part[0][0]}.npz"
        if path.exists():
            print(f"{path} exists; skipped", flush=True)
            continue
        t0 = time.perf_counter()
        res = compute_oracle(task, part, init=init, maxiter=args.maxiter, margin=args.margin,
                             log=lambda s: print(s, flush=True))
        wall = time.perf_counter() - t0
        tmp = path.with_suffix(".tmp.npz")
        np.savez_compressed(
            tmp, actions=res["actions"].astype(np.float32),
            seeds=np.array([s for s, _ in part], dtype=np.int64),
            options=np.array(json.dumps([o for _, o in part])),
            passive=res["passive"], init=res["init"], oracle=res["oracle"],
            exceedance=res["exceedance"], wall_s=np.array(wall),
            maxiter=np.array(args.maxiter), margin=np.array(args.margin))
        tmp.replace(path)
        print(f"{path}: passive {res['passive'].mean():.4f} init {res['init'].mean():.4f} "
              f"oracle {res['oracle'].mean():.4f} exceedance max {res['exceedance'].max():.4f}"
              f" ({wall:.0f} s)", flush=True)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
