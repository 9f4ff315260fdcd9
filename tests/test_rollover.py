"""The quasi-static roll model (ride_env.rollover) and ``ride-env rollover``."""

from __future__ import annotations

import dataclasses
import json

import numpy as np
import pytest

from ride_env.config import ConfigError, load_config
from ride_env.rollover import (
    G_M_S2,
    RollParams,
    _state,
    roll_params,
    rollover_analysis,
    solve_at_ay,
)


@pytest.fixture(scope="module")
def nominal_params() -> RollParams:
    return roll_params(load_config("nominal"))


@pytest.fixture(scope="module")
def nominal_result(nominal_params):
    return rollover_analysis(nominal_params, step_deg=0.05)


def _rigid(p: RollParams, h_m: float, track_m: float, k: float = 1e10) -> RollParams:
    """Every compliance ~0, every CG at h, every track T: one rigid body."""
    return dataclasses.replace(
        p, tractor_cg_height_m=h_m, trailer_cg_height_m=h_m,
        wheel_centre_height_m=np.full(5, h_m), roll_centre_height_m=np.full(5, 0.8),
        track_m=np.full(5, track_m), tire_k_side_N_per_m=np.full(5, k),
        tire_lateral_k_side_N_per_m=np.full(5, k), roll_k_init_N_m_per_rad=np.full(5, k),
        fifth_wheel_roll_k_N_m_per_rad=k, fifth_wheel_width_m=50.0)


@pytest.mark.parametrize(("h_m", "track_m"), [(1.5, 1.9), (2.0, 1.8)])
def test_rigid_vehicle_threshold_is_half_track_over_cg_height(nominal_params, h_m, track_m):
    r = rollover_analysis(_rigid(nominal_params, h_m, track_m), step_deg=0.01)
    assert r.threshold_g == pytest.approx(track_m / (2.0 * h_m), rel=2e-3)
    assert r.threshold_g < track_m / (2.0 * h_m)  # compliance only ever lowers it


def test_compliance_lowers_the_threshold(nominal_params):
    rigid = rollover_analysis(_rigid(nominal_params, 1.5, 1.9), step_deg=0.01).threshold_g
    soft_tires = dataclasses.replace(_rigid(nominal_params, 1.5, 1.9),
                                     tire_k_side_N_per_m=nominal_params.tire_k_side_N_per_m)
    k_nom = nominal_params.roll_k_init_N_m_per_rad
    soft_roll = dataclasses.replace(soft_tires, roll_k_init_N_m_per_rad=k_nom)
    t1 = rollover_analysis(soft_tires, step_deg=0.02).threshold_g
    t2 = rollover_analysis(soft_roll, step_deg=0.02).threshold_g
    assert t2 < t1 < rigid


def test_trends_cg_height_and_roll_stiffness(nominal_params, nominal_result):
    higher = dataclasses.replace(nominal_params, trailer_cg_height_m=2.1)
    k2 = 2 * nominal_params.roll_k_init_N_m_per_rad
    stiffer = dataclasses.replace(nominal_params, roll_k_init_N_m_per_rad=k2)
    assert rollover_analysis(higher, step_deg=0.05).threshold_g < nominal_result.threshold_g
    assert rollover_analysis(stiffer, step_deg=0.05).threshold_g > nominal_result.threshold_g


def test_nominal_liftoff_order_and_monotonic_inside_loads(nominal_result):
    r = nominal_result
    lo = r.liftoff_g
    assert set(lo) == {f"axle{i}" for i in range(1, 6)}
    assert lo["axle5"] is not None and lo["axle4"] is not None
    assert lo["axle5"] < lo["axle4"]  # the thesis: trailer axle 5 lifts before axle 4
    for k in ("axle1", "axle2", "axle3"):  # tractor axles after the trailer's
        assert lo[k] is None or lo[k] >= lo["axle4"]
    assert all(v is None or v <= r.threshold_g + 1e-12 for v in lo.values())
    # up to the first lift-off every inside load falls monotonically with a_y
    first = int(np.nonzero(r.inside_load_N.min(axis=1) <= 0.0)[0][0])
    assert np.all(np.diff(r.ay_g[:first]) > 0.0)
    assert np.all(np.diff(r.inside_load_N[:first], axis=0) < 0.0)
    assert np.all(r.inside_load_N >= -1e-6)


