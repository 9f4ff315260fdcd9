"""Evaluate sensor students in the benchmark's sensors x fleet cell (issue 21): held-out
roads (set 1 or 2), the held-out fleet ``fleet_held_out`` (episode i on vehicle i), the
datasheet sensor noise; against each vehicle's own passive dampers, the best constant
damping (``passive_best``) and the tuned classical laws named by ``--compare``, paired by
episode. Writes a JSON of every row (per-episode values included) and prints a markdown
table.

Example (held-out: only for the chosen students)::

    python scripts/evaluate_students.py --task SeatDamper \\
        --policy agents/policies/sensors/SeatDamper --compare adaptive_lqg_iso \\
        --held-out-set 1 --out docs/benchmark/issue21/students_SeatDamper_set1.json

``--roads validation --vehicles-split validation`` gives the selection cell instead;
``--roads ood`` the out-of-distribution roads and speeds of
:func:`ride_env.envs.ood_scenarios` (issue 25), on the held-out fleet.
"""

from __future__ import annotations

import argparse
import shlex
import sys
from pathlib import Path

from ride_env._io import atomic_write_json
from ride_env.envs.tasks import TASKS
from ride_env_agents.evaluation import (
    cell_scenarios,
    cell_task,
    evaluate_rows,
    paired_change,
    vehicle_passive_spec,
)
from ride_env_agents.policies import policy_spec
from ride_env_agents.tuning import load_tuned, make_spec


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--task", required=True, choices=list(TASKS))
    ap.add_argument("--policy", nargs="+", required=True, help="policy directories")
    ap.add_argument("--compare", default="adaptive_lqg_iso",
                    help="comma-separated tuned families (besides passive and passive_best)")
    ap.add_argument("--held-out-set", type=int, default=1, choices=(1, 2))
    ap.add_argument("--roads", default="held_out", choices=("held_out", "validation", "ood"))
    ap.add_argument("--vehicles", default="fleet", choices=("fleet", "nominal"),
                    help="the cell's vehicles: the fleet of --vehicles-split, or the "
                         "nominal vehicle (the sensors x nominal cell)")
    ap.add_argument("--vehicles-split", default="held_out",
                    choices=("held_out", "validation", "train"))
    ap.add_argument("--information", default="sensors", choices=("sensors", "full_state"))
    ap.add_argument("--episodes", type=int, default=30)
    ap.add_argument("--out", default=None)
    args = ap.parse_args(argv)
    task = cell_task(TASKS[args.task], args.information, args.vehicles,
                     split=args.vehicles_split)
    m = task.target_metric
    scen = cell_scenarios(args.episodes, task, roads=args.roads,
                          held_out_set=args.held_out_set)
    tuned = load_tuned().get(args.task, {}).get("controllers", {})
    specs = [("passive", vehicle_passive_spec())]
    specs += [(f, make_spec(f, tuned[f]["params"]))
              for f in ["passive_best", *args.compare.split(",")] if f]
    specs += [(p, policy_spec(p)) for p in args.policy]
    rows, values = evaluate_rows(
        task, specs, scen,
        progress=lambda name, mean, sec: print(f"{name}: {mean:.4f} ({sec:.0f} s)", flush=True))
    for name, row in rows.items():
        row["change"] = {f: paired_change(values[name], values[f]) for f in rows if f != name}
    where = {"held_out": f"held-out set {args.held_out_set}", "validation": "validation roads",
             "ood": "out-of-distribution roads and speeds"}[args.roads]
    print(f"\n{args.task} ({m}, {len(scen)} episodes, {where}, {args.information}, "
          f"vehicles {task.vehicles or 'nominal'}):\n")
    ref = args.compare.split(",")[0]
    print(f"| row | mean | vs passive | vs best constant | vs {ref} | beyond stroke |")
    print("|---|---|---|---|---|---|")
    for name, row in rows.items():
        def pct(f: str, row: dict = row) -> str:
            c = row["change"].get(f)
            return "—" if c is None else f"{100 * c['mean']:+.1f} ± {100 * c['ci']:.1f} %"
        exc = 100 * row["max_exceedance"]
        print(f"| {name} | {row['mean']:.3f} ± {row['ci']:.3f} | {pct('passive')} | "
              f"{pct('passive_best')} | {pct(ref)} | "
              + (f"{exc:.2f} %" if row["within_rule"] else f"**{exc:.2f} %**") + " |")
    if args.out:
        atomic_write_json(Path(args.out), {
            "task": args.task, "metric": m, "information": args.information,
            "fleet": task.vehicles or None, "roads": args.roads,
            "held_out_set": args.held_out_set if args.roads == "held_out" else None,
            "seeds": [s for s, _ in scen], "scenarios": [o for _, o in scen], "rows": rows,
            "command": "python " + " ".join(shlex.quote(a) for a in
                                            (sys.argv if argv is None else argv))})
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
