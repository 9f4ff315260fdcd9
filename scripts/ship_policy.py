"""Copy a finished training run's shipped model into ``agents/policies/<Task>/``.

    python scripts/ship_policy.py results/train/SeatDamper_ppo_seed0

Copies the best validation model in the pickle-free format of :mod:`ride_env_agents.policies`
(``policy.json``, ``policy.safetensors``, ``vecnormalize.json``), ``train_config.yaml``,
``meta.json`` and ``evaluations.json``, and writes a ``README.md`` with the command that
reproduces the run and its wall clock. The run's SB3 ``model.zip`` / ``vecnormalize.pkl``
(pickles) are never shipped; a run written before the pickle-free format is converted
from them first (``scripts/convert_policy.py``, with its equivalence check: your own
run, a trusted file).
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

import yaml

from ride_env._io import atomic_write_bytes, atomic_write_text
from ride_env_agents.policies import POLICY_FILES

FILES = (*POLICY_FILES, "train_config.yaml", "meta.json", "evaluations.json")
#: never shipped (pickles)
PICKLES = ("model.zip", "vecnormalize.pkl")


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("run", type=Path, help="a finished ride-env train output directory")
    p.add_argument("--dest", type=Path, default=Path(__file__).resolve().parents[1] / "agents"
                   / "policies")
    args = p.parse_args(argv)
    if not (args.run / "meta.json").exists():
        raise SystemExit(f"{args.run} is not a finished run (no meta.json)")
    cfg = yaml.safe_load((args.run / "train_config.yaml").read_text())
    meta = json.loads((args.run / "meta.json").read_text())
    dest = args.dest / cfg["env"]
    if not all((args.run / f).is_file() for f in POLICY_FILES):
        from convert_policy import check, convert  # scripts/ (this script's folder)

        _, old = convert(args.run)
        r = check(old, args.run, cfg["env"])
        if r["actions_max_abs_diff"] > 1e-6 or r["metrics_max_abs_diff"] > 1e-6:
            raise SystemExit(f"{args.run}: the converted policy differs from model.zip: {r}")
    for f in FILES:
        atomic_write_bytes(dest / f, (args.run / f).read_bytes())
    for f in PICKLES:
        (dest / f).unlink(missing_ok=True)
    best = meta["validation"]["best"]
    res = cfg.get("residual")
    text = [f"# Shipped policy: {cfg['env']}", "",
            f"{cfg['algo'].upper()}" + (f" residual on `{res['family']}` {res['params']} "
                                        f"(scale {res['scale']})" if res else "")
            + f", {meta['timesteps']:,} steps, seed {cfg['seed']}; the best validation "
            f"model (step {best['steps']:,}, validation {meta['target_metric']} "
            f"{best['target']:.4f} m/s²).", "",
            f"Training wall clock: {meta['wall_clock_s'] / 60:.1f} min "
            f"({meta['timesteps'] / meta['wall_clock_s']:,.0f} steps/s including validation) "
            "on this project's 2-core machine, sharing it with other runs.",
            "", "Reproduce (from the repository root):", "",
            "```sh", f"ride-env train --env {cfg['env']} --algo {cfg['algo']} "
            f"--seed {cfg['seed']} --timesteps {cfg['timesteps']}",
            f"python scripts/ship_policy.py results/train/{cfg['env']}_{cfg['algo']}_seed"
            f"{cfg['seed']}", "```", "",
            "A re-run is not bit-identical (PyTorch CPU kernels, thread scheduling), but it "
            "reaches the same validation numbers within their noise.", ""]
    atomic_write_text(dest / "README.md", "\n".join(text))
    print(f"shipped {args.run} -> {dest}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
