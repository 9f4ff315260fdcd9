"""ISO 2631-1 weighting in the simulator: discrete filters at the physics rate vs analog.

Oracle: the analog weightings |W(f)| of ISO 2631-1 Annex A (ride_env.iso2631) and the
analytic steady state of a sinusoidal road, so that the measured ratio of weighted to
unweighted amplitude is the discrete filter's gain at that frequency.
"""

from __future__ import annotations

import numpy as np
import pytest

from ride_env import build_model, iso2631, load_config
from ride_env.frequency import frequency_response
from ride_env.model import N_DOF
from ride_env.sim import RoadInput, Simulator


@pytest.fixture(scope="module")
def model():
    return build_model(load_config("nominal"))


def _sine_run(model, f_hz: float, dt: float, periods: int):
    V = float(model.speed_m_s[0])
    w = 2 * np.pi * f_hz
    n_rec = round(periods / f_hz / dt)
    warm = 10.0
    n_t = round(warm / dt) + n_rec + 10
    k = np.arange(n_t)
    u = np.sin(w * (k[:, None] * dt - model.axle_distance_m[0][None, :] / V))
    road = RoadInput.from_axle_series(u, dt, V, model.axle_distance_m)
    A, Bu, Bdu = (a[0] for a in model.state_space())
    b = np.exp(-1j * w * model.axle_distance_m[0] / V)
    xhat = np.linalg.solve(1j * w * np.eye(2 * N_DOF) - A, (Bu + 1j * w * Bdu) @ b)
    outs = ("driver_vertical_acc", "driver_vertical_acc_wk", "driver_longitudinal_acc",
            "driver_longitudinal_acc_wd", "trailer_vertical_acc", "trailer_vertical_acc_wk")
    sim = Simulator(model, dt, outputs=outs)
    sim.reset(road, x0=np.imag(xhat))
    return sim.simulate(n_rec * dt, warmup_s=warm)


def _amplitude(y: np.ndarray, t: np.ndarray, f_hz: float) -> float:
    w = 2 * np.pi * f_hz
    basis = np.stack([np.sin(w * t), np.cos(w * t)], axis=1)
    coef, *_ = np.linalg.lstsq(basis, y, rcond=None)
    return float(np.hypot(*coef))


@pytest.mark.parametrize("f_hz", [0.2, 1.0, 4.0, 12.5, 40.0])
def test_discrete_weighting_matches_analog_within_1_percent(model, f_hz):
    r = _sine_run(model, f_hz, 1e-3, periods=max(4, round(4 * f_hz)))
    t = r.t_s + r.t0_s[0]
    for raw, weighted, name in (("driver_vertical_acc", "driver_vertical_acc_wk", "Wk"),
                                ("driver_longitudinal_acc", "driver_longitudinal_acc_wd", "Wd"),
                                ("trailer_vertical_acc", "trailer_vertical_acc_wk", "Wk")):
        gain = _amplitude(r[weighted][0], t, f_hz) / _amplitude(r[raw][0], t, f_hz)
        assert gain == pytest.approx(float(iso2631.weighting_magnitude(name, f_hz)), rel=0.01)
    # the running weighted RMS of a sinusoid: |W| |H| / √2 (analytic H)
    H = frequency_response(model, ["driver_vertical_acc", "trailer_vertical_acc"],
                           np.array([f_hz])).H[0, :, 0]
    wk = float(iso2631.weighting_magnitude("Wk", f_hz))
    assert r.weighted_rms["driver_a_wz"][0] == pytest.approx(wk * abs(H[0]) / np.sqrt(2),
                                                             rel=0.01)
    assert r.weighted_rms["trailer_a_wz"][0] == pytest.approx(wk * abs(H[1]) / np.sqrt(2),
                                                              rel=0.01)


@pytest.mark.parametrize("dt", [1e-3, 5e-4, 1 / 500])
def test_filters_at_the_physics_rate_are_within_1_percent_over_the_band(dt):
    for name in ("Wk", "Wd"):
        assert iso2631.discrete_weighting_error(name, 1.0 / dt) < 0.01


def test_too_coarse_a_step_is_rejected_for_iso_filters(model):
    with pytest.raises(ValueError, match="too coarse for the ISO 2631-1"):
        Simulator(model, 1 / 300)
    Simulator(model, 1 / 300, iso_filters=False, outputs=("driver_vertical_acc",))
    with pytest.raises(ValueError, match="iso_filters=True"):
        Simulator(model, iso_filters=False, outputs=("driver_vertical_acc_wk",))


def test_weighted_outputs_equal_sosfilt_of_the_unweighted_signal():
    """The engine's lifted ISO cascade, over any mix of block lengths, gives
    ``scipy.signal.sosfilt`` of the recorded unweighted signal to round-off (the cascade
    runs in the direct form, so Wd's poles near z = 1 cost no accuracy)."""
    from scipy import signal

    from ride_env import build_model, load_config
    from ride_env.sim import Simulator, random_road

    model = build_model(load_config("nominal"))
    road = random_road(model, "iso_c", 6.0, 1e-3, np.random.default_rng(2), n_batch=2)
    outs = ["driver_vertical_acc", "driver_vertical_acc_wk", "driver_longitudinal_acc",
            "driver_longitudinal_acc_wd"]
    sim = Simulator(model, 1e-3, outputs=outs, chunk_steps=16)
    sim.reset(road, x0="quasi_static")
    parts = [sim.step(n_steps=m).y for m in [10, 64, 1, 7, 33, 300] * 5]
    y = np.concatenate(parts, axis=-1)
    for src, w, name in ((0, 1, "Wk"), (2, 3, "Wd")):
        sos = iso2631.discrete_weighting_sos(name, 1000.0)
        ref = signal.sosfilt(sos, y[:, src], axis=-1)
        np.testing.assert_allclose(y[:, w], ref, rtol=0, atol=1e-10 * np.abs(ref).max())
