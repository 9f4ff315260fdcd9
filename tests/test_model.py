"""The 15-DOF model: assembly, geometry, beams, static and modal analysis."""

from __future__ import annotations

import itertools

import numpy as np
import pytest
from scipy.integrate import quad

from ride_env import build_model, load_config, modal_analysis, static_analysis
from ride_env.beam import beam_mode, beta_l
from ride_env.model import GRAVITY_M_S2, IDX, derive_geometry

OPTION_COMBOS = list(itertools.product([True, False], ["none", "front", "rear", "full"],
                                       ["loaded", "unloaded"], ["conventional", "suspension"]))


@pytest.fixture(scope="module")
def all_option_models(nominal):
    cfgs = [nominal.replace({"options.seat_suspension": s, "options.cab_suspension": c,
                             "options.trailer_load": t, "options.fifth_wheel": f})
            for s, c, t, f in OPTION_COMBOS]
    return cfgs, build_model(cfgs)


def test_matrices_symmetric_and_mass_positive_definite(all_option_models):
    _, m = all_option_models
    for mat in (m.M, m.C, m.K):
        np.testing.assert_array_equal(mat, np.swapaxes(mat, 1, 2))
    assert np.all(np.linalg.eigvalsh(m.M)[:, 0] > 0)
    assert np.all(np.linalg.eigvalsh(m.K)[:, 0] > 0)  # every body is held by the tires


def test_geometry_derivation_by_hand(nominal):
    g = nominal.geometry
    sym = derive_geometry(nominal)
    a1 = g.a1_m.value
    assert sym["a"] == pytest.approx(a1 - g.b_a1_m.value)
    assert sym["b"] == pytest.approx(g.b_a2_m.value - a1)
    assert sym["d"] == pytest.approx(g.b_a3_m.value - a1)
    assert sym["i"] == pytest.approx(g.b_fw_m.value - a1)
    # the cab mounts lie n ahead and p behind the cab CG: together the mount spacing
    assert sym["n"] + sym["p"] == pytest.approx(g.b_cr_m.value - g.b_cf_m.value)
    # trailer: axle distances from its CG add up to the stations from the fifth wheel
    assert sym["e"] + sym["f"] == pytest.approx(g.b_a4_m.value)
    assert sym["e"] + sym["h"] == pytest.approx(g.b_a5_m.value)
    # axle 1 lies a ahead of the tractor CG, axle 3 d behind: the tractor beam span
    m = build_model(nominal)
    assert m.params["xt_axle3"][0] == pytest.approx(sym["a"] + sym["d"])
    # road delays: axle 5 behind axle 1 = (fifth wheel - axle 1) + (axle 5 - fifth wheel)
    assert m.axle_distance_m[0, 4] == pytest.approx(
        (g.b_fw_m.value - g.b_a1_m.value) + g.b_a5_m.value)


def test_beam_roots_and_mode_shape_identities():
    assert beta_l("free_pinned") == pytest.approx(3.9266, abs=1e-4)
    assert beta_l("free_free") == pytest.approx(4.7300, abs=1e-4)
    # free-free: orthogonal to rigid heave and pitch; ∫X''² = β⁴∫X² (span = l)
    b = beam_mode("free_free", 5.0, 5.0)
    x_shape = b.shape
    assert quad(x_shape, 0, 5)[0] == pytest.approx(0.0, abs=1e-8)
    assert quad(lambda x: x * x_shape(x), 0, 5)[0] == pytest.approx(0.0, abs=1e-7)
    ints = b.integrals(2.5)
    beta = b.beta_l / 5.0
    assert ints["Xpp2"] == pytest.approx(beta**4 * ints["X2"], rel=1e-9)
    assert ints["X2"] == pytest.approx(quad(lambda x: x_shape(x) ** 2, 0, 5)[0], rel=1e-10)
    # pinned-free: zero at the pin, and ∫X''² = β⁴∫X² too
    p = beam_mode("pinned_free", 12.0, 12.0)
    assert float(p.shape(0.0)) == pytest.approx(0.0, abs=1e-12)
    pi = p.integrals(6.0)
    assert pi["Xpp2"] == pytest.approx((p.beta_l / 12.0) ** 4 * pi["X2"], rel=1e-9)
    # free-pinned tractor: zero at the pin (the fifth wheel)
    t = beam_mode("free_pinned", 4.0, 5.0)
    assert float(t.shape(4.0)) == pytest.approx(0.0, abs=1e-9)


