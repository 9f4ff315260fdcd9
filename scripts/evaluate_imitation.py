"""Evaluate policy directories against tuned classical laws on the validation roads or a
held-out set (paired by episode), as the benchmark does; writes a JSON summary.

Example (the held-out roads: only for the final, chosen policy)::

    python scripts/evaluate_imitation.py --task SeatDamper \\
        --policy agents/policies_imitation/SeatDamper \\
        --compare clipped_iso_lqr,adaptive_iso_lqr --held-out-set 1 \\
        --out results/bc_SeatDamper_set1.json
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

from ride_env.envs import evaluation_scenarios, validation_scenarios
from ride_env.envs.tasks import TASKS
from ride_env_agents.evaluation import evaluate_rows, paired_change
from ride_env_agents.policies import policy_spec
from ride_env_agents.tuning import load_tuned, make_spec


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--task", required=True, choices=list(TASKS))
    ap.add_argument("--policy", nargs="+", required=True, help="policy directories")
    ap.add_argument("--compare", default="", help="comma-separated tuned families")
    ap.add_argument("--held-out-set", type=int, default=0,
                    help="0: the validation roads; k >= 1: held-out set k")
    ap.add_argument("--episodes", type=int, default=30)
    ap.add_argument("--out", default=None)
    args = ap.parse_args(argv)
    task = TASKS[args.task]
    m = task.target_metric
    scen = (validation_scenarios(args.episodes, task) if args.held_out_set == 0
            else evaluation_scenarios(args.episodes, task, args.held_out_set))
    tuned = load_tuned().get(args.task, {}).get("controllers", {})
    specs = [(f, make_spec(f, tuned[f]["params"])) for f in args.compare.split(",") if f]
    specs += [(p, policy_spec(p)) for p in args.policy]
    rows, values = evaluate_rows(task, specs, scen)
    for name in args.policy:
        rows[name]["change"] = {f: paired_change(values[name], values[f])
                                for f, _ in specs if f not in args.policy}
    where = "validation" if args.held_out_set == 0 else f"held-out set {args.held_out_set}"
    print(f"{args.task} ({m}, {len(scen)} episodes, {where}):")
    for name, row in rows.items():
        ch = "".join(f"; vs {f} {100 * c['mean']:+.2f} ± {100 * c['ci']:.2f} %"
                     for f, c in row.get("change", {}).items())
        print(f"  {name}: {row['mean']:.4f} ± {row['ci']:.4f}, max exceedance "
              f"{100 * max(row['exceedance'].values()):.2f} %"
              f"{'' if row['within_rule'] else ' (OUT of the rule)'}{ch}")
    if args.out:
        Path(args.out).parent.mkdir(parents=True, exist_ok=True)
        Path(args.out).write_text(json.dumps({"task": args.task, "metric": m,
                                              "held_out_set": args.held_out_set,
                                              "rows": rows}, indent=1))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
