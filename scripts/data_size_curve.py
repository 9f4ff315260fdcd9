"""The data-size curve of the sensor students (issue 25, part 3): validation quality of
students fitted on more and more teacher episodes, from the runs' own ``meta.json``.

Each run is a ``scripts/train_imitation.py`` output folder (its ``meta.json`` holds the
number of teacher episodes, the command and the validation of every α tried: the change
against each compared law, paired by episode, and the stroke exceedance). The figure shows
per task the change against the fleet LQG (``--reference``) against the episodes, one line
per α and memory variant (solid: the student observes the base LQG's Kalman-filter
estimate, ``--estimate`` in the run's command; dashed: it does not), the points beyond the
selection limit hollow; the JSON beside it holds the numbers (``runs``, and ``series``:
one entry per task, memory variant and α).

Usage::

    python scripts/data_size_curve.py --runs RUN [RUN ...] \\
        --out docs/figures/teacher/data_size_sensors.png
"""

from __future__ import annotations

import argparse
import io
import json
import shlex
from collections import defaultdict
from pathlib import Path
from typing import Any


def read_run(path: Path, reference: str) -> dict[str, Any]:
    """The task, episodes and per-α validation (change vs ``reference`` in %, its 95 %
    half-interval, worst exceedance) of one run folder."""
    f = path / "meta.json"
    if not f.is_file():
        raise ValueError(f"{path}: no meta.json (not a train_imitation.py output folder)")
    m = json.loads(f.read_text())
    val = m.get("validation") or {}
    rows = []
    for a in val.get("alphas", []):
        ch = a.get("changes", {}).get(reference)
        if ch is None:
            raise ValueError(f"{f}: α {a.get('alpha')} has no change against {reference!r} "
                             f"(compared: {sorted(a.get('changes', {}))})")
        alpha = a["alpha"]
        rows.append({"alpha": alpha if isinstance(alpha, (int, float)) else list(alpha),
                     "change_pct": 100.0 * ch["mean"], "ci_pct": 100.0 * ch["ci"],
                     "max_exceedance": a["max_exceedance"]})
    if not rows:
        raise ValueError(f"{f}: no validation of any α")
    words = shlex.split(m["command"])
    if "--task" not in words or words.index("--task") + 1 >= len(words):
        raise ValueError(f"{f}: the command names no --task: {m['command']!r}")
    task = words[words.index("--task") + 1]
    return {"run": str(path), "task": task, "episodes": int(m["episodes"]),
            "memory": "--estimate" in words,
            "select_limit": float(val.get("select_limit", 0.004)), "alphas": rows,
            "command": m["command"]}


