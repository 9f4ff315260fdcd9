"""Benchmark of the environments against their targets, all measured in one run.

Prints:

1. single-env steps/s of every task (``gym.make``, all default wrappers, resets included
   at the default 20 s episodes) against Gymnasium's ``CartPole-v1`` made the same way,
   the two measured in alternating windows — target ≥ 0.15 of CartPole's rate;
2. batched env-steps/s of the SB3 ``VecEnv`` (``SeatDamper`` and ``AllDampers``, the
   configuration training and the benchmark use: ``full_state=True``, both trailer loads
   mixed in the batch) at 256 and 1024 envs against the bare batched product of the same
   shapes, ``x (N, 30) @ Φᵀ`` ten times per env step (100 Hz control over 1 kHz physics),
   measured in alternating windows — target ≥ 0.25 (issue 11; the goal beyond it is 0.5).

Usage: ``python scripts/bench_env.py [--seconds 3] [--json] [--backend auto] [--clock wall]
[--threads 1]``

``--threads N`` runs the batched envs' engine on N numba threads (the bare product stays
as numpy runs it: OpenBLAS does not thread a product this small, so the ratio then
compares N cores against one; the issue's target is the one-thread ratio). Use the wall
clock for it (CPU time adds every thread's time).

``--clock cpu`` times both sides by the process's CPU time instead of the wall clock: on a
machine shared with other jobs the windows then leave out the time the process waits for
the core. Both sides run in this one process (BLAS threads included: CPU time adds every
thread's time, so a multi-threaded side gains nothing from it); pin the run to one core
(``taskset -c 0``) for the one-core comparison.
"""

from __future__ import annotations

import argparse
import json
import time
from collections.abc import Callable

import gymnasium as gym
import numpy as np

import ride_env  # noqa: F401  (registers the envs)
from ride_env.envs import ENV_IDS
from ride_env.envs.sb3 import RideSB3VecEnv

#: the clock of every window: time.perf_counter (wall) or time.process_time (--clock cpu)
CLOCK: Callable[[], float] = time.perf_counter


def rate(fn: Callable[[], object], seconds: float, per_call: int = 1) -> float:
    """Calls of ``fn`` per second (× per_call), best of three windows."""
    clock = CLOCK
    best = 0.0
    for _ in range(3):
        n, t0 = 0, clock()
        while clock() - t0 < seconds / 3:
            fn()
            n += 1
        best = max(best, n * per_call / (clock() - t0))
    return best


def single_env_rate(env_id: str, seconds: float, **kwargs: object) -> float:
    env = gym.make(env_id, **kwargs)
    env.reset(seed=0)
    a = env.action_space.sample()

    def step() -> None:
        _, _, term, trunc, _ = env.step(a)
        if term or trunc:
            env.reset()

    return rate(step, seconds)


