"""The RL leaderboard (issue 23): train every row of a leaderboard config, then report.

    python scripts/rl_leaderboard.py run --config configs/leaderboard/full.yaml [--jobs N]
    python scripts/rl_leaderboard.py run --config configs/leaderboard/full.yaml \\
        --only 'SeatDamper_sensors_*'              # a subset (shell patterns on row names)
    python scripts/rl_leaderboard.py report --config configs/leaderboard/full.yaml

A row (algo × observation × task × seed) is one ``ride-env train`` subprocess into
``<out>/<task>_<observation>_<algo>_seed<k>/`` under the config's wall-clock budget
(``--budget-s``). ``run`` is resumable: re-running it skips finished rows, resumes
interrupted ones from their latest checkpoint and restarts rows that died before their
first checkpoint; rows being trained by another process are skipped. ``report`` writes
``leaderboard.json``, ``leaderboard.md`` and ``curves_<task>_<observation>.png`` into
``<out>``. The config format: :mod:`ride_env_agents.train.leaderboard`. The held-out
rows (kind ``rl``, mean over seeds and their spread): ``ride-env benchmark --tasks ...
--rl-runs <out>``.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0],
                                 formatter_class=argparse.RawDescriptionHelpFormatter,
                                 epilog="\n".join(__doc__.splitlines()[2:]))
    sub = ap.add_subparsers(dest="cmd", required=True)
    for name, text in (("run", "train the rows that are not finished"),
                       ("report", "write leaderboard.json, leaderboard.md and the curves")):
        p = sub.add_parser(name, help=text)
        p.add_argument("--config", required=True, metavar="YAML",
                       help="leaderboard config, e.g. configs/leaderboard/full.yaml")
        p.add_argument("--out", metavar="DIR", help="output folder (default: the config's out)")
        if name == "run":
            p.add_argument("--only", action="append", metavar="PATTERN",
                           help="rows whose name matches this shell pattern (repeatable), "
                                "e.g. 'SeatDamper_*_ppo_seed0'")
            p.add_argument("--jobs", type=int, default=1, metavar="N",
                           help="rows trained at a time (one core each; default 1)")
            p.add_argument("--list", action="store_true",
                           help="print the rows and their status, train nothing")
        else:
            p.add_argument("--no-plots", action="store_true", help="no PNGs")
    args = ap.parse_args(argv)

    from ride_env.config import ConfigError
    from ride_env_agents.train.leaderboard import (
        load_leaderboard_config,
        report_leaderboard,
        row_status,
        run_leaderboard,
    )

    try:
        cfg = load_leaderboard_config(args.config)
        out = Path(args.out) if args.out else cfg.out
        if args.cmd == "run":
            if args.jobs < 1:
                raise ConfigError(f"--jobs: {args.jobs} is not allowed; a whole number >= 1")
            if args.list:
                for r in cfg.select(args.only):
                    print(f"{r.name}: {row_status(out / r.name, cfg.budget_s)}")
                return 0
            res = run_leaderboard(cfg, only=args.only, jobs=args.jobs, out=out)
            failed = [k for k, v in res.items() if v.startswith("failed")]
            print(f"{len(res)} rows: {len(res) - len(failed)} done or skipped, "
                  f"{len(failed)} failed" + (f" ({', '.join(failed)})" if failed else ""))
            return 1 if failed else 0
        data = report_leaderboard(cfg, out=out, plots=not args.no_plots)
        n = sum(not r.get("missing") for r in data["rows"])
        print(f"{n} of {len(data['rows'])} rows have evaluations; wrote "
              f"{out / 'leaderboard.json'}, {out / 'leaderboard.md'}"
              + ("" if args.no_plots else f", {out}/curves_*.png"))
        return 0
    except (ConfigError, ValueError) as exc:
        print(f"rl_leaderboard: error: {exc}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
