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
    assert {"nominal_r3", "nominal_r3_cv", "benchmark_v1"} <= set(names)
    assert load_ensemble("nominal_r3").base == "nominal"
    assert load_ensemble("nominal_r3_cv").base == "nominal"
    assert load_ensemble("benchmark_v1").base == "benchmark_v1"


@pytest.mark.parametrize("name", ["nominal_r3", "nominal_r3_cv", "benchmark_v1"])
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


# ---------------------------------------------------------------------------------------
# nominal_r3_cv: the acceptance set limited to what the cross-validation says the model
# predicts (build_ensemble.py --acceptance cv)

ROOT = Path(__file__).resolve().parents[1]
FIG = ROOT / "docs" / "figures" / "reconstruction"
CV = json.loads((FIG / "cv_round3.json").read_text())
HELD = [f["target"] for f in CV["folds"] if f["held"] is True]
ONLY_FITTED = [f["target"] for f in CV["folds"] if f["held"] is False]


def _cv_point_tol():
    """The tests' tolerance plus the modal truncation (frame_modes.json: the nominal's
    points with the most frame modes studied against one), m/s²."""
    fm = json.loads((FIG / "frame_modes.json").read_text())
    n = sorted(fm, key=int)
    return {k: tol + abs(fm[n[-1]]["nominal"][k] - fm[n[0]]["nominal"][k])
            for k, (_, tol) in POINTS.items()}


@pytest.fixture(scope="module")
def build_mod():
    import importlib.util
    import sys

    path = ROOT / "scripts" / "build_ensemble.py"
    sys.path.insert(0, str(path.parent))
    try:
        spec = importlib.util.spec_from_file_location("build_ensemble", path)
        mod = importlib.util.module_from_spec(spec)
        spec.loader.exec_module(mod)
        yield mod
    finally:
        sys.path.remove(str(path.parent))


def test_cv_acceptance_set_is_the_cv_tables(build_mod):
    """The cv set's targets are the CV JSON's 'holds unfitted' ones, which are also the
    'yes' rows of the cross-validation table in docs/RECONSTRUCTION.md."""
    assert build_mod.cv_targets() == HELD and build_mod.cv_targets(held=False) == ONLY_FITTED
    assert len(HELD) == 9 and "tires_driver_a_wz_pct" in ONLY_FITTED
    doc = (ROOT / "docs" / "RECONSTRUCTION.md").read_text()
    sec = doc.split("### Leave-one-target-out cross-validation")[1].split("\n### ")[0]
    yes = [line.split("`")[1] for line in sec.splitlines()
           if line.startswith("| `") and line.split("|")[5].strip() == "yes"]
    assert yes == HELD
    ens = load_ensemble("nominal_r3_cv")
    req = ens.targets["required"]
    assert ens.targets["acceptance"] == "cv" and ens.targets["held_unfitted"] == HELD
    assert req == [*POINTS, *(t for t in HELD if t not in POINTS),
                   "tractor beaming below its input", "one seat mode",
                   "gross weight over 80,000 and within 90,000 lb"]
    # what holds only when fitted is reported, not required (the points excepted: they are
    # required at the widened tolerance)
    assert not (set(req) & set(ONLY_FITTED)) - set(POINTS)
    assert set(ONLY_FITTED) - set(POINTS) <= set(ens.targets["reported_not_required"])
    tol = _cv_point_tol()
    for k, v in ens.targets["point_tolerance_m_s2"].items():
        assert v == pytest.approx(tol[k], abs=1e-6) and v > POINTS[k][1]


def test_cv_model_error_is_current(build_mod):
    """The modal-truncation study the tolerance comes from is of today's nominal."""
    err = build_mod.model_error_m_s2(load_config("nominal"))
    tol = _cv_point_tol()
    for k, (_, t) in POINTS.items():
        assert err[k] == pytest.approx(tol[k] - t, abs=1e-12)
        assert 0.001 < err[k] < 0.02, (k, err[k])