def test_loads_and_moments_balance_at_every_step(nominal_params, nominal_result):
    p, r = nominal_params, nominal_result
    np.testing.assert_allclose(r.inside_load_N + r.outside_load_N,
                               np.broadcast_to(p.axle_load_N, r.inside_load_N.shape), rtol=1e-12)
    assert p.axle_load_N.sum() == pytest.approx(
        (p.tractor_kg + p.trailer_kg + p.unsprung_kg.sum()) * G_M_S2, rel=1e-6)
    assert r.max_residual_N_m < 1e-3
    # whole vehicle: the tire moments balance the overturning moment
    for k in range(0, len(r.ay_g), 25):
        s = _state(p, r.ay_g[k], np.radians(r.tractor_roll_deg[k]),
                   np.radians(r.trailer_roll_deg[k]), np.radians(r.axle_roll_deg[k]))
        tire = float(np.sum((s["outside_load_N"] - s["inside_load_N"]) * p.track_m / 2.0))
        assert tire == pytest.approx(s["overturning_N_m"], rel=1e-8, abs=1e-3)


def test_no_equilibrium_beyond_the_threshold(nominal_params, nominal_result):
    below = solve_at_ay(nominal_params, 0.5 * nominal_result.threshold_g)
    assert below is not None
    assert solve_at_ay(nominal_params, 1.05 * nominal_result.threshold_g) is None


def test_thesis_values_of_the_config():
    cfg = load_config("nominal")
    assert cfg.rollover.secondary_roll_ratio.value == 10.0
    assert cfg.rollover.secondary_roll_ratio.provenance == "thesis"
    p = roll_params(cfg)
    from ride_env.model import resolve
    np.testing.assert_allclose(p.tire_k_side_N_per_m,
                               [resolve(cfg)[f"k_tire{n}"] / 2 for n in range(1, 6)])


def test_unloaded_trailer_is_more_stable():
    loaded = rollover_analysis(roll_params(load_config("nominal")), step_deg=0.05)
    empty = rollover_analysis(roll_params(load_config("unloaded")), step_deg=0.05)
    assert empty.threshold_g > loaded.threshold_g


def test_bad_inputs_give_clear_errors(nominal_params):
    with pytest.raises(ConfigError, match=r"rollover\.axle2_track_m"):
        load_config("nominal", overrides={"rollover.axle2_track_m": -1.9})
    with pytest.raises(ConfigError, match="unknown key"):
        load_config("nominal", overrides={"rollover.axle2_trak_m": 1.9})
    with pytest.raises(ConfigError, match="secondary_roll_ratio"):
        load_config("nominal", overrides={"rollover.secondary_roll_ratio": 0.5})
    with pytest.raises(ValueError, match="track_m must be 5"):
        dataclasses.replace(nominal_params, track_m=np.ones(4))
    with pytest.raises(ValueError, match="step_deg"):
        rollover_analysis(nominal_params, step_deg=0.0)


def test_cli_json_keys(capsys, tmp_path):
    from ride_env.cli import main

    assert main(["rollover", "--json", "--step-deg", "0.05",
                 "--set", "rollover.axle1_track_m=2.05", "--plots", str(tmp_path)]) == 0
    out = json.loads(capsys.readouterr().out)
    assert isinstance(out["threshold_g"], float)
    assert set(out["liftoff_g"]) == {f"axle{i}" for i in range(1, 6)}
    for k in ("ay_g", "tractor_roll_deg", "trailer_roll_deg", "axle_roll_deg", "inside_load_N",
              "relative_roll_deg", "fifth_wheel_moment_N_m"):
        assert len(out[k]) == len(out["ay_g"])
    assert len(out["plots"]) == 6 and (tmp_path / "rollover.json").is_file()
    assert main(["rollover", "--step-deg", "-1"]) == 2
    assert "--step-deg" in capsys.readouterr().err


