"""Issue 21: the Kalman filter of the LQG against python-control and its own prediction,
the LQG against the full-state law, the condensed full-state law on moved stations, and
the sensor skyhook's leaky integrator against its closed form."""

from __future__ import annotations

import numpy as np
import pytest

from ride_env.envs.core import RideBatch
from ride_env.envs.scenarios import validation_scenarios
from ride_env.envs.tasks import make_task
from ride_env_agents.classical import LeakyIntegrator, SkyhookSensor
from ride_env_agents.evaluation import ControllerSpec, rollout
from ride_env_agents.iso_lqr import ClippedISOLQR, condensation, slow_projection
from ride_env_agents.lqg import LQGISO, _sensor_rows, kalman_gain, sensor_model
from ride_env_agents.lqr import ClippedLQR

control = pytest.importorskip("control")


@pytest.fixture(scope="module")
def seat_sensor_model():
    task = make_task("SeatDamper", observation_version=1, full_state=False)
    core = RideBatch(task, 1)
    _, outs = _sensor_rows(core)
    sm = sensor_model(core.model, ("seat",), outs, dt_s=core.dt_s, n_sub=10, speed_m_s=22.5,
                      rate_pole_hz=5.0)[0]
    sigma = np.array([r.scale for i, r in enumerate(core.obs_table)
                      if i in _sensor_rows(core)[0]]) * 0.025
    Qn = sm.G @ np.diag(sm.Qw) @ sm.G.T
    nq = sm.T.shape[1]
    Qn[nq:sm.n_x, nq:sm.n_x] += np.eye(nq) * 3e-3**2
    return sm, Qn, np.diag(sigma**2)


def test_kalman_gain_matches_python_control(seat_sensor_model):
    sm, Qn, Rn = seat_sensor_model
    P, M = kalman_gain(sm.A, sm.C, Qn, Rn, scale=sm.scale)
    # python-control's predictor gain L = A P Cᵀ (C P Cᵀ + R)⁻¹ and its P (the prior)
    L, Pc, _ = control.dlqe(sm.A, np.eye(sm.n_e), sm.C, Qn, Rn)
    L = np.asarray(L)
    Pc = np.asarray(Pc)
    np.testing.assert_allclose(sm.A @ M, L, rtol=1e-4, atol=1e-6 * np.abs(L).max())
    np.testing.assert_allclose(P, Pc, rtol=1e-4, atol=1e-6 * np.abs(Pc).max())
    rad = np.abs(np.linalg.eigvals((np.eye(sm.n_e) - M @ sm.C) @ sm.A)).max()
    assert rad < 1.0


def test_estimate_error_covariance_matches_prediction(seat_sensor_model):
    """Simulate the filter's own model with its noises: the sample covariance of the
    prior error matches P within sampling error (the larger variances)."""
    sm, Qn, Rn = seat_sensor_model
    P, M = kalman_gain(sm.A, sm.C, Qn, Rn, scale=sm.scale)
    rng = np.random.default_rng(0)
    n_e = sm.n_e
    assert np.allclose(Qn, np.diag(np.diag(Qn))) and np.allclose(Rn, np.diag(np.diag(Rn)))
    sq, sr = np.sqrt(np.diag(Qn)), np.sqrt(np.diag(Rn))
    n_run, n_steps, burn = 40, 600, 200
    x = np.zeros((n_run, n_e))
    xh = np.zeros((n_run, n_e))
    errs = []
    for k in range(n_steps):
        x = x @ sm.A.T + rng.standard_normal((n_run, n_e)) * sq
        xp = xh @ sm.A.T
        if k >= burn:
            errs.append(x - xp)
        y = x @ sm.C.T + rng.standard_normal((n_run, Rn.shape[0])) * sr
        xh = xp + (y - xp @ sm.C.T) @ M.T
    e = np.concatenate(errs)
    var = e.var(axis=0)
    sc = np.sqrt(np.diag(P))
    es = e / sc
    w = np.linalg.solve(P / np.outer(sc, sc), es.T)
    assert abs(np.mean(np.einsum("ij,ji->i", es, w)) / n_e - 1.0) < 0.05
    d = np.diag(P)
    # the road rates, the seat's and the cab's velocity and the seat's stroke direction:
    # 40 runs × 400 correlated samples, allow 15 %
    ir = np.arange(sm.i_r.start, sm.i_r.stop)
    nq = sm.T.shape[1]
    idx = [*ir, nq + 0, nq + 1]
    np.testing.assert_allclose(var[idx], d[idx], rtol=0.15)
    # and a scalar summary of the whole error: the mean of e P⁻¹ e over samples is n_e
    # (the predicted error's Mahalanobis norm), within 5 %


