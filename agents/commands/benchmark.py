"""``ride-env benchmark``: passive, the tuned classical controllers and the shipped learned
policies on the held-out roads (:mod:`ride_env_agents.benchmark`)."""

from __future__ import annotations

import argparse
import shlex
import sys

__all__ = ["register"]


def register(sub: argparse._SubParsersAction) -> None:
    from ride_env.envs.tasks import TASKS

    p = sub.add_parser("benchmark", help="compare passive, classical and learned damper "
                                         "control on held-out roads",
                       description="Evaluate every controller of each task on the held-out "
                                   "roads; print a table and write benchmark.md, "
                                   "benchmark.json and plots.")
    p.add_argument("--tasks", nargs="+", default=list(TASKS), metavar="TASK",
                   help=f"tasks (default: all of {', '.join(TASKS)})")
    p.add_argument("--episodes", type=int, default=30,
                   help="held-out episodes per task (default 30: every road × load × speed)")
    p.add_argument("--out", default="results/benchmark", help="output directory")
    p.add_argument("--tuned", default=None,
                   help="tuned-parameter YAML (default configs/baselines/tuned.yaml)")
    p.add_argument("--policies", default=None, metavar="DIR",
                   help="folder of policy directories named by task (default: the shipped "
                        "agents/policies)")
    p.add_argument("--imitation-policies", default=None, metavar="DIR",
                   help="folder of oracle-imitation policy directories named by task "
                        "(default: the shipped agents/policies_imitation; 'none': no such "
                        "rows)")
    p.add_argument("--rl-runs", default=None, metavar="DIR",
                   help="an RL leaderboard's output folder (scripts/rl_leaderboard.py: rows "
                        "<task>_<observation>_<algo>_seed<k>/): one row of kind 'rl' per "
                        "task, observation and algorithm, the mean over its finished seeds' "
                        "kept policies with the seeds' spread (every row checked before the "
                        "benchmark starts; nothing unpickled)")
    p.add_argument("--episode-s", type=float, default=None,
                   help="episode length (s) instead of the task's (for quick looks)")
    p.add_argument("--held-out-set", type=int, default=1, metavar="K",
                   help="which held-out road set (default 1; 2, 3, …: other seeds and speeds, "
                        "to check that the conclusions hold)")
    p.add_argument("--jobs", type=int, default=None, metavar="N",
                   help="tasks evaluated in parallel processes (default: the CPUs available; "
                        "the numbers do not depend on it)")
    p.add_argument("--address", default=None, metavar="ADDR",
                   help="evaluate the tasks on the Dask cluster whose scheduler is at ADDR "
                        "(tcp://host:port; the engine of ride-env oracle-data: its workers "
                        "need ride_env and must see OUT) instead of local processes")
    p.add_argument("--information", nargs="+", default=["full_state"],
                   choices=["full_state", "sensors"], metavar="LEVEL",
                   help="what the controllers read: full_state (default; the model state) "
                        "and/or sensors (the truck's sensors with the documented noise; "
                        "controllers that read the full state are left out with a note)")
    p.add_argument("--vehicles", nargs="+", default=["nominal"], choices=["nominal", "fleet"],
                   metavar="SET",
                   help="which vehicles: nominal (default; the task's) and/or fleet (the "
                        "held-out fleet of ride_env.fleet, every controller designed on the "
                        "nominal vehicle). One cell writes OUT/benchmark.json; several write "
                        "OUT/<information>-<vehicles>/ and OUT/cells.json, cells.md with the "
                        "cost of information and of model error")
    p.add_argument("--no-plots", action="store_true", help="skip the PNGs")
    p.add_argument("--fresh", action="store_true", help="ignore cached rollouts in OUT/cache")
    p.add_argument("--no-progress", action="store_true", help="no progress bar")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from pathlib import Path

    from ride_env._io import check_output_dir, short_repr
    from ride_env.commands import check_option
    from ride_env.envs.tasks import MAX_EPISODE_S, TASKS
    from ride_env_agents.benchmark import (
        MAX_EPISODES,
        MAX_HELD_OUT_SET,
        benchmark,
        check_tuned_file,
        markdown_report,
    )

    bad = [t for t in args.tasks if t not in TASKS]
    if bad:
        raise ValueError(f"unknown task {short_repr(bad[0])}; allowed: {', '.join(TASKS)}")
    if args.episodes < 2:
        raise ValueError(f"--episodes must be >= 2 (for confidence intervals), got "
                         f"{args.episodes}")
    if args.jobs is not None and args.jobs < 1:
        raise ValueError(f"--jobs must be >= 1, got {args.jobs}")
    if args.held_out_set < 1:
        raise ValueError(f"--held-out-set must be >= 1, got {args.held_out_set}")
    if args.episode_s is not None and not args.episode_s > 0:
        raise ValueError(f"--episode-s must be > 0 s, got {args.episode_s}")
    check_option("--episodes", args.episodes, lo=2, hi=MAX_EPISODES)
    check_option("--jobs", args.jobs, lo=1, hi=1024)
    if args.address is not None:
        from ride_env_agents.teacher import check_address

        check_address(args.address)
    check_option("--held-out-set", args.held_out_set, lo=1, hi=MAX_HELD_OUT_SET)
    check_option("--episode-s", args.episode_s, lo=0.0, lo_open=True, hi=MAX_EPISODE_S)
    check_output_dir("--out", args.out)
    if args.tuned is not None:
        check_tuned_file(args.tuned, "--tuned")
    policies = None
    if args.policies is not None:
        from ride_env_agents.policies import check_policy_folders

        # every task folder checked in full now (pickles are never read), not mid-run
        policies = check_policy_folders(args.policies, "--policies", args.tasks)
    imitation = None
    if args.imitation_policies is not None:
        if args.imitation_policies == "none":
            imitation = {}
        else:
            from ride_env_agents.policies import check_policy_folders

            if not Path(args.imitation_policies).is_dir():
                raise ValueError(f"--imitation-policies {short_repr(args.imitation_policies)} "
                                 "is not a directory (or 'none')")
            imitation = check_policy_folders(args.imitation_policies, "--imitation-policies",
                                             args.tasks)
    rl = None
    if args.rl_runs is not None:
        from ride_env_agents.benchmark import rl_runs

        rl = rl_runs(args.rl_runs, args.tasks)  # every row checked in full now
    changes = {"episode_s": args.episode_s} if args.episode_s else None
    cmd = "ride-env " + " ".join(shlex.quote(a) for a in sys.argv[1:]) if sys.argv[1:] else ""
    out = Path(args.out)
    infos = list(dict.fromkeys(args.information))
    vehs = list(dict.fromkeys(args.vehicles))
    kw = dict(episodes=args.episodes, tuned_path=args.tuned, policies=policies,
              plots=not args.no_plots, fresh=args.fresh, task_changes=changes,
              held_out_set=args.held_out_set, command=cmd or "ride-env benchmark",
              progress=not args.no_progress, imitation=imitation, jobs=args.jobs,
              address=args.address, rl=rl)
    try:
        if len(infos) * len(vehs) > 1:
            from ride_env_agents.benchmark import benchmark_cells, cells_report

            cdoc = benchmark_cells(args.tasks, infos, vehs, out_dir=args.out, **kw)
            print(cells_report(cdoc["costs"], [(i, v) for i in infos for v in vehs]))
            print(f"wrote {args.out}/cells.md, cells.json and one benchmark per cell")
            return 0
        doc = benchmark(args.tasks, out_dir=args.out, information=infos[0],
                        vehicles=vehs[0], **kw)
    except KeyboardInterrupt:
        print(f"ride-env benchmark: interrupted; the finished rollouts are cached in "
              f"{out / 'cache'}: the same command resumes", file=sys.stderr)
        return 130
    except OSError as exc:
        print(f"ride-env benchmark: error: cannot write under {out}: "
              f"{exc.strerror or exc} ({exc.filename or out})", file=sys.stderr)
        return 2
    print(markdown_report(doc["tasks"], doc["meta"]))
    print(f"wrote {args.out}/benchmark.md, benchmark.json"
          + ("" if args.no_plots else " and plots"))
    return 0
