"""``ride-env oracle-data``: clairvoyant-oracle teacher data for imitation, chunk by chunk, on
a local or remote Dask cluster (:mod:`ride_env_agents.teacher`).

Registered through the ``ride_env.commands`` entry point (``pyproject.toml``); Dask
(``distributed``, the ``cluster`` extra) is imported only when workers are used.
"""

from __future__ import annotations

import argparse
import sys
from typing import Any

__all__ = ["main", "register", "run"]

_EPILOG = """\
episodes: training seeds from --seed-base (below the validation seeds), roads x loads
          cycled, speeds drawn over the task's range (imitation_scenarios); the oracle's
          physics does not depend on the observation, so SeatDamper's data serves
          SeatDamperPreview too
output:   one file per chunk, OUT/<Task>_<first seed>_<key>.npz (actions float32, seeds,
          options, the replayed metrics; read by scripts/train_imitation.py --data), the
          key made of the task's physics, the chunk's episodes, the oracle settings and
          --information; written atomically, so the same command resumes a killed run
          and skips finished chunks; a chunk whose worker dies is rescheduled
information: full_state stores the actions only (a student replays them to record its
          observations); sensors also stores the sensor observations (full_state=False)
          logged along the replay, float32 (n, steps, obs_dim)
engine:   --workers W local Dask worker processes (one thread each; default 2), 0: this
          process alone (also when distributed is not installed); --address joins a
          running Dask scheduler whose workers have ride_env installed and see OUT

examples:
  ride-env oracle-data --task SeatDamper --episodes 600 --out data/oracle_train_600
  ride-env oracle-data --task AllDampers --episodes 600 --chunk 10 \\
      --address tcp://scheduler:8786 --out /shared/oracle_train_600
"""


def register(sub: Any) -> None:
    """Add the ``oracle-data`` sub-command."""
    from ride_env.envs.tasks import TASKS

    p = sub.add_parser(
        "oracle-data", help="clairvoyant-oracle teacher data on training roads (Dask cluster)",
        description="Compute oracle episodes on training roads for imitation, one file per "
                    "chunk, on a local Dask cluster (default), a remote one (--address) or "
                    "in this process (--workers 0).",
        epilog=_EPILOG, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--task", required=True, metavar="TASK", help=f"task: {', '.join(TASKS)}")
    p.add_argument("--episodes", type=int, required=True, metavar="N", help="episodes")
    p.add_argument("--out", required=True, metavar="DIR", help="output folder")
    p.add_argument("--chunk", type=int, default=10, metavar="K",
                   help="episodes per chunk file (default 10)")
    p.add_argument("--workers", type=int, default=2, metavar="W",
                   help="local worker processes (default 2; 0: this process)")
    p.add_argument("--address", default=None, metavar="ADDR",
                   help="join the Dask scheduler at ADDR (tcp://host:port)")
    p.add_argument("--information", default="full_state", choices=("full_state", "sensors"),
                   help="stored beside the actions: nothing (full_state, default) or the "
                        "sensor observations (sensors)")
    p.add_argument("--vehicles", default=None, metavar="FLEET",
                   help="a fleet of training vehicles (needs ride_env.fleet)")
    p.add_argument("--seed-base", type=int, default=20_000, metavar="S",
                   help="first training seed (default 20000)")
    p.add_argument("--maxiter", type=int, default=150, metavar="N",
                   help="L-BFGS-B iterations (default 150)")
    p.add_argument("--no-precondition", action="store_true",
                   help="optimise the commands unscaled (with --maxiter 300: the settings "
                        "of data/oracle_train/)")
    p.add_argument("--init", default="adaptive_iso_lqr", metavar="FAMILIES",
                   help="controller families to start from, comma-separated (default "
                        "adaptive_iso_lqr)")
    p.add_argument("--margin", type=float, default=0.9, metavar="M",
                   help="the stroke penalty starts at this fraction of each usable stroke")
    p.add_argument("--retries", type=int, default=3, metavar="R",
                   help="times a chunk that raised is retried (default 3; a chunk whose "
                        "worker died is rescheduled anyway)")
    p.add_argument("--episode-s", type=float, default=None, metavar="S",
                   help="episode length (s) instead of the task's (for quick looks)")
    p.add_argument("--no-progress", action="store_true", help="no progress bar")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    """Run the sub-command."""
    from ride_env.envs.tasks import make_task
    from ride_env_agents.teacher import run_teacher, settings_from_args

    try:
        task = make_task(args.task) if args.episode_s is None else \
            make_task(args.task, episode_s=float(args.episode_s))
        settings = settings_from_args(args.init, args.maxiter, args.margin,
                                      precondition=not args.no_precondition)
        if args.workers < 0:
            raise ValueError(f"--workers must be >= 0, got {args.workers}")
        if args.address is not None:
            from ride_env_agents.teacher import check_address

            check_address(args.address)
        rep = run_teacher(task, args.episodes, args.out, chunk=args.chunk,
                          seed_base=args.seed_base, settings=settings,
                          information=args.information, workers=args.workers,
                          address=args.address, retries=args.retries, vehicles=args.vehicles,
                          progress=not args.no_progress)
    except (ValueError, TypeError) as exc:
        print(f"ride-env oracle-data: error: {exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("ride-env oracle-data: interrupted; finished chunk files are kept: the same "
              "command resumes", file=sys.stderr)
        return 130
    rate = f", {rep.episodes_per_s * 3600:.0f} episodes/h" if rep.episodes_computed else ""
    print(f"{len(rep.files)} chunk files in {args.out}: {len(rep.computed)} computed "
          f"({rep.episodes_computed} episodes, {rep.wall_s:.1f} s, engine {rep.engine}, "
          f"{rep.workers} worker(s){rate}), {len(rep.skipped)} finished already"
          + (f" ({len(rep.adopted)} older files adopted)" if rep.adopted else ""))
    return 0


def main(argv: list[str] | None = None) -> int:
    """The command alone (``python -m ride_env_agents.commands.oracle_data ARGS``)."""
    ap = argparse.ArgumentParser(prog="ride-env")
    register(ap.add_subparsers(dest="command", required=True))
    args = ap.parse_args(["oracle-data", *(sys.argv[1:] if argv is None else argv)])
    return int(args.func(args))


if __name__ == "__main__":
    raise SystemExit(main())
