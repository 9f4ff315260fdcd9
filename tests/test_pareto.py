"""Pareto fronts of comfort against stroke exceedance (agents/pareto.py)."""

from __future__ import annotations

import json

import numpy as np
import pytest

from ride_env.envs import make_task, validation_scenarios
from ride_env_agents.pareto import front, interpolate_front, pareto_task


def test_front_keeps_the_non_dominated_points():
    pts = [{"exceedance": 0.001, "ratio": 0.8}, {"exceedance": 0.002, "ratio": 0.85},
           {"exceedance": 0.003, "ratio": 0.7}, {"exceedance": 0.0, "ratio": 0.9},
           {"exceedance": 0.004, "ratio": 0.7}]
    fr = front(pts)
    assert [(p["exceedance"], p["ratio"]) for p in fr] == [(0.0, 0.9), (0.001, 0.8),
                                                           (0.003, 0.7)]
    assert interpolate_front(fr, 0.002) == pytest.approx(0.75)
    assert interpolate_front(fr, 0.01) == pytest.approx(0.7)
    assert interpolate_front(fr[1:], 0.0005) is None
    assert interpolate_front([], 0.1) is None


def test_pareto_sweep_on_short_episodes(tmp_path):
    task = make_task("SeatDamper", episode_s=1.0, warmup_s=0.5)
    scen = validation_scenarios(3, task)
    res = pareto_task(task, scen, families=["hybrid", "clipped_lqr"], factors=[0.5, 2.0])
    d = res["families"]["hybrid"]
    assert len(d["points"]) == 2 and d["front"]
    # a stiffer hybrid law (×2 coefficient) uses less stroke than a softer one (×0.5)
    pts = {p["factor"]: p for p in d["points"]}
    assert pts[2.0]["exceedance"] <= pts[0.5]["exceedance"]
    assert all(np.isfinite(p["ratio"]) and p["ratio"] > 0 for p in d["points"])
    json.dumps(res)  # JSON-ready
    with pytest.raises(ValueError, match="no aggressiveness knob"):
        pareto_task(task, scen, families=["passive"])
    with pytest.raises(ValueError, match="factors must be positive"):
        pareto_task(task, scen, families=["hybrid"], factors=[0.0])
