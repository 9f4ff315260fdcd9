"""scripts/data_size_curve.py: the curve's numbers are the runs' own validation entries."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
SCRIPT = ROOT / "scripts" / "data_size_curve.py"


def _run(tmp: Path, name: str, task: str, episodes: int, alphas: list[tuple[float, float, float]],
         memory: bool = True) -> Path:
    d = tmp / name
    d.mkdir()
    flags = " --estimate --force" if memory else " --force"
    meta = {"command": f"python scripts/train_imitation.py --task {task} --data 'x/*.npz'"
                       f"{flags} --out {name}",
            "episodes": episodes,
            "validation": {"select_limit": 0.004, "alphas": [
                {"alpha": a, "max_exceedance": e,
                 "changes": {"fleet_lqg_iso": {"mean": m, "ci": 0.005, "n": 30}}}
                for a, m, e in alphas]}}
    (d / "meta.json").write_text(json.dumps(meta))
    return d


def test_curve_reads_every_run_and_writes_png_and_json(tmp_path):
    a = _run(tmp_path, "a", "AllDampers", 60, [(0.5, -0.011, 0.003), (0.75, -0.02, 0.006)])
    b = _run(tmp_path, "b", "AllDampers", 600, [(0.5, -0.0196, 0.0041)])
    c = _run(tmp_path, "c", "SeatDamper", 300, [(0.75, -0.0713, 0.0035)])
    out = tmp_path / "fig" / "curve.png"
    r = subprocess.run([sys.executable, str(SCRIPT), "--runs", str(a), str(b), str(c),
                        "--out", str(out)], capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    assert out.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    data = json.loads(out.with_suffix(".json").read_text())
    got = {(x["task"], x["episodes"]): [(y["alpha"], y["change_pct"], y["max_exceedance"])
                                        for y in x["alphas"]] for x in data["runs"]}
    assert [(g[0], g[1]) for g in got[("AllDampers", 60)]] == [(0.5, pytest.approx(-1.1)),
                                                               (0.75, pytest.approx(-2.0))]
    assert got[("AllDampers", 600)][0][1] == pytest.approx(-1.96)
    assert got[("SeatDamper", 300)][0][:2] == (0.75, pytest.approx(-7.13))


def test_curve_errors_name_the_run(tmp_path):
    empty = tmp_path / "empty"
    empty.mkdir()
    r = subprocess.run([sys.executable, str(SCRIPT), "--runs", str(empty), "--out",
                        str(tmp_path / "x.png")], capture_output=True, text=True)
    assert r.returncode != 0 and "no meta.json" in r.stderr
    d = _run(tmp_path, "d", "SeatDamper", 60, [(0.5, -0.01, 0.001)])
    r = subprocess.run([sys.executable, str(SCRIPT), "--runs", str(d), "--reference",
                        "adaptive_lqg_iso", "--out", str(tmp_path / "x.png")],
                       capture_output=True, text=True)
    assert r.returncode != 0 and "adaptive_lqg_iso" in r.stderr


def test_curve_reads_the_memory_flag_and_writes_both_series(tmp_path):
    """With (``--estimate`` in the command) and without memory: two series per α, the
    numbers each run's own."""
    runs = [_run(tmp_path, "m60", "SeatDamper", 60, [(0.75, -0.0201, 0.0042)]),
            _run(tmp_path, "m150", "SeatDamper", 150, [(0.75, -0.0661, 0.0040)]),
            _run(tmp_path, "n60", "SeatDamper", 60, [(0.75, -0.005, 0.0030)], memory=False),
            _run(tmp_path, "n150", "SeatDamper", 150, [(0.75, -0.031, 0.0038)],
                 memory=False)]
    out = tmp_path / "curve.png"
    r = subprocess.run([sys.executable, str(SCRIPT), "--runs", *map(str, runs), "--out",
                        str(out), "--alphas", "SeatDamper:0.75"], capture_output=True,
                       text=True)
    assert r.returncode == 0, r.stderr
    data = json.loads(out.with_suffix(".json").read_text())
    assert {Path(x["run"]).name: x["memory"] for x in data["runs"]} == {
        "m60": True, "m150": True, "n60": False, "n150": False}
    got = {(s["task"], s["memory"], s["alpha"]): [(p["episodes"], p["change_pct"])
                                                  for p in s["points"]]
           for s in data["series"]}
    assert got == {("SeatDamper", True, 0.75): [(60, pytest.approx(-2.01)),
                                               (150, pytest.approx(-6.61))],
                   ("SeatDamper", False, 0.75): [(60, pytest.approx(-0.5)),
                                                (150, pytest.approx(-3.1))]}
    # two runs of one variant at the same size: an error naming them
    dup = _run(tmp_path, "n60b", "SeatDamper", 60, [(0.75, -0.004, 0.003)], memory=False)
    r = subprocess.run([sys.executable, str(SCRIPT), "--runs", str(runs[2]), str(dup),
                        "--out", str(out)], capture_output=True, text=True)
    assert r.returncode != 0 and "same number of episodes" in r.stderr