def test_a_vehicle_file_without_the_rollover_section_still_loads(tmp_path):
    """Complete vehicle files written before the roll model load with the nominal
    vehicle's roll parameters, and a warning says so."""
    import yaml

    from ride_env.config import config_dir, load_config

    raw = yaml.safe_load((config_dir() / "vehicle" / "nominal.yaml").read_text())
    del raw["rollover"]
    raw["name"] = "old_style"
    path = tmp_path / "old_style.yaml"
    path.write_text(yaml.safe_dump(raw, sort_keys=False))
    with pytest.warns(UserWarning, match="no 'rollover' section"):
        cfg = load_config(path)
    assert cfg.rollover == load_config("nominal").rollover
    # a roll section of an older file, without a key added since: the nominal's value
    raw = yaml.safe_load((config_dir() / "vehicle" / "nominal.yaml").read_text())
    del raw["rollover"]["fifth_wheel_spring_spacing_m"]
    path.write_text(yaml.safe_dump(raw, sort_keys=False))
    with pytest.warns(UserWarning, match="rollover section without "
                                         "fifth_wheel_spring_spacing_m"):
        cfg = load_config(path)
    assert cfg.rollover == load_config("nominal").rollover


# --------------------------------------------------------------------------- calibration


def test_nominal_threshold_and_liftoff_order_match_the_thesis(thesis, nominal_result):
    """Calibrated (scripts/calibrate_rollover.py) to the thesis's sec. 4.8 result, copied
    with its source into tests/data/thesis_reference.json."""
    lo_band, hi_band = thesis["rollover_threshold_band_g"]
    r = nominal_result
    assert lo_band <= r.threshold_g <= hi_band
    assert r.threshold_g == pytest.approx(thesis["rollover_threshold_g"], abs=0.005)
    lo = r.liftoff_g
    assert thesis["rollover_first_liftoff_axle"] == "axle5"
    assert lo["axle5"] is not None and lo["axle4"] is not None
    assert lo["axle5"] < lo["axle4"]
    assert lo["axle4"] == pytest.approx(thesis["rollover_axle4_liftoff_g"], abs=0.02)
    for k in ("axle1", "axle2", "axle3"):
        assert lo[k] is None or lo[k] > lo["axle4"]


def test_roll_parameters_lie_in_their_documented_ranges():
    cfg = load_config("nominal")
    n_cal = 0
    for key, p in cfg.params().items():
        if not key.startswith("rollover.") or p.provenance == "thesis":
            continue
        assert p.range is not None, key
        assert p.range[0] <= p.value <= p.range[1], key
        if p.provenance == "calibrated":
            n_cal += 1
            assert "scripts/calibrate_rollover.py" in p.source
            est = float(p.source.split("from the estimate ")[1].split(" ")[0])
            assert p.range[0] <= est <= p.range[1], key
            assert p.value != est, key  # only what the fit moved is called calibrated
    assert n_cal >= 5
    # the ride model's parameters are not touched by the roll calibration
    assert not any("calibrate_rollover" in p.source for k, p in cfg.params().items()
                   if not k.startswith("rollover."))


def test_lateral_tire_compliance_closed_form(nominal_params):
    """Rigid but for the lateral tire compliance, k_side = c W per axle: every axle slides
    u = a_y / c at lift-off, so the threshold is T / (2 (h + 1/c)) (a_y in g)."""
    h, t, inv_c = 1.5, 1.9, 0.05
    p = _rigid(nominal_params, h, t)
    p = dataclasses.replace(p, tire_lateral_k_side_N_per_m=p.axle_load_N / inv_c)
    r = rollover_analysis(p, step_deg=0.01)
    assert r.threshold_g == pytest.approx(t / (2.0 * (h + inv_c)), rel=2e-3)


# --------------------------------------------------------------------------- batched


def test_batched_residuals_equal_the_single_state(nominal_params):
    from ride_env.rollover import _residual_batch, _scale, _stack

    rng = np.random.default_rng(3)
    p2 = dataclasses.replace(nominal_params, trailer_cg_height_m=2.2,
                             lash_rad=np.full(5, 0.01), fifth_wheel_width_m=0.3)
    P = _stack([nominal_params, p2, nominal_params])
    ay = rng.uniform(0.0, 0.5, 3)
    tr, tl = rng.uniform(-0.02, 0.12, 3), rng.uniform(0.0, 0.15, 3)
    pa = rng.uniform(0.0, 0.08, (3, 5))
    res, f_in, rock = _residual_batch(P, ay, tr, tl, pa)
    for i, p in enumerate([nominal_params, p2, nominal_params]):
        s = _state(p, ay[i], tr[i], tl[i], pa[i])
        np.testing.assert_allclose(res[i], s["residual"] / _scale(p), rtol=1e-10, atol=1e-13)
        np.testing.assert_allclose(f_in[i], s["inside_load_N"], rtol=1e-12)
        assert bool(rock[i]) == s["fifth_wheel_rocking"]


