"""Choose the alpha of a fitted force-policy residual (ride_env_agents.imitation) on the VALIDATION
roads, without refitting: the share of the network's force, a scalar or one per damper.

Copies the policy directory to ``--out``, tries every ``--alphas`` entry there (the
``alpha`` tensor of ``policy.safetensors`` replaced), keeps the best target metric whose
largest exceedance is within ``--select-limit`` (the tuning margin) and records the
sweep in ``meta.json`` (``validation.alpha_sweep``; the fit's history is kept).

Example::

    python scripts/sweep_alpha.py --task AllDampers --policy runs/bc/AD_ad \\
        --alphas 0.25,0:0.5:0.5:0.5,0.25:1:1:1 --out runs/bc/AD_ad_sweep
"""

from __future__ import annotations

import argparse
import json
import shlex
import shutil
import sys
import time
from pathlib import Path

import numpy as np

from ride_env.envs import validation_scenarios
from ride_env.envs.tasks import TASKS
from ride_env_agents.evaluation import paired_change, rollout, summarize
from ride_env_agents.imitation import set_policy_alpha as set_alpha
from ride_env_agents.policies import policy_spec
from ride_env_agents.tuning import load_tuned, make_spec


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--task", required=True, choices=list(TASKS))
    ap.add_argument("--policy", required=True, help="a fitted force-policy directory")
    ap.add_argument("--alphas", required=True,
                    help="comma-separated entries: a number, or one per damper joined by ':'")
    ap.add_argument("--select-limit", type=float, default=0.004)
    ap.add_argument("--compare", default="", help="comma-separated tuned families")
    ap.add_argument("--episodes", type=int, default=30)
    ap.add_argument("--out", required=True)
    args = ap.parse_args(argv)
    task = TASKS[args.task]
    n_act = len(task.dampers)
    alphas: list[float | list[float]] = []
    for e in args.alphas.split(","):
        v = [float(x) for x in e.split(":")]
        if len(v) not in (1, n_act):
            ap.error(f"--alphas entry {e!r}: 1 or {n_act} values")
        alphas.append(v[0] if len(v) == 1 else v)
    src, out = Path(args.policy), Path(args.out)
    if out.resolve() != src.resolve():
        shutil.copytree(src, out, dirs_exist_ok=True)
    m = task.target_metric
    scen = validation_scenarios(args.episodes, task)
    t0 = time.perf_counter()
    tried = []
    for a in alphas:
        set_alpha(out, a)
        r = rollout(task, policy_spec(out, "bc"), scen)
        s = summarize(r.metrics)
        exc = {e: float(np.mean(r.metrics[f"{e}_exceedance"])) for e in r.elements}
        row = {"alpha": a, "target_mean": s[m]["mean"], "target_ci": s[m]["ci"],
               "exceedance": exc, "max_exceedance": max(exc.values())}
        tried.append((row, np.asarray(r.metrics[m])))
        print(f"alpha {a}: {m} {row['target_mean']:.4f}, exceedance "
              + ", ".join(f"{k} {100 * v:.2f} %" for k, v in exc.items()), flush=True)
    ok = [i for i, (r, _) in enumerate(tried) if r["max_exceedance"] <= args.select_limit]
    pick = (min(ok, key=lambda i: tried[i][0]["target_mean"]) if ok
            else min(range(len(tried)), key=lambda i: tried[i][0]["max_exceedance"]))
    row, vals = tried[pick]
    set_alpha(out, row["alpha"])
    print(f"selected alpha {row['alpha']}: {m} {row['target_mean']:.4f}, max exceedance "
          f"{100 * row['max_exceedance']:.2f} %", flush=True)
    meta_p = out / "meta.json"
    meta = json.loads(meta_p.read_text()) if meta_p.exists() else {}
    val = meta.setdefault("validation", {})
    val["bc"] = row
    val["alpha_sweep"] = {"command": "python " + " ".join(shlex.quote(a) for a in sys.argv),
                          "alphas": [r for r, _ in tried], "select_limit": args.select_limit,
                          "wall_s": time.perf_counter() - t0}
    tuned = load_tuned().get(args.task, {}).get("controllers", {})
    for fam in [f for f in args.compare.split(",") if f]:
        r2 = rollout(task, make_spec(fam, tuned[fam]["params"]), scen)
        v2 = np.asarray(r2.metrics[m])
        ch = paired_change(vals, v2)
        exc = max(float(np.mean(r2.metrics[f"{e}_exceedance"])) for e in r2.elements)
        val[fam] = {"target_mean": float(v2.mean()), "max_exceedance": exc, "bc_change": ch}
        print(f"validation {fam}: {m} {v2.mean():.4f}, max exceedance {100 * exc:.2f} %; "
              f"bc vs it {100 * ch['mean']:+.2f} ± {100 * ch['ci']:.2f} %", flush=True)
    meta_p.write_text(json.dumps(meta, indent=1, default=float))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