def series(runs: list[dict[str, Any]]) -> list[dict[str, Any]]:
    """One entry per task, memory variant (``--estimate`` or not) and α: its points
    (episodes, change in %, 95 % half-interval in %, worst exceedance) by episodes."""
    out: dict[tuple[str, bool, str], list[dict[str, Any]]] = defaultdict(list)
    for r in runs:
        for a in r["alphas"]:
            out[(r["task"], r["memory"], json.dumps(a["alpha"]))].append(
                {"episodes": r["episodes"], "change_pct": a["change_pct"],
                 "ci_pct": a["ci_pct"], "max_exceedance": a["max_exceedance"]})
    for (task, mem, key), pts in out.items():
        n = [p["episodes"] for p in pts]
        if len(set(n)) != len(n):
            raise ValueError(f"{task}, memory {mem}, α {json.loads(key)}: two runs at "
                             f"the same number of episodes ({sorted(n)})")
    return [{"task": t, "memory": mem, "alpha": json.loads(key),
             "points": sorted(pts, key=lambda p: p["episodes"])}
            for (t, mem, key), pts in sorted(out.items(), key=lambda kv: (kv[0][0],
                                                                          not kv[0][1],
                                                                          kv[0][2]))]


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--runs", nargs="+", required=True, help="train_imitation.py output folders")
    ap.add_argument("--reference", default="fleet_lqg_iso",
                    help="the compared law the change is against (default fleet_lqg_iso)")
    ap.add_argument("--out", required=True, help="the PNG; the JSON is written beside it")
    ap.add_argument("--alphas", nargs="+", default=None, metavar="[TASK:]A,B",
                    help="draw only these α (e.g. SeatDamper:0.5,0.75 AllDampers:0.375,0.5; "
                         "without TASK: for every task); the JSON keeps every α")
    args = ap.parse_args(argv)
    drawn: dict[str, set[float]] = {}
    for item in args.alphas or ():
        task_part, _, vals = item.rpartition(":")
        try:
            drawn.setdefault(task_part or "*", set()).update(float(v) for v in vals.split(","))
        except ValueError:
            ap.error(f"--alphas: {item!r} is not [TASK:]A,B,... with numbers A, B")
    out = Path(args.out)
    if out.suffix != ".png":
        ap.error(f"--out must be a .png file, got {args.out!r}")
    runs = [read_run(Path(r), args.reference) for r in args.runs]
    by_task: dict[str, list[dict[str, Any]]] = defaultdict(list)
    for r in runs:
        by_task[r["task"]].append(r)
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import matplotlib.ticker

    sers = series(runs)
    fig, axes = plt.subplots(1, len(by_task), figsize=(5.5 * len(by_task), 4.2), squeeze=False)
    for ax, (task, rs) in zip(axes[0], sorted(by_task.items()), strict=True):
        limit = rs[0]["select_limit"]
        colors: dict[str, str] = {}
        keep = drawn.get(task, drawn.get("*"))
        for sr in (x for x in sers if x["task"] == task):
            if keep is not None and not (isinstance(sr["alpha"], (int, float))
                                         and sr["alpha"] in keep):
                continue
            key = json.dumps(sr["alpha"])
            pts = sr["points"]
            # the dashed (without memory) points 4 % to the right, their bars apart
            x = [p["episodes"] * (1.0 if sr["memory"] else 1.04) for p in pts]
            y = [p["change_pct"] for p in pts]
            e = [p["ci_pct"] for p in pts]
            ok = [p["max_exceedance"] <= limit for p in pts]
            mem = "with" if sr["memory"] else "without"
            line = ax.errorbar(x, y, yerr=e, capsize=3, color=colors.get(key),
                               ls="-" if sr["memory"] else "--",
                               label=f"α {sr['alpha']}, {mem} memory")
            c = colors.setdefault(key, line[0].get_color())
            ax.scatter([xi for xi, k in zip(x, ok, strict=True) if not k],
                       [yi for yi, k in zip(y, ok, strict=True) if not k],
                       facecolors="white", edgecolors=c, zorder=3, s=40)
        ax.axhline(0.0, color="k", lw=0.8)
        ax.set_xscale("log")
        ax.xaxis.set_minor_formatter(matplotlib.ticker.NullFormatter())
        ax.set_xticks(sorted({r["episodes"] for r in rs}))
        ax.set_xticklabels([str(t) for t in sorted({r["episodes"] for r in rs})])
        ax.set_xlabel("teacher episodes")
        ax.set_ylabel(f"change vs {args.reference} (%, validation)")
        ax.set_title(f"{task}: sensor students\nsolid: with the Kalman estimate, dashed: "
                     f"without; hollow: beyond {100 * limit:.1f} %", fontsize=9)
        ax.legend(fontsize=7)
    fig.tight_layout()
    out.parent.mkdir(parents=True, exist_ok=True)
    from ride_env._io import atomic_write_bytes, atomic_write_text

    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=120)
    plt.close(fig)
    atomic_write_bytes(out, buf.getvalue())
    atomic_write_text(out.with_suffix(".json"),
                      json.dumps({"reference": args.reference, "runs": runs,
                                  "series": sers}, indent=1) + "\n")
    print(f"wrote {out} and {out.with_suffix('.json')}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