def _rollout_pair(task_name: str, n: int = 4) -> tuple[float, float]:
    scen = validation_scenarios(n, make_task(task_name))
    t = make_task(task_name, episode_s=8.0)
    full = rollout(t, ControllerSpec("f", lambda c: ClippedISOLQR(c, rho=0.1, q_stroke=0.1),
                                     full_state=True, observation_version=1), scen)
    lqg = rollout(t, ControllerSpec("l", lambda c: LQGISO(c, rho=0.1, q_stroke=0.1),
                                    full_state=False, observation_version=1), scen)
    return (float(full.metrics[t.target_metric].mean()),
            float(lqg.metrics[t.target_metric].mean()))


def test_lqg_without_noise_approaches_the_full_state_law():
    full, lqg = _rollout_pair("SeatDamper")
    assert lqg <= full * 1.06, (full, lqg)


def test_condensation_is_a_projection_on_the_constraints():
    task = make_task("SeatDamper", full_state=True, observation_version=1)
    core = RideBatch(task, 1)
    T, masters = condensation(core.model)
    assert T.shape == (15, 13) and len(masters) == 13
    for e in ("cab_front", "fifth_wheel"):
        np.testing.assert_allclose(core.model.elements[e].g[0] @ T, 0.0, atol=1e-12)
    P = slow_projection(core.model)[0]
    np.testing.assert_allclose(P @ P, P, atol=1e-12)


@pytest.mark.parametrize("law", ["clipped_iso_lqr", "clipped_lqr"])
def test_condensed_full_state_law_survives_moved_stations(law):
    """Designed on the nominal, run on a vehicle with the fifth wheel and the frame CG at
    the ends of their ranges: the law without condensation is worse than passive there,
    the condensed one keeps most of its nominal gain (and is unchanged on the nominal), for
    the ISO LQR and the plain clipped LQR of issue 5 alike."""
    nom_task = make_task("SeatDamper", full_state=True, observation_version=1)
    nom = RideBatch(nom_task, 1)
    scen = validation_scenarios(4, make_task("SeatDamper"))
    if law == "clipped_iso_lqr":
        cls, params = ClippedISOLQR, {"rho": 0.01, "q_stroke": 0.1, "road_pole_hz": 0.02}
    else:
        cls, params = ClippedLQR, {"rho": 3.16, "q_stroke": 0.1, "w_x": 1.0}
    out = {}
    for lab, ov in (("nominal", ()), ("moved", (("geometry.b_fw_m", 5.2),
                                                 ("geometry.a1_m", 3.0)))):
        t = make_task("SeatDamper", episode_s=8.0, overrides=ov)
        from ride_env_agents.tuning import make_spec
        pas = rollout(t, make_spec("passive"), scen).metrics["a_wz_m_s2"].mean()
        for slow in (False, True):
            spec = ControllerSpec("x", lambda c, s=slow: cls(nom, **params, slow_state=s),
                                  full_state=True, observation_version=1)
            out[lab, slow] = rollout(t, spec, scen).metrics["a_wz_m_s2"].mean() / pas
    assert abs(out["nominal", True] - out["nominal", False]) < 0.01 * out["nominal", False]
    assert out["moved", False] > 1.0  # the failure of issue 21
    assert out["moved", True] < 0.75  # fixed: at least 25 % below passive


def test_leaky_integrator_sine_amplitude_and_phase():
    fs, fc, f = 100.0, 0.3, 2.0
    li = LeakyIntegrator(fc, fs)
    t = np.arange(4000) / fs
    x = np.sin(2 * np.pi * f * t)
    v = np.array([li(np.array([[xi]]))[0, 0] for xi in x])
    tail = slice(2000, None)  # steady state (the transient decays with 1/ω_c ≈ 0.5 s)
    # least-squares amplitude and phase of the output sine
    basis = np.stack([np.sin(2 * np.pi * f * t[tail]), np.cos(2 * np.pi * f * t[tail])], 1)
    (a, b), *_ = np.linalg.lstsq(basis, v[tail], rcond=None)
    amp, ph = np.hypot(a, b), np.arctan2(b, a)
    H = li.response(f)
    np.testing.assert_allclose(amp, abs(H), rtol=1e-6)
    np.testing.assert_allclose(ph, np.angle(H), atol=1e-6)
    # and the continuous leaky integrator 1/(jω + ω_c) within the bilinear map's warping
    w, wc = 2 * np.pi * f, 2 * np.pi * fc
    Hc = 1.0 / (1j * w + wc)
    np.testing.assert_allclose(abs(H), abs(Hc), rtol=0.01)
    np.testing.assert_allclose(np.angle(H), np.angle(Hc), atol=0.02)


