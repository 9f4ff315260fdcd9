"""Benchmark of the frequency-domain analysis against its targets, all measured in one run.

Prints:

1. a full nominal analysis (both methods, static, modal: what ``ride-env analyze``
   computes) — target ≤ 50 ms;
2. a 41 × 41 two-parameter sweep of a_v at 1000 frequencies each (exact method,
   batched modal evaluation, config building included) — target ≤ 3 s on 2 cores;
3. the speed-up of (2) over a per-frequency ``numpy.linalg.solve`` loop, timed on a
   subset of the sweep's configurations in the same run and scaled per configuration.

Usage: ``python scripts/bench_frequency.py [--repeat 3] [--json]``
"""

from __future__ import annotations

import argparse
import json
import time
from collections.abc import Callable

import numpy as np

from ride_env import build_model, load_config
from ride_env.analysis import ride_metrics
from ride_env.commands.analyze import analyze
from ride_env.model import assemble, resolve


def best_of(fn: Callable[[], object], repeat: int) -> float:
    """Best wall time (s) of ``repeat`` calls."""
    times = []
    for _ in range(repeat):
        t = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t)
    return min(times)


def sweep_41x41(cfg, n_f: int = 1000) -> np.ndarray:
    """a_v over steer against drive axle stiffness (±30 %), drive axles linked."""
    k1 = cfg.get("suspension.axle1_k_N_per_m") * np.linspace(0.7, 1.3, 41)
    k2 = cfg.get("suspension.axle2_k_N_per_m") * np.linspace(0.7, 1.3, 41)
    params = [resolve(cfg.with_values({"suspension.axle1_k_N_per_m": a,
                                       "suspension.axle2_k_N_per_m": b,
                                       "suspension.axle3_k_N_per_m": b}))
              for b in k2 for a in k1]
    model = assemble(params)
    r = ride_metrics(model, method="exact", road=cfg.operating.road, n_exact=n_f,
                     freq_method="modal", wheel_forces=False)
    return r.driver_a_v.reshape(41, 41)


def study_sweep_41x41(cfg) -> object:
    """The same grid through ``ride_env.studies.sweep`` (what ``ride-env sweep`` runs)."""
    from ride_env.studies import sweep

    k1 = cfg.get("suspension.axle1_k_N_per_m")
    k2 = cfg.get("suspension.axle2_k_N_per_m")
    return sweep(cfg, x=f"suspension.axle1_k_N_per_m={0.7 * k1}:{1.3 * k1}:41",
                 y=f"suspension.axle2_k_N_per_m={0.7 * k2}:{1.3 * k2}:41",
                 links=["suspension.axle3_k_N_per_m=suspension.axle2_k_N_per_m"],
                 method="exact", n_exact=1000)


def solve_loop(model, f_hz: np.ndarray) -> np.ndarray:
    """The naive reference: one numpy.linalg.solve per configuration and frequency."""
    out = np.empty((model.n_batch, f_hz.size), dtype=complex)
    for b in range(model.n_batch):
        M, C, K, Ar, Br = model.M[b], model.C[b], model.K[b], model.Ar[b], model.Br[b]
        tau = model.axle_delay_s[b]
        for i, f in enumerate(f_hz):
            s = 2j * np.pi * f
            x = np.linalg.solve(s * s * M + s * C + K, (s * Ar + Br) @ np.exp(-s * tau))
            out[b, i] = s * s * x[0]
    return out


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--json", action="store_true")
    args = ap.parse_args()
    cfg = load_config("nominal")
    analyze(cfg)  # warm caches and imports
    t_an = best_of(lambda: analyze(cfg), args.repeat)
    t_sw = best_of(lambda: sweep_41x41(cfg), args.repeat)
    n_sub = 8
    sub = build_model([cfg.with_values({"suspension.axle1_k_N_per_m": 5e5 + 1e4 * i})
                       for i in range(n_sub)])
    f = np.geomspace(0.088, 56.5, 1000)
    t_loop = best_of(lambda: solve_loop(sub, f), 1) / n_sub * 41 * 41
    t_study = best_of(lambda: study_sweep_41x41(cfg), args.repeat)
    res = {"analysis_s": t_an, "analysis_target_s": 0.05,
           "sweep_41x41_s": t_sw, "sweep_target_s": 3.0,
           "solve_loop_41x41_s_scaled": t_loop, "speedup_vs_solve_loop": t_loop / t_sw,
           "study_sweep_41x41_s": t_study}
    if args.json:
        print(json.dumps(res, indent=2))
    else:
        print(f"full nominal analysis           {1e3 * t_an:9.1f} ms   (target <= 50 ms)")
        print(f"41 x 41 sweep, 1000 freqs each  {t_sw:9.2f} s    (target <= 3 s)")
        print(f"per-frequency solve loop        {t_loop:9.1f} s    (scaled from {n_sub} configs)")
        print(f"speed-up over the solve loop    {t_loop / t_sw:9.1f} x")
        print(f"ride_env.studies.sweep 41 x 41  {t_study:9.2f} s    (exact, 1000 freqs, with "
              "stroke, static loads, ride height, J)")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
