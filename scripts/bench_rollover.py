"""Time the batched rollover thresholds against the single-configuration path.

``python scripts/bench_rollover.py [--n 400] [--single 8]`` prints, measured in the same
run: the time per configuration of :func:`ride_env.rollover.rollover_thresholds` over a
batch of ``n`` configurations (a 20 × 20 grid of steer and drive axle stiffness, ±30 %),
that of :func:`ride_env.rollover.rollover_analysis` (scipy root per step, the default
0.02° step of ``ride-env rollover``) on ``single`` of them, the speed-up, and the largest
threshold difference between the two paths on those configurations.
"""

from __future__ import annotations

import argparse
import json
import time

import numpy as np

from ride_env import load_config
from ride_env.rollover import roll_params_batch, rollover_analysis, rollover_thresholds


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--n", type=int, default=400, help="batch size (a square grid, default 400)")
    ap.add_argument("--single", type=int, default=8, help="configurations of the single path")
    args = ap.parse_args(argv)
    base = load_config("nominal")
    m = round(float(np.sqrt(args.n)))
    k1 = base.get("suspension.axle1_k_N_per_m") * np.linspace(0.7, 1.3, m)
    k2 = base.get("suspension.axle2_k_N_per_m") * np.linspace(0.7, 1.3, m)
    cfgs = [base.with_values({"suspension.axle1_k_N_per_m": a, "suspension.axle2_k_N_per_m": b,
                              "suspension.axle3_k_N_per_m": b}) for b in k2 for a in k1]
    t0 = time.perf_counter()
    params = roll_params_batch(cfgs)
    batch = rollover_thresholds(params)
    t_batch = (time.perf_counter() - t0) / len(cfgs)
    pick = np.linspace(0, len(cfgs) - 1, args.single).astype(int)
    t0 = time.perf_counter()
    single = [rollover_analysis(params[i]).threshold_g for i in pick]
    t_single = (time.perf_counter() - t0) / len(pick)
    diff = float(np.max(np.abs(batch.threshold_g[pick] - np.array(single))))
    print(json.dumps({"n_batch": len(cfgs), "batched_ms_per_config": 1000 * t_batch,
                      "single_ms_per_config": 1000 * t_single,
                      "speedup": t_single / t_batch, "max_threshold_diff_g": diff,
                      "fallback": len(batch.fallback),
                      "threshold_range_g": [float(batch.threshold_g.min()),
                                            float(batch.threshold_g.max())]}, indent=2))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