def test_skyhook_sensor_runs_on_sensors_and_beats_passive():
    scen = validation_scenarios(4, make_task("SeatDamper"))
    t = make_task("SeatDamper", episode_s=8.0)
    from ride_env_agents.tuning import make_spec
    pas = rollout(t, make_spec("passive"), scen).metrics["a_wz_m_s2"]
    sky = rollout(t, make_spec("skyhook_sensor"), scen).metrics["a_wz_m_s2"]
    assert np.mean(sky / pas) < 0.95
    with pytest.raises(ValueError, match="sensor observation"):
        SkyhookSensor(RideBatch(make_task("SeatDamper", full_state=True), 1))


# ---------------------------------------------------------------- issue 21, part 3
def test_estimated_stroke_rate_beats_the_stroke_rate_sensor():
    """Under the datasheet noise (stroke rate σ 0.023 m/s) the filter's stroke rate
    (``rate_source="estimate"``) is closer to the simulator's true seat stroke rate than
    the sensor reading is, on a vehicle the filter was not designed on (the fifth wheel
    slid): the reason the fleet law commands from it."""
    from ride_env.envs.sensors import sigma
    from ride_env_agents.evaluation import SENSORS

    task = make_task("SeatDamper", observation_version=1, full_state=False, episode_s=6.0,
                     overrides=(("geometry.b_fw_m", 5.25),), **SENSORS)
    design = RideBatch(make_task("SeatDamper", observation_version=1, full_state=False,
                                 **SENSORS), 1)
    n = 3
    core = RideBatch(task, n)
    lqg = LQGISO(design, rho=0.01, q_stroke=0.1, rate_source="estimate")
    scen = validation_scenarios(n, task, 2)  # iso_c among them
    rngs = [np.random.default_rng(s) for s, _ in scen]
    obs = core.reset(list(range(n)), rngs, [o for _, o in scen])
    lqg.reset()
    i_true = core.sample_index["seat_stroke_rate"]
    i_obs = [r.name for r in core.obs_table].index("seat_stroke_rate")
    scale = core.obs_table[i_obs].scale
    err_est, err_meas = [], []
    true = np.zeros(n)
    for k in range(task.episode_steps):
        c = lqg(obs, core.load_index)
        if k > 50:  # after the filter's transient
            err_est.append(lqg.last_stroke_rate[:, 0] - true)
            err_meas.append(obs[:, i_obs] * scale - true)
        obs, *_ = core.step(c, rngs)
        true = core.last_samples[:, i_true, -1]
    rms_meas = float(np.sqrt(np.mean(np.square(err_meas))))
    rms_est = float(np.sqrt(np.mean(np.square(err_est))))
    assert rms_meas == pytest.approx(sigma("seat_stroke_rate"), rel=0.1)  # the sensor's σ
    assert rms_est < 0.9 * rms_meas, (rms_est, rms_meas)  # measured: 0.019 against 0.023


@pytest.mark.parametrize(("gain", "power"), [(20.0, 1.0), (1500.0, 3.0)])
def test_usage_schedule_matches_its_closed_form(gain, power):
    """The stroke-weight factor (1 + q_stroke_gain (σ_u̇/0.1)²)(1 + g (ū²)^p), ū² the
    exponential running mean of the largest (Δ/Δmax)², computed here by hand from the
    inputs, picks the nearest gain of the log grid 1 … 1000."""
    task = make_task("SeatDamper", observation_version=1, full_state=False)
    core = RideBatch(task, 1)
    lqg = LQGISO(core, rho=0.01, q_stroke=0.1, usage_gain=gain, usage_tau_s=1.0,
                 usage_power=power)
    assert lqg.adaptive and lqg._factors is not None  # scheduled on the usage alone
    n = 3
    lqg._ensure(n)
    lim = task.dampers[0].stroke_limit_m
    a = np.exp(-1.0 / (task.control_hz * 1.0))
    rng = np.random.default_rng(1)
    strokes = rng.uniform(-1.0, 1.0, (40, n, 1)) * lim * np.array([0.05, 0.4, 0.9])[:, None]
    xhat = np.zeros((n, lqg._A.shape[1]))
    mean = strokes[0, :, 0] ** 2 / lim**2
    grid = np.geomspace(1.0, 1e3, 13)
    for k, s in enumerate(strokes):
        idx = lqg._gain_index(xhat, s)
        if k:
            mean = a * mean + (1 - a) * s[:, 0] ** 2 / lim**2
        f = 1.0 + gain * mean**power
        expect = np.abs(np.log(grid)[None, :] - np.log(f)[:, None]).argmin(axis=1)
        np.testing.assert_array_equal(idx, expect)
    assert idx[2] > idx[0]  # the member using more of its stroke gets the stiffer gain
    with pytest.raises(ValueError, match="usage_gain"):
        LQGISO(core, usage_gain=-1.0)
    with pytest.raises(ValueError, match="rate_source"):
        LQGISO(core, rate_source="oracle")
    with pytest.raises(ValueError, match="design_vehicle"):
        LQGISO(core, design_vehicle="fleet_held_out")