def test_gravity_loads_sum_to_gross_weight(all_option_models):
    cfgs, m = all_option_models
    st = static_analysis(m)
    for i, c in enumerate(cfgs):
        ms = c.mass
        trailer = ms.trailer_loaded_kg if c.options.trailer_load == "loaded" else (
            ms.trailer_unloaded_kg)
        total = (ms.seat_kg.value + ms.cab_kg.value + ms.engine_kg.value
                 + ms.tractor_frame_kg.value + trailer.value
                 + sum(getattr(ms, f"axle{k}_kg").value for k in range(1, 6)))
        assert st.gross_weight_N[i] == pytest.approx(total * GRAVITY_M_S2, rel=1e-12)
        assert st.axle_load_N[i].sum() == pytest.approx(total * GRAVITY_M_S2, rel=1e-8)


def test_static_moment_balance_of_trailer(nominal):
    """Moments about the king pin: the trailer springs carry the weight of the uniformly
    distributed trailer mass, whose centroid is mid-span (MODEL.md's ∫ρA g (a − x) dx)."""
    m = build_model(nominal)
    st = static_analysis(m)
    x_cg = 0.5 * nominal.geometry.b_a5_m.value
    x4, x5 = nominal.geometry.b_a4_m.value, nominal.geometry.b_a5_m.value
    w_tlr = nominal.mass.trailer_loaded_kg.value * GRAVITY_M_S2
    # forces of the trailer suspensions on the trailer body (N), from the static solution
    f4 = (m.elements["axle4"].k_N_per_m * (m.elements["axle4"].g @ st.X_m[0]))[0]
    f5 = (m.elements["axle5"].k_N_per_m * (m.elements["axle5"].g @ st.X_m[0]))[0]
    assert f4 * x4 + f5 * x5 == pytest.approx(w_tlr * x_cg, rel=1e-6)


def test_rigid_lift_gives_unit_static_gain(nominal_model):
    """A static unit lift of the road under every axle lifts every body by 1, no pitch."""
    m = nominal_model
    x = np.linalg.solve(m.K[0], m.Br[0] @ np.ones(5))  # K is ill-conditioned: 1e-8 here
    heave = [IDX[n] for n in ("zs", "zc", "ze", "zt", "ztlr", "z1", "z2", "z3", "z4", "z5")]
    np.testing.assert_allclose(x[heave], 1.0, rtol=0, atol=1e-8)
    np.testing.assert_allclose(x[[IDX["thc"], IDX["tht"], IDX["thtlr"], IDX["qt"],
                                  IDX["qtlr"]]], 0.0, atol=1e-8)


def test_ride_height_change_when_every_spring_doubles(nominal):
    """Linear statics: doubling every stiffness halves every static deflection, so the
    ride-height change is minus half the base frame deflection, axle by axle."""
    from ride_env.static import ride_height_change

    keys = [k for k in nominal.params() if k.endswith("_k_N_per_m") or k.endswith("k_scale")]
    stiff = nominal.with_values({
        **{k: 2.0 * nominal.get(k) for k in keys},
        "frames.tractor_beaming_hz": np.sqrt(2.0) * nominal.get("frames.tractor_beaming_hz"),
        "frames.trailer_beaming_hz": np.sqrt(2.0) * nominal.get("frames.trailer_beaming_hz"),
    })
    s0 = static_analysis(build_model(nominal))
    s1 = static_analysis(build_model(stiff))
    dh = ride_height_change(s0, s1)[0]
    np.testing.assert_allclose(dh, -0.5 * s0.frame_deflection_at_axle_m[0], rtol=1e-6)
    np.testing.assert_allclose(s1.axle_load_N, s0.axle_load_N, rtol=1e-6)


