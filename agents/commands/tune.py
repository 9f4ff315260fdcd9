"""``ride-env tune``: an Optuna study of a classical controller family or PPO on one task,
shared by every worker with the same ``--storage`` and ``--study`` (:mod:`ride_env_agents.tune`).

Registered through the ``ride_env.commands`` entry point (``pyproject.toml``); Optuna (the
``train`` extra) is imported only when the command runs.
"""

from __future__ import annotations

import argparse
import shlex
import sys
from typing import Any

__all__ = ["register", "run"]

_EPILOG = """\
objective: mean target metric of the task (m/s²) on the VALIDATION roads (never the
           held-out ones); stroke rule as an Optuna constraint (exceedance <= 0.004)
storage:   default sqlite:///results/tune/<study>.db; any SQLAlchemy URL, e.g.
           postgresql://user@host:5432/db, for workers on many machines; a re-run with
           the same --storage and --study resumes the study
output:    OUT/trials.json, OUT/best.yaml (classical: configs/baselines/tuned.yaml format)
           or OUT/best_train.yaml (ppo: ride-env train --config), history plots (PNG)

examples:
  ride-env tune --task SeatDamper --algo classical:skyhook_continuous --trials 50 --study sky
  ride-env tune --task SeatDamper --algo ppo --trials 20 --timesteps 100000 --study ppo_seat \\
      --storage postgresql://tuner@db-host:5432/optuna       # on every machine
"""


def register(sub: Any) -> None:
    """Add the ``tune`` sub-command."""
    from ride_env.envs.tasks import TASKS

    p = sub.add_parser(
        "tune", help="Optuna study of a classical controller family or PPO on one task",
        description="Tune a controller on the validation roads with Optuna; workers with the "
                    "same --storage and --study share the study. Needs the training extra: "
                    "pip install 'ride_env[train]'.",
        epilog=_EPILOG, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--task", required=True, metavar="TASK",
                   help=f"task: {', '.join(TASKS)}")
    p.add_argument("--algo", required=True, metavar="ALGO",
                   help="ppo, or classical:FAMILY (e.g. classical:hybrid)")
    p.add_argument("--trials", type=int, required=True, metavar="N",
                   help="trials this worker runs (other workers add theirs)")
    p.add_argument("--study", required=True, metavar="NAME", help="study name")
    p.add_argument("--storage", default=None, metavar="URL",
                   help="SQLAlchemy URL (default sqlite:///results/tune/<study>.db)")
    p.add_argument("--timesteps", type=int, default=None, metavar="N",
                   help="ppo: training steps per trial and seed (default configs/tune/ppo.yaml)")
    p.add_argument("--seeds", type=int, nargs="+", default=None, metavar="S",
                   help="ppo: training seeds per trial, objective their mean (default the "
                        "config's seed)")
    p.add_argument("--episodes", type=int, default=None, metavar="N",
                   help="validation episodes (default 30 classical, the config's for ppo)")
    p.add_argument("--episode-s", type=float, default=None, metavar="S",
                   help="episode length (s) instead of the task's (for quick looks)")
    p.add_argument("--search-space", default=None, metavar="YAML",
                   help="ppo: search space (default configs/tune/ppo.yaml)")
    p.add_argument("--out", default=None, metavar="DIR",
                   help="output directory (default results/tune/<study>)")
    p.add_argument("--no-progress", action="store_true", help="no progress bar")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    """Run the sub-command."""
    from ride_env_agents.commands import missing_train_extra

    code = missing_train_extra("tune", ("optuna", "sqlalchemy"))
    if code is not None:
        return code
    from ride_env_agents.tune import parse_algo, run_tune

    kind, _ = parse_algo(args.algo)
    if kind != "classical":
        code = missing_train_extra("tune", ("stable_baselines3", "torch"))
        if code is not None:
            return code
    cmd = "ride-env " + " ".join(shlex.quote(a) for a in sys.argv[1:])
    try:
        res = run_tune(args.task, args.algo, trials=args.trials, study_name=args.study,
                       storage_url=args.storage, timesteps=args.timesteps, seeds=args.seeds,
                       episodes=args.episodes, episode_s=args.episode_s, out_dir=args.out,
                       search_space=args.search_space, progress=not args.no_progress,
                       command=cmd if sys.argv[1:2] == ["tune"] else "")
    except KeyboardInterrupt:
        print("ride-env tune: interrupted; the study keeps its finished trials: the same "
              "command resumes it", file=sys.stderr)
        return 130
    print(f"study {res.study_name} ({res.storage_url}): {res.trials_this_worker} trials by "
          f"this worker, {res.trials_total} in the study")
    if res.best is None:
        print("no feasible completed trial yet (stroke rule: exceedance <= 0.004)")
    else:
        print(f"best trial #{res.best['number']}: {res.best['value']:.6g} {res.best['params']}")
    print("wrote " + ", ".join(res.files))
    return 0