def batched_rates(task: str, n: int, seconds: float, backend: str = "auto",
                  threads: int = 1) -> tuple[float, float]:
    """(env-steps/s of the SB3 VecEnv, env-steps/s of the bare product), best of three
    alternating windows each."""
    venv = RideSB3VecEnv(n, task, seed=0, full_state=True, backend=backend, threads=threads)
    venv.reset()
    loads = {s["trailer_load"] for s in venv.reset_infos}
    assert loads == {"loaded", "unloaded"}, loads  # both loads in the batch
    a = np.zeros((n, venv.action_space.shape[0]), np.float32)

    def env_step() -> None:
        venv.step_async(a)
        venv.step_wait()

    x = np.random.default_rng(0).standard_normal((n, 30))
    phi_t = np.ascontiguousarray(venv.core.sim.discrete.phi[0].T)

    def bare() -> None:
        for _ in range(venv.core.n_sub):
            x @ phi_t

    env_best = bare_best = 0.0
    for _ in range(3):
        env_best = max(env_best, rate(env_step, seconds / 3, n))
        bare_best = max(bare_best, rate(bare, seconds / 3, n))
    return env_best, bare_best


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--seconds", type=float, default=3.0, help="time per measurement (s)")
    ap.add_argument("--json", action="store_true")
    ap.add_argument("--backend", default="auto", choices=("auto", "numpy", "numba"),
                    help="engine backend of the envs (default auto)")
    ap.add_argument("--single-only", action="store_true", help="skip the batched part")
    ap.add_argument("--batched-only", action="store_true", help="skip the single-env part")
    ap.add_argument("--no-render", action="store_true", help="skip the render timing")
    ap.add_argument("--clock", default="wall", choices=("wall", "cpu"),
                    help="time the windows by the wall clock (default) or the process's "
                         "CPU time")
    ap.add_argument("--threads", type=int, default=1,
                    help="numba threads of the batched envs' engine (default 1)")
    args = ap.parse_args()
    global CLOCK
    CLOCK = time.process_time if args.clock == "cpu" else time.perf_counter
    res: dict[str, object] = {"single": {}, "batched": {}, "clock": args.clock,
                              "threads": args.threads}
    carts = []
    for env_id in ([] if args.batched_only else ENV_IDS):
        for full in (False, True):
            # interleave the reference and the env (best of 3 windows each) against drift
            c_best = r_best = 0.0
            for _ in range(3):
                c_best = max(c_best, rate_cartpole(args.seconds / 3))
                r_best = max(r_best, single_env_rate(env_id, args.seconds / 3,
                                                     full_state=full, backend=args.backend))
            carts.append(c_best)
            key = env_id + (" full_state" if full else "")
            res["single"][key] = {"steps_per_s": r_best,  # type: ignore[index]
                                  "cartpole_steps_per_s": c_best,
                                  "ratio_to_cartpole": r_best / c_best}
    res["cartpole_steps_per_s"] = max(carts, default=0.0)
    for task in ([] if args.single_only else ("SeatDamper", "AllDampers")):
        for n in (256, 1024):
            env_r, bare_r = batched_rates(task, n, args.seconds, args.backend, args.threads)
            res["batched"][f"{task} {n}"] = {  # type: ignore[index]
                "env_steps_per_s": env_r, "bare_product_steps_per_s": bare_r,
                "ratio": env_r / bare_r}
    if not args.no_render:
        env = gym.make("ride_env/AllDampers-v1", render_mode="rgb_array")
        env.reset(seed=0)
        a = env.action_space.sample()

        def frame() -> None:
            env.step(a)
            env.render()

        steps = rate(lambda: env.step(a), args.seconds)
        both = rate(frame, args.seconds)
        res["render_ms_per_frame"] = 1000.0 * (1.0 / both - 1.0 / steps)
    if args.json:
        print(json.dumps(res, indent=2))
        return 0
    for env_id, d in res["single"].items():  # type: ignore[union-attr]
        print(f"{env_id:46s} {d['steps_per_s']:12,.0f} steps/s  {d['ratio_to_cartpole']:.3f} of "
              f"CartPole-v1's {d['cartpole_steps_per_s']:,.0f} (target >= 0.15)")
    for key, d in res["batched"].items():  # type: ignore[union-attr]
        thr = f", {args.threads} threads" if args.threads > 1 else ""
        print(f"SB3 VecEnv {key:>16s} envs, full state{thr} {d['env_steps_per_s']:10,.0f} "
              f"env-steps/s  {d['ratio']:.3f} of the bare product x @ Φᵀ ×10 "
              f"({d['bare_product_steps_per_s']:,.0f}; target >= 0.25 on one thread)")
    if "render_ms_per_frame" in res:
        print(f"render (AllDampers-v1, rgb_array): {res['render_ms_per_frame']:.1f} ms per frame "
              "(target <= 50)")
    return 0


def rate_cartpole(seconds: float) -> float:
    """Steps/s of CartPole-v1 made with gym.make (with its default wrappers)."""
    env = gym.make("CartPole-v1")
    env.reset(seed=0)

    def step() -> None:
        _, _, term, trunc, _ = env.step(0)
        if term or trunc:
            env.reset()

    return rate(step, seconds)


if __name__ == "__main__":
    raise SystemExit(main())