def test_modes_match_thesis_facts(nominal_model, thesis):
    modes = modal_analysis(nominal_model)[0]
    seat = [m for m in modes if m.dominant[0] == "zs"]
    assert len(seat) == 1  # the seat mode is the seat and driver on the seat spring
    rigid = max(modes, key=lambda m: m.f_hz)
    assert rigid.f_hz < 1e5
    fw = [m for m in modes if m.f_damped_hz * 2 * np.pi == pytest.approx(
        thesis["fifth_wheel_mode_imag_rad_s"], rel=1e-4)]
    assert len(fw) == 1  # the calibrated penalty stiffness reproduces the thesis's pair
    tlr_beam = [m for m in modes if "qtlr" in m.dominant]
    trc_beam = [m for m in modes if "qt" in m.dominant and m.f_hz < 100]
    assert tlr_beam[0].f_hz > thesis["beaming_input_hz"]  # slightly above its input
    assert trc_beam[0].f_hz < thesis["beaming_input_hz"]  # shifted below by coupling


def test_mass_matrix_not_positive_definite_is_a_config_error(nominal):
    from ride_env import ConfigError

    bad = nominal.with_values({"mass.tractor_frame_pitch_inertia_kg_m2": 10.0})
    with pytest.raises(ConfigError, match=r"not positive definite.*tractor_frame_pitch_inertia"):
        build_model(bad)


def test_shipped_derived_configs_load():
    from ride_env import list_configs

    names = list_configs()
    assert "nominal" in names
    for n in names:
        build_model(load_config(n))


def test_penalty_spring_modes_are_flagged_as_constraint_artefacts(nominal_model):
    """The rigid connections' penalty springs give two kHz 'modes' (cab front and fifth
    wheel rigid in the nominal vehicle): flagged, and left out of the analysis' table."""
    from ride_env.commands.analyze import analyze

    modes = modal_analysis(nominal_model)[0]
    flagged = [m.f_hz for m in modes if m.constraint]
    assert len(flagged) == 2 and min(flagged) > 1000.0
    assert all(m.f_hz < 100.0 for m in modes if not m.constraint)
    # with the fifth wheel and cab suspended there is no rigid connection: nothing flagged
    soft = build_model(load_config("nominal", overrides={
        "options.fifth_wheel": "suspension", "options.cab_suspension": "full"}))
    assert not any(m.constraint for m in modal_analysis(soft)[0])
    report = analyze(load_config("nominal"), "exact")
    assert max(m["f_hz"] for m in report["modes"]) < 100.0
    assert report["constraint_modes_hz"] == pytest.approx(sorted(flagged))


def test_a_rigid_fifth_wheels_stroke_is_flagged_and_left_out_of_the_report():
    """The conventional (rigid) fifth wheel's 'stroke' is its penalty spring's nanometres."""
    from ride_env.commands.analyze import analyze, format_report

    rigid = analyze(load_config("nominal"), "exact")
    assert rigid["fifth_wheel_rigid"] is True and rigid["fifth_wheel_stroke_rms_m"] < 1e-6
    assert "fifth-wheel stroke RMS: none (a rigid fifth wheel" in format_report(rigid)
    soft = analyze(load_config("adjusted_fifth_wheel"), "exact")
    assert soft["fifth_wheel_rigid"] is False and soft["fifth_wheel_stroke_rms_m"] > 1e-4
    mm = soft["fifth_wheel_stroke_rms_m"] * 1e3
    assert f"fifth-wheel stroke RMS: {mm:.3f} mm" in format_report(soft)