def test_cv_members_meet_the_cv_set(build_mod):
    """Every member re-evaluated here: the points within the widened tolerance, the
    cross-validated trends (without the surfaces), the physical checks; three members with
    the fifth-wheel surfaces for the rear-cab surface's target; the reported bands are the
    members' values."""
    from ride_env import build_model, static_analysis
    from ride_env.static import LB_PER_N

    ens = load_ensemble("nominal_r3_cv")
    cfgs = ens.configs()
    tol = _cv_point_tol()
    trends = {tr.name: tr for tr in TRENDS}
    tv = trend_values_batch(cfgs, surfaces=False)
    for t in tv:
        for name, (ref, _) in POINTS.items():
            assert abs(t[name] - ref) <= tol[name] + 1e-9, (name, t[name])
        for name in HELD:
            if name in trends and name in t:
                assert trends[name].met(t[name]), (name, t[name])
    # the widened tolerance is used: some member is outside the tests' own tolerance
    assert any(abs(t[n] - POINTS[n][0]) > POINTS[n][1] for t in tv for n in POINTS)
    rep = ens.targets["reported_not_required"]
    for name in ("tires_driver_a_wz_pct", "trailer700_trailer_a_wz_pct",
                 "t425_unloaded_driver_a_v_pct", "t425_adjusted_unloaded_driver_a_v_pct"):
        v = np.array([t[name] for t in tv])
        assert rep[name]["min"] == pytest.approx(v.min(), abs=1e-5)
        assert rep[name]["max"] == pytest.approx(v.max(), abs=1e-5)
        assert rep[name]["members_meeting_it"] == sum(map(trends[name].met, v))
    for cfg in cfgs:
        gw = static_analysis(build_model(cfg)).gross_weight_N[0] * LB_PER_N
        assert 80000 < gw <= 90000, gw
        # the calibration's modal facts: tractor beaming below its input, one seat mode
        res = build_mod.cn.modal_residuals(cfg)
        assert res[3] == 0.0 and res[4] == 0.0, res
    full = trend_values_batch([cfgs[i] for i in (0, 15, 31)])
    for t in full:
        assert trends["fw_rear_cab_best_vs_nominal_pct"].met(t["fw_rear_cab_best_vs_nominal_pct"])


def test_cv_ensemble_is_wider_than_nominal_r3():
    """The point of the cv set: the members spread over a real part of each range."""
    a, b = load_ensemble("nominal_r3"), load_ensemble("nominal_r3_cv")
    assert set(a.members[0]) == set(b.members[0])
    params = b.base_config().params()
    widths = []
    for k in b.members[0]:
        if params[k].range is None:  # a follower
            continue
        lo, hi = params[k].range
        wa = (a.spread[k]["max"] - a.spread[k]["min"]) / (hi - lo)
        wb = (b.spread[k]["max"] - b.spread[k]["min"]) / (hi - lo)
        assert wb > 5 * wa, (k, wa, wb)
        widths.append(wb)
    assert np.median(widths) > 0.15, widths
    assert b.proposal["scale"] >= 25 * a.proposal["scale"]


def test_build_ensemble_cv_diagnose(build_mod, tmp_path):
    """``--acceptance cv``: at a vanishing width every candidate is the base, which meets
    the cv set; the diagnosis counts exactly the cv set's cheap-screen targets; cv needs
    the nominal kind; strict stays the default."""
    out = tmp_path / "cv.json"
    # a unit proposal covariance stands in for the Jacobian (35 s): the width is 1e-9
    jac = tmp_path / "jac.json"
    jac.write_text(json.dumps({"jac": np.eye(len(build_mod.cn.CALIBRATED)).tolist()}))
    assert build_mod.main(["--kind", "nominal", "--name", "x", "--acceptance", "cv",
                           "--diagnose", str(out), "--max-draws", "4", "--batch", "4",
                           "--scale", "1e-9", "--n", "1", "--jac-cache", str(jac)]) == 0
    d = json.loads(out.read_text())
    assert d["acceptance"] == "cv" and d["drawn"] == 4 and d["passed_cheap_screen"] == 4
    names = set(d["targets"])
    assert names == set(load_ensemble("nominal_r3_cv").targets["required"])
    assert not names & {"tires_driver_a_wz_pct", "trailer700_trailer_a_wz_pct",
                        "t425_adjusted_unloaded_driver_a_v_pct"}
    with pytest.raises(SystemExit):
        build_mod.main(["--kind", "benchmark", "--name", "x", "--acceptance", "cv",
                        "--diagnose", str(out)])
    d = json.loads((FIG / "ensemble_rejections_scale1.json").read_text())
    assert "tires_driver_a_wz_pct" in d["targets"]  # the strict set's diagnosis
