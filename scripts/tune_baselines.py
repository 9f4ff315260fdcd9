"""Tune every classical controller for every task on validation roads (reproducible).

    python scripts/tune_baselines.py                      # all tasks, ≈ 1 h 45 min
    python scripts/tune_baselines.py --tasks SeatDamper --families clipped_lqr

A preview task tunes only the laws that read its preview sensor unless ``--families``
says otherwise: its other laws are its twin's (``ride_env_agents.tuning.physics_twin``).

Writes ``configs/baselines/tuned.yaml`` (atomically; tasks not tuned in this run are kept
from the existing file). The search, its objective and the episodes are described in
:mod:`ride_env_agents.tuning`; the held-out benchmark roads are never used.
"""

from __future__ import annotations

import argparse
import datetime
import sys
import time
from pathlib import Path

import yaml
from tqdm import tqdm

from ride_env._io import atomic_write_text, to_jsonable
from ride_env.envs.tasks import TASKS
from ride_env_agents.tuning import (
    FAMILIES,
    PREVIEW_FAMILIES,
    TUNING_EXCEEDANCE_LIMIT,
    default_tuned_path,
    load_tuned,
    physics_twin,
    tune_task,
)


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("--tasks", nargs="+", default=list(TASKS), choices=list(TASKS))
    p.add_argument("--families", nargs="+", default=None, choices=list(FAMILIES),
                   help="default: every family (a preview task: its preview laws)")
    p.add_argument("--episodes", type=int, default=30, help="validation episodes (default 30)")
    p.add_argument("--episode-s", type=float, default=20.0, help="episode length (s)")
    p.add_argument("--passes", type=int, default=2, help="coordinate-descent passes")
    p.add_argument("--exceedance-limit", type=float, default=TUNING_EXCEEDANCE_LIMIT,
                   help="fraction of the time a damper may spend beyond its usable stroke "
                        f"(default {TUNING_EXCEEDANCE_LIMIT}: a margin below the "
                        "benchmark's 0.005)")
    p.add_argument("--out", type=Path, default=default_tuned_path())
    args = p.parse_args(argv)
    if not 0.0 < args.exceedance_limit <= 1.0:
        p.error(f"--exceedance-limit must lie in (0, 1], got {args.exceedance_limit}")
    if args.episodes < 2 or args.episode_s <= 0 or args.passes < 1:
        p.error("--episodes must be >= 2, --episode-s > 0 and --passes >= 1")
    previous = []
    if args.out.exists():
        raw = yaml.safe_load(args.out.read_text()) or {}
        prev = raw.get("generated_by", [])
        previous = list(prev) if isinstance(prev, list) else [prev]
    existing = load_tuned(args.out) if args.out.exists() else {}
    tasks = dict(existing)
    bar = tqdm(desc="tuning", unit="eval", file=sys.stderr)

    def progress(msg: str) -> None:
        bar.update(1)
        bar.set_postfix_str(msg[:70])

    for name in args.tasks:
        t0 = time.perf_counter()
        families = args.families or (list(PREVIEW_FAMILIES) if physics_twin(name) != name
                                     else list(FAMILIES))
        res = tune_task(name, families, n_episodes=args.episodes,
                        episode_s=args.episode_s, passes=args.passes,
                        exceedance_limit=args.exceedance_limit, progress=progress)
        res["wall_clock_s"] = round(time.perf_counter() - t0, 1)
        if name in existing and set(families) != set(FAMILIES):
            old = dict(existing[name].get("controllers", {}))
            old.update(res["controllers"])
            res["controllers"] = old
        tasks[name] = res
        best = min(res["controllers"].items(), key=lambda kv: kv[1]["objective"])
        tqdm.write(f"{name}: best {best[0]} ratio {best[1]['ratio_to_passive']:.3f} "
                   f"({res['wall_clock_s']} s)", file=sys.stderr)
        this = ("python scripts/tune_baselines.py " + " ".join(argv or sys.argv[1:])
                + f" ({datetime.date.today().isoformat()})")
        # a run of some families or tasks keeps the others: record every run
        doc = {"generated_by": [*previous, this] if previous else this,
               "date": datetime.date.today().isoformat(),
               "method": "coordinate descent on validation roads (agents/tuning.py); "
                         "objective = mean ratio of the task's target metric to passive",
               "tasks": tasks}
        atomic_write_text(args.out, yaml.safe_dump(to_jsonable(doc), sort_keys=False,
                                                   width=100))
    bar.close()
    return 0


if __name__ == "__main__":
    sys.exit(main())