def test_batched_thresholds_match_the_single_path():
    """rollover_thresholds (vectorised Newton, coarse steps, refined maximum) against
    rollover_analysis (scipy root per step) on configurations that differ in load, axle,
    tire and fifth-wheel parameters."""
    from ride_env.rollover import roll_params_batch, rollover_thresholds

    names = ("nominal", "unloaded", "adjusted_full", "adjusted_fifth_wheel")
    cfgs = [load_config(n) for n in names]
    cfgs.append(cfgs[0].with_values({"rollover.trailer_loaded_cg_height_m": 2.25,
                                     "rollover.axle4_lash_deg": 6.0}))
    ps = roll_params_batch(cfgs)
    for p, c in zip(ps, cfgs, strict=True):  # the batched static loads are the single ones
        np.testing.assert_allclose(p.axle_load_N, roll_params(c).axle_load_N, rtol=1e-12)
    b = rollover_thresholds(ps)
    assert b.fallback == []
    for i, p in enumerate(ps):
        s = rollover_analysis(p, step_deg=0.02)
        assert b.threshold_g[i] == pytest.approx(s.threshold_g, rel=1e-3), names[i:i + 1]
        for k, v in s.liftoff_g.items():
            bv = b.liftoff_dict(i)[k]
            if v is not None and bv is not None:
                assert bv == pytest.approx(v, abs=0.015)
            elif v is not None or bv is not None:  # one path saw it, right at the peak
                assert (v or bv) == pytest.approx(s.threshold_g, abs=0.01)


def test_batched_api_errors(nominal_params):
    from ride_env.rollover import rollover_thresholds

    with pytest.raises(ValueError, match="empty"):
        rollover_thresholds([])
    with pytest.raises(ValueError, match="step_deg"):
        rollover_thresholds(nominal_params, step_deg=2.0)
    with pytest.raises(ValueError, match="refine"):
        rollover_thresholds(nominal_params, refine=0)


def test_fifth_wheel_suspension_roll():
    """options.fifth_wheel = suspension: the plate's roll stiffness in series with the two
    springs (the ride model's k_fw, s apart), rocking width min(plate, s); softer
    springs roll the trailer off earlier."""
    from ride_env.rollover import roll_params_batch, rollover_thresholds

    conv = load_config("nominal")
    susp = load_config("adjusted_fifth_wheel")
    r = susp.rollover
    k_springs = susp.get("suspension.fifth_wheel_k_N_per_m") * \
        r.fifth_wheel_spring_spacing_m.value**2 / 4.0
    p = roll_params(susp)
    k_plate = r.fifth_wheel_roll_k_N_m_per_rad.value
    assert p.fifth_wheel_roll_k_N_m_per_rad == pytest.approx(
        k_plate * k_springs / (k_plate + k_springs), rel=1e-12)
    assert p.fifth_wheel_width_m == min(r.fifth_wheel_width_m.value,
                                        r.fifth_wheel_spring_spacing_m.value)
    assert roll_params(conv).fifth_wheel_roll_k_N_m_per_rad == k_plate
    softer = susp.with_values({"suspension.fifth_wheel_k_N_per_m": 4e5})
    stiffer = susp.with_values({"suspension.fifth_wheel_k_N_per_m": 1e9,
                                "rollover.fifth_wheel_spring_spacing_m": 5.0})
    b = rollover_thresholds(roll_params_batch([conv, susp, softer, stiffer]))
    t_conv, t_susp, t_soft, t_stiff = b.threshold_g
    assert t_soft < t_susp < t_conv
    # very stiff, widely spaced springs: the conventional plate again
    assert t_stiff == pytest.approx(t_conv, abs=2e-3)
