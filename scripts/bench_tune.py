"""Benchmark of ``ride-env tune`` throughput: trials per minute with 1 and with 2 workers.

In one run, alternately (``--repeat`` rounds), a fresh SQLite study of tiny classical
trials (default ``SeatDamper``, ``classical:skyhook_continuous``, 4 validation episodes of
2 s) is run

* by **1 worker** (one ``ride-env tune`` process, ``--trials N``), and
* by **2 workers** started at once on the same study (two processes, ``--trials N`` each),

and the script prints trials per minute of each and their ratio (2 workers / 1 worker; the
target on a 2-core machine is >= 1.7). Two rates per run:

* ``steady``: the study's trials over the span from the first trial's start to the last
  trial's completion (Optuna's timestamps in the storage): the tuning itself, without
  the import of each process;
* ``wall``: the trials over the wall clock from starting the processes to their exit.

and the workers' CPU time (``getrusage`` of the children) per trial and per worker as a
share of a core: on a busy machine the 2 workers get less than a core each (the ratio
falls), while a CPU time per trial that does not grow with 2 workers shows that the
shared study itself (SQLite locks, the sampler reading the other worker's trials) costs
little.

The ratio reported is the median over the rounds of each round's steady ratio (1 worker
and 2 workers measured back to back, so a round shares the machine's load). The load
averages (``os.getloadavg``) before and after are printed: the machine is shared, and a
busy one spoils the 2-worker figure. Every worker runs with one thread
(``OMP_NUM_THREADS=1`` ...).

Usage: ``python scripts/bench_tune.py [--trials 30] [--repeat 2] [--pin] [--json OUT]``
"""

from __future__ import annotations

import argparse
import datetime
import json
import os
import resource
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
#: a worker: the ride-env CLI with the commands declared in pyproject.toml (so that this
#: checkout's ``tune`` is used even when an older install is on the path)
WORKER = ("import sys; sys.path.insert(0, {tests!r}); from conftest import declared_commands; "
          "from ride_env.cli import main; sys.exit(main(sys.argv[1:], "
          "plugins=declared_commands()))").format(tests=str(ROOT / "tests"))
THREADS = {k: "1" for k in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS",
                            "NUMBA_NUM_THREADS")}


def _study(n_workers: int, trials: int, args: argparse.Namespace, tmp: Path, tag: str
           ) -> dict[str, float]:
    import optuna

    from ride_env_agents.tune import storage

    url = f"sqlite:///{tmp / f'{tag}.db'}"
    env = {**os.environ, **THREADS, "PYTHONPATH": os.pathsep.join(
        [str(ROOT), *filter(None, [os.environ.get("PYTHONPATH")])])}
    cmd = [sys.executable, "-c", WORKER, "tune", "--task", args.task, "--algo", args.algo,
           "--episodes", str(args.episodes), "--episode-s", str(args.episode_s),
           "--trials", str(trials), "--study", tag, "--storage", url, "--reeval", "0",
           "--no-progress"]
    r0 = resource.getrusage(resource.RUSAGE_CHILDREN)
    t0 = time.perf_counter()
    procs = []
    for i in range(n_workers):
        pin = ["taskset", "-c", str(i % (os.cpu_count() or 1))] if args.pin else []
        procs.append(subprocess.Popen([*pin, *cmd, "--out", str(tmp / f"{tag}_out{i}")],
                                      cwd=tmp, env=env, stdout=subprocess.DEVNULL,
                                      stderr=subprocess.PIPE, text=True))
    for p in procs:
        _, err = p.communicate()
        if p.returncode:
            raise SystemExit(f"a worker failed ({p.returncode}): {err[-2000:]}")
    wall = time.perf_counter() - t0
    r1 = resource.getrusage(resource.RUSAGE_CHILDREN)
    cpu = (r1.ru_utime - r0.ru_utime) + (r1.ru_stime - r0.ru_stime)
    st = optuna.load_study(study_name=tag, storage=storage(url))
    done = [t for t in st.get_trials() if t.state == optuna.trial.TrialState.COMPLETE]
    n = len(done)
    if n != n_workers * trials:
        raise SystemExit(f"{tag}: {n} complete trials, expected {n_workers * trials}")
    span = (max(t.datetime_complete for t in done)
            - min(t.datetime_start for t in done)).total_seconds()
    return {"workers": n_workers, "trials": n, "wall_s": wall, "steady_s": span,
            "wall_per_min": 60.0 * n / wall, "steady_per_min": 60.0 * n / span,
            "cpu_s": cpu, "cpu_s_per_trial": cpu / n,
            "cpu_share": cpu / (wall * n_workers)}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--trials", type=int, default=30, help="trials per worker (default 30)")
    ap.add_argument("--repeat", type=int, default=2, help="rounds of 1 then 2 workers")
    ap.add_argument("--task", default="SeatDamper")
    ap.add_argument("--algo", default="classical:skyhook_continuous")
    ap.add_argument("--episodes", type=int, default=4)
    ap.add_argument("--episode-s", type=float, default=2.0)
    ap.add_argument("--pin", action="store_true", help="pin worker i to core i (taskset)")
    ap.add_argument("--json", default=None, metavar="OUT", help="also write the numbers")
    args = ap.parse_args()

    load_before = os.getloadavg()
    start = datetime.datetime.now(datetime.UTC).strftime("%Y-%m-%d %H:%M UTC")
    print(f"{start}; {os.cpu_count()} CPUs; load average before "
          f"{load_before[0]:.2f} {load_before[1]:.2f} {load_before[2]:.2f}")
    print(f"study: {args.task} {args.algo}, {args.episodes} validation episodes of "
          f"{args.episode_s} s per trial, {args.trials} trials per worker, SQLite")
    rows, ratios = [], []
    with tempfile.TemporaryDirectory(prefix="bench_tune_") as d:
        tmp = Path(d)
        for r in range(args.repeat):
            one = _study(1, args.trials, args, tmp, f"r{r}_w1")
            two = _study(2, args.trials, args, tmp, f"r{r}_w2")
            ratio = two["steady_per_min"] / one["steady_per_min"]
            ratios.append(ratio)
            for row in (one, two):
                rows.append({"round": r, **row})
                print(f"round {r}  {row['workers']} worker(s): {row['trials']:3d} trials, "
                      f"steady {row['steady_per_min']:6.1f}/min ({row['steady_s']:.1f} s), "
                      f"wall {row['wall_per_min']:6.1f}/min ({row['wall_s']:.1f} s); CPU "
                      f"{row['cpu_s_per_trial']:.3f} s/trial, {100 * row['cpu_share']:.0f} % "
                      "of a core per worker")
            print(f"round {r}  ratio 2/1 workers: steady {ratio:.2f}, wall "
                  f"{two['wall_per_min'] / one['wall_per_min']:.2f}; CPU per trial "
                  f"{two['cpu_s_per_trial'] / one['cpu_s_per_trial']:.2f}")
    load_after = os.getloadavg()
    med = statistics.median(ratios)
    print(f"load average after {load_after[0]:.2f} {load_after[1]:.2f} {load_after[2]:.2f}")
    print(f"ratio (median over {len(ratios)} rounds, steady): {med:.2f}  "
          f"(target >= 1.7: {'met' if med >= 1.7 else 'NOT met'})")
    if args.json:
        Path(args.json).write_text(json.dumps({
            "date": start, "cpus": os.cpu_count(), "load_before": load_before,
            "load_after": load_after, "args": vars(args), "runs": rows,
            "ratios": ratios, "ratio_median": med}, indent=2))


if __name__ == "__main__":
    main()
