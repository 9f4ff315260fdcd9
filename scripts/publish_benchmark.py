"""Copy a benchmark run into the committed report folder, with a summary of its numbers.

    ride-env benchmark --out results/benchmark
    python scripts/publish_benchmark.py results/benchmark docs/benchmark

Copies ``benchmark.md`` and the PNGs, and writes ``summary.json``: ``benchmark.json``
without the per-episode values, band spectra and bump traces (the full file stays with
the run). Files are written atomically; nothing outside the destination folder is
written.
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

from ride_env._io import atomic_write_bytes, atomic_write_json

_DROP = ("per_episode", "spectra", "bump")


def summary(doc: dict) -> dict:
    """``benchmark.json`` without the bulky per-episode entries."""
    tasks = []
    for t in doc["tasks"]:
        rows = [{k: v for k, v in r.items() if k not in _DROP} for r in t["rows"]]
        tasks.append({**{k: v for k, v in t.items() if k != "rows"}, "rows": rows})
    return {"meta": doc["meta"],
            "note": "summary of benchmark.json (ride-env benchmark); the full file also holds "
                    "every per-episode value, the band spectra and the bump traces",
            "tasks": tasks}


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("run", type=Path, help="the benchmark's --out folder")
    p.add_argument("dest", type=Path, help="the report folder (e.g. docs/benchmark)")
    args = p.parse_args(argv)
    src = args.run / "benchmark.json"
    if not src.is_file():
        p.error(f"{src} does not exist: run ride-env benchmark --out {args.run} first")
    doc = json.loads(src.read_text())
    atomic_write_json(args.dest / "summary.json", summary(doc))
    atomic_write_bytes(args.dest / "benchmark.md", (args.run / "benchmark.md").read_bytes())
    for name in doc["meta"].get("plots", []):
        png = args.run / Path(name).name  # plot names only, never a path out of the folder
        atomic_write_bytes(args.dest / png.name, png.read_bytes())
    print(f"wrote {args.dest}/summary.json, benchmark.md and {len(doc['meta'].get('plots', []))}"
          " plots")
    return 0


if __name__ == "__main__":
    sys.exit(main())
