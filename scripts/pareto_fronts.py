"""Comfort-versus-stroke-exceedance Pareto fronts of every controller family (a report).

    python scripts/pareto_fronts.py                          # SeatDamper and AllDampers
    python scripts/pareto_fronts.py --tasks CabDampers --episodes 10 --out results/pareto

Sweeps each family's aggressiveness around its tuned parameters (agents/pareto.py) on the
held-out benchmark episodes and writes ``pareto_<Task>.json`` and ``pareto_<Task>.png``
into ``--out`` (default docs/benchmark). Nothing is tuned on the result.
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

from tqdm import tqdm

from ride_env._io import atomic_write_json
from ride_env.envs import evaluation_scenarios, make_task
from ride_env.envs.tasks import TASKS
from ride_env_agents.pareto import FACTORS, KNOBS, pareto_task, plot_fronts


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("--tasks", nargs="+", default=["SeatDamper", "AllDampers"],
                   choices=list(TASKS))
    p.add_argument("--families", nargs="+", default=list(KNOBS), choices=list(KNOBS))
    p.add_argument("--factors", nargs="+", type=float, default=list(FACTORS))
    p.add_argument("--episodes", type=int, default=30)
    p.add_argument("--out", type=Path, default=Path("docs/benchmark"))
    args = p.parse_args(argv)
    if args.episodes < 2:
        p.error("--episodes must be >= 2")
    if any(f <= 0 for f in args.factors):
        p.error("--factors must be positive")
    bar = tqdm(total=len(args.tasks) * len(args.families) * len(args.factors),
               desc="pareto", unit="point", file=sys.stderr)

    def progress(msg: str) -> None:
        bar.update(1)
        bar.set_postfix_str(msg[:70])

    for name in args.tasks:
        t0 = time.perf_counter()
        task = make_task(name)
        res = pareto_task(task, evaluation_scenarios(args.episodes, task),
                          families=args.families, factors=args.factors, progress=progress)
        res["command"] = "python scripts/pareto_fronts.py " + " ".join(argv or sys.argv[1:])
        res["wall_clock_s"] = round(time.perf_counter() - t0, 1)
        atomic_write_json(args.out / f"pareto_{name}.json", res)
        plot_fronts(res, args.out / f"pareto_{name}.png")
        for fam, d in res["families"].items():
            at = ", ".join(f"{k}: {'–' if v is None else f'{v:.3f}'}"
                           for k, v in d["at_exceedance"].items())
            tqdm.write(f"{name} {fam}: {at}", file=sys.stderr)
    bar.close()
    return 0


if __name__ == "__main__":
    sys.exit(main())