def test_fleet_centre_is_a_training_vehicle_inside_the_fleet():
    """The design vehicle ``fleet_train_mean``: every drawn parameter at its mean over the
    training fleet (recomputed here from the fleet), inside the fleet's spread, passing the
    static checks; the same whatever fleet the task simulates (it never reads it)."""
    from ride_env.config import load_config
    from ride_env.fleet import check_vehicle, named_fleet
    from ride_env_agents.lqg import design_core, fleet_centre

    task = make_task("SeatDamper", observation_version=1, full_state=False)
    centre = dict(fleet_centre(task))
    train = named_fleet("fleet_train", task.config, task.overrides)
    vals = {k: np.array([dict(v)[k] for v in train.vehicles]) for k in centre}
    for k, v in centre.items():
        assert v == pytest.approx(vals[k].mean()) and vals[k].min() <= v <= vals[k].max()
    assert check_vehicle(load_config(task.config), centre) is None
    core = RideBatch(task, 1)
    from types import SimpleNamespace

    held = SimpleNamespace(task=make_task(task, vehicles="fleet_held_out"))  # only its task
    d1, d2 = design_core(core, "fleet_train_mean"), design_core(held, "fleet_train_mean")
    assert d1 is d2  # cached: one design vehicle, not the simulated one
    assert not np.allclose(d1.model.M, core.model.M)


def test_stationary_start_gains(seat_sensor_model):
    """The time-varying gains of the stationary start: P₀ solves the Lyapunov equation of
    the filter's model, the first gain is P₀'s Kalman gain, and the sequence reaches the
    steady-state gain of :func:`kalman_gain` (the same Riccati equation, solved apart)."""
    from scipy import linalg

    from ride_env_agents.lqg import START_STEPS, start_gains

    sm, Qn, Rn = seat_sensor_model
    seq = start_gains(sm, Qn, Rn)
    assert seq.shape[0] == START_STEPS
    t = sm.scale
    P0 = linalg.solve_discrete_lyapunov(sm.A * (t[None, :] / t[:, None]),
                                        Qn / np.outer(t, t)) * np.outer(t, t)
    np.testing.assert_allclose(sm.A @ P0 @ sm.A.T + Qn, P0, rtol=1e-6,
                               atol=1e-9 * np.abs(P0).max())
    M0 = P0 @ sm.C.T @ np.linalg.inv(sm.C @ P0 @ sm.C.T + Rn)
    np.testing.assert_allclose(seq[0], M0, rtol=1e-6, atol=1e-9 * np.abs(M0).max())
    _, M = kalman_gain(sm.A, sm.C, Qn, Rn, scale=sm.scale)
    err = np.abs(seq - M[None]).max(axis=(1, 2)) / np.abs(M).max()
    assert err[0] > 1e-2  # the start is not the steady state
    assert err[100] > 1e-3 and err[-1] < 1e-4  # within START_STEPS it is


def test_stationary_start_changes_only_the_first_seconds():
    """``filter_start="stationary"`` moves the first control steps' estimate, not the
    law after the gains have converged: a 7-s episode's coefficients agree with the
    steady start's after 6 s (the filter forgets its start) and differ at the start."""
    from ride_env_agents.evaluation import cell_scenarios, cell_task

    task = make_task(cell_task("SeatDamper", "sensors", "fleet", split="train"),
                     episode_s=7.0)
    scen = cell_scenarios(2, task, roads="validation")
    out = {}
    for start in ("steady", "stationary"):
        cs = []

        def build(core, start=start, cs=cs):
            law = LQGISO(core, rho=0.01, q_stroke=0.05, filter_start=start)
            orig = law.coefficients

            def record(obs, config_index=None):
                c = orig(obs, config_index)
                cs.append(np.clip(c, law.c_min, law.c_max))
                return c

            law.coefficients = record
            return law

        rollout(task, ControllerSpec("lqg", build, full_state=False, observation_version=1),
                scen)
        out[start] = np.array(cs)
    a, b = out["steady"], out["stationary"]
    assert np.abs(a[:20] - b[:20]).max() > 1.0  # N s/m: the start differs
    late = np.abs(a[600:] - b[600:])
    assert late.mean() < 0.01 * np.abs(a[:20] - b[:20]).mean()
    with pytest.raises(ValueError, match="filter_start"):
        LQGISO(RideBatch(make_task("SeatDamper", observation_version=1, full_state=False), 1),
               filter_start="cold")
