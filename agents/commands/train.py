"""``ride-env train``: train a PPO, SAC, TD3, TQC or RecurrentPPO damper policy (needs the
``train`` extra).

Registered through the ``ride_env.commands`` entry point (``pyproject.toml``).

The training code (:mod:`ride_env_agents.train`, torch, Stable-Baselines3) is imported only when
the command runs, so the other commands never import torch.
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path
from typing import Any

# = ride_env_agents.train.ALL_ALGOS (not imported here: it needs the extra)
ALGOS = ("ppo", "sac", "td3", "tqc", "recurrent_ppo")

_EPILOG = """\
configs:  configs/train/<Task>.yaml holds every algorithm of a task (--algo picks one);
          a run's own train_config.yaml reproduces it exactly
output:   DIR/policy.json + policy.safetensors + vecnormalize.json (the best validation
          model, in the pickle-free format the benchmark loads), model.zip +
          vecnormalize.pkl (the same for --resume: trusted files only), last_model.zip,
          best/, checkpoints/, evaluations.json, train_config.yaml, meta.json, tensorboard/
resume:   an interrupted run continues from its latest checkpoint with the same command
          and --resume (a larger --timesteps extends a finished run)
budget:   --budget-s S stops training when the run's wall clock (setup, training,
          validations, checkpoints; a resumed run counts what its checkpoint recorded)
          reaches S seconds; meta.json records budget_s and stopped_by
algos:    ppo, sac, td3 (Stable-Baselines3); tqc, recurrent_ppo (sb3-contrib, where the
          config has their section: configs/train/SeatDamper.yaml, AllDampers.yaml)

examples:
  ride-env train --env SeatDamper
  ride-env train --env ride_env/AllDampers-v0 --algo sac --seed 1 --timesteps 300000
  ride-env train --env SeatDamper --resume
  ride-env train --env SeatDamper --algo sac --timesteps 100000000 --budget-s 1800
"""


def register(sub: Any) -> None:
    """Add the ``train`` sub-command."""
    p = sub.add_parser(
        "train", help="train a PPO, SAC, TD3, TQC or RecurrentPPO damper policy",
        description="Train a learned semi-active damper policy on one task with "
                    "Stable-Baselines3, evaluating on the validation roads during training "
                    "and keeping the best model. Needs the training extra: "
                    "pip install 'ride_env[train]'.",
        epilog=_EPILOG, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--algo", choices=ALGOS, default=None,
                   help="algorithm (default: the config's algo, ppo in the shipped configs)")
    p.add_argument("--env", metavar="ID",
                   help="task name or env id, e.g. SeatDamper or ride_env/SeatDamper-v0 "
                        "(default: the config's env)")
    p.add_argument("--config", metavar="YAML",
                   help="training config (default: the shipped configs/train/<Task>.yaml)")
    p.add_argument("--timesteps", type=int, metavar="N", help="total environment steps "
                   "(default: the config's)")
    p.add_argument("--seed", type=int, metavar="S", help="seed (default: the config's)")
    p.add_argument("--out", metavar="DIR",
                   help="output directory (default: results/train/<Task>_<algo>_seed<S>)")
    p.add_argument("--resume", action="store_true",
                   help="continue the run in --out from its latest checkpoint")
    p.add_argument("--budget-s", type=float, metavar="S", default=None,
                   help="wall-clock budget of the run in seconds (resumed runs included); "
                        "training stops when it is spent (default: none)")
    p.add_argument("--no-progress", action="store_true", help="no progress bar")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    """Run the sub-command."""
    from ride_env_agents.commands import missing_train_extra

    code = missing_train_extra("train", ("stable_baselines3", "torch"))
    if code is not None:
        return code
    from ride_env._io import check_output_dir
    from ride_env.commands import check_option
    from ride_env.config import ConfigError
    from ride_env_agents.train import default_config_path, load_train_config, task_name, train

    if args.config is None and args.env is None:
        raise ConfigError("give --env (e.g. SeatDamper) or --config")
    check_option("--seed", args.seed, lo=0, hi=2**32 - 1)
    check_option("--timesteps", args.timesteps, lo=1, hi=10**10)
    check_option("--budget-s", args.budget_s, lo=0, lo_open=True)
    check_output_dir("--out", args.out)
    path = args.config or default_config_path(args.env)
    cfg = load_train_config(path, algo=args.algo)
    if args.env is not None and task_name(args.env) != cfg.env:
        raise ConfigError(f"--env {args.env!r} does not match the config's env {cfg.env!r} "
                          f"({path})")
    seed = cfg.seed if args.seed is None else args.seed
    out = Path(args.out) if args.out else Path("results") / "train" / (
        f"{cfg.env}_{cfg.algo}_seed{seed}")
    try:
        train(cfg, out, timesteps=args.timesteps, seed=args.seed, resume=args.resume,
              progress=not args.no_progress, budget_s=args.budget_s)
    except KeyboardInterrupt:
        print("ride-env train: interrupted; continue with the same command and --resume",
              file=sys.stderr)
        return 130
    meta = json.loads((out / "meta.json").read_text())
    best, final = meta["validation"]["best"], meta["validation"]["final"]
    metric = meta["target_metric"]
    rate = f" ({meta['steps_per_s']:,.0f} steps/s)" if meta["steps_per_s"] else ""
    stop = " (budget reached)" if meta.get("stopped_by") == "budget" else ""
    print(f"trained {cfg.algo} on {cfg.env_id}: {meta['timesteps']:,} steps in "
          f"{meta['wall_clock_s']:.0f} s{rate}{stop}\n"
          f"validation {metric} (mean of {meta['validation']['episodes']} episodes): "
          f"best {best['target']:.4f} m/s² at step {best['steps']:,}, final "
          f"{final['target']:.4f} m/s²\n"
          f"model (best): {out / 'policy.json'} + policy.safetensors + vecnormalize.json "
          f"(and model.zip + vecnormalize.pkl for --resume)")
    return 0
