"""Ensembles of plausible vehicles (issue 24): the shipped files load strictly, their members
meet the acceptance targets when re-evaluated here, the bands are the members' extremes."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
import yaml

from ride_env import load_config, ride_metrics
from ride_env.config import ConfigError
from ride_env.ensemble import (
    ensemble_bands,
    ensemble_overrides,
    list_ensembles,
    load_ensemble,
)
from ride_env.studies.trends import TRENDS, trend_values_batch

REF = json.loads((Path(__file__).parent / "data" / "thesis_reference.json").read_text())
POINTS = {"driver_a_wz": (REF["driver_a_wz_m_s2"], REF["tolerance_driver_m_s2"]),
          "driver_a_wx": (REF["driver_a_wx_m_s2"], REF["tolerance_driver_m_s2"]),
          "driver_a_v": (REF["driver_a_v_m_s2"], REF["tolerance_driver_m_s2"]),
          "trailer_a_wz": (REF["trailer_a_wz_m_s2"], REF["tolerance_trailer_m_s2"])}


def test_two_shipped_ensembles_one_per_base():
    names = list_ensembles()
    assert {"nominal_r3", "benchmark_v1"} <= set(names)
    assert load_ensemble("nominal_r3").base == "nominal"
    assert load_ensemble("benchmark_v1").base == "benchmark_v1"


@pytest.mark.parametrize("name", ["nominal_r3", "benchmark_v1"])
def test_shipped_ensemble_is_consistent(name):
    ens = load_ensemble(name)
    base = ens.base_config()
    params = base.params()
    assert len(ens.members) == ens.acceptance["accepted"] >= 16
    assert 0 < ens.acceptance["rate"] <= 1
    assert ens.acceptance["rate"] == pytest.approx(ens.acceptance["accepted"]
                                                   / ens.acceptance["drawn"], abs=1e-6)
    keys = set(ens.members[0])
    for m in ens.members:
        assert set(m) == keys
        for k, v in m.items():
            if params[k].range is None:  # a follower of a calibrated value (inferred)
                continue
            lo, hi = params[k].range
            assert lo <= v <= hi, (k, v)
    for k in keys:  # the spread is the members' spread
        v = np.array([m[k] for m in ens.members])
        assert ens.spread[k]["min"] == pytest.approx(v.min())
        assert ens.spread[k]["max"] == pytest.approx(v.max())
        assert ens.spread[k]["median"] == pytest.approx(float(np.median(v)))
    # the members differ (an ensemble, not copies)
    assert any(len({m[k] for m in ens.members}) > 1 for k in keys)
    overrides = ensemble_overrides(name)
    assert isinstance(overrides, tuple) and overrides == ens.members


def test_benchmark_members_meet_round1_point_targets():
    """Re-evaluated here with ride_metrics on the base + overrides (the RL fleet's path)."""
    ens = load_ensemble("benchmark_v1")
    base = load_config("benchmark_v1")
    r = ride_metrics([base.with_values(m) for m in ens.members], method="thesis_bands")
    for name, (t, tol) in POINTS.items():
        v = getattr(r, name)
        assert np.all(np.abs(v - t) <= tol + 1e-9), name


def test_nominal_members_meet_points_and_trends():
    """Points, Table 4.25 and the sweep trends of every member (the two fifth-wheel
    surfaces, 242 configurations per member, are left to the build)."""
    ens = load_ensemble("nominal_r3")
    cfgs = ens.configs()
    tv = trend_values_batch(cfgs, surfaces=False)
    for t in tv:
        for name, (ref, tol) in POINTS.items():
            assert abs(t[name] - ref) <= tol + 1e-9, name
        for tr in TRENDS:
            if tr.name in t:
                assert tr.met(t[tr.name]), (tr.name, t[tr.name])


def test_bands_are_the_member_extremes():
    ens = load_ensemble("benchmark_v1")
    d = ensemble_bands(ens, trends=False)
    r = ride_metrics(ens.configs(), method="thesis_bands")
    for name in POINTS:
        v = getattr(r, name)
        b = d["bands"][name]
        assert b["min"] == pytest.approx(v.min()) and b["max"] == pytest.approx(v.max())
        assert b["median"] == pytest.approx(float(np.median(v)))
    assert sum(d["comfort"].values()) == len(ens.members)


def _write(tmp_path, doc):
    p = tmp_path / "e.yaml"
    p.write_text(yaml.safe_dump(doc))
    return p


def test_strict_loading(tmp_path):
    src = Path(__file__).resolve().parents[1] / "configs" / "ensembles" / "benchmark_v1.yaml"
    doc = yaml.safe_load(src.read_text())
    with pytest.raises(ConfigError, match="colour: unknown key"):
        load_ensemble(_write(tmp_path, {**doc, "colour": 1}))
    bad = {**doc, "members": [{**doc["members"][0], "mass.seat_kgs": 120.0}]}
    with pytest.raises(ConfigError, match=r"members\[0\]\.mass\.seat_kgs: not a numeric"):
        load_ensemble(_write(tmp_path, bad))
    bad = {**doc, "members": [{**m, "mass.seat_kg": 300.0} for m in doc["members"]]}
    with pytest.raises(ConfigError, match="outside its documented range"):
        load_ensemble(_write(tmp_path, bad))
    bad = {**doc, "acceptance": {**doc["acceptance"], "accepted": 3}}
    with pytest.raises(ConfigError, match=r"acceptance\.accepted"):
        load_ensemble(_write(tmp_path, bad))
    with pytest.raises(ConfigError, match="not found"):
        load_ensemble("no_such_ensemble")


def test_build_ensemble_diagnose_counts(tmp_path):
    """``build_ensemble.py --diagnose``: at a vanishing proposal width every candidate is
    the base, which meets every required target; at the full width the counts add up."""
    import importlib.util
    import json
    import sys
    from pathlib import Path

    path = Path(__file__).resolve().parents[1] / "scripts" / "build_ensemble.py"
    sys.path.insert(0, str(path.parent))
    try:
        spec = importlib.util.spec_from_file_location("build_ensemble", path)
        mod = importlib.util.module_from_spec(spec)
        spec.loader.exec_module(mod)
        jac = tmp_path / "jac.json"
        out = tmp_path / "tiny.json"
        assert mod.main(["--kind", "benchmark", "--name", "x", "--diagnose", str(out),
                         "--max-draws", "6", "--batch", "6", "--scale", "1e-9", "--n", "1",
                         "--jac-cache", str(jac)]) == 0
        d = json.loads(out.read_text())
        assert d["drawn"] == 6 and d["passed_cheap_screen"] == 6
        assert all(v["fail"] == 0 for v in d["targets"].values())
        wide = tmp_path / "wide.json"
        assert mod.main(["--kind", "benchmark", "--name", "x", "--diagnose", str(wide),
                         "--max-draws", "12", "--batch", "12", "--scale", "3", "--n", "1",
                         "--jac-cache", str(jac)]) == 0
        d = json.loads(wide.read_text())
        n_fail = sum(v["fail"] for v in d["targets"].values())
        assert n_fail > 0 and d["passed_cheap_screen"] < 12
        for v in d["targets"].values():
            assert 0 <= v["fail_alone"] <= v["fail"] <= 12
        # a candidate failing something fails at least one target: fails >= rejected
        assert n_fail >= 12 - d["passed_cheap_screen"]
        assert not (tmp_path / "x.yaml").exists()  # nothing accepted, nothing written
    finally:
        sys.path.remove(str(path.parent))
