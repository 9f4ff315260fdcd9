"""The clipped ISO-weighted LQR: its filter realisation against scipy, its Riccati solver
against scipy's, its limits (no control → passive), and that it rides better than the
continuous LQR on the reward it is designed for."""

from __future__ import annotations

import numpy as np
import pytest
from scipy import linalg, signal

from ride_env.envs import RideBatch, make_task, validation_scenarios
from ride_env.iso2631 import discrete_weighting_sos, sos_state_space
from ride_env_agents.evaluation import rollout
from ride_env_agents.iso_lqr import ClippedISOLQR, dare_doubling, iso_lqr_design
from ride_env_agents.tuning import make_spec


@pytest.mark.parametrize("weighting", ["Wk", "Wd"])
def test_sos_state_space_is_scipy_sosfilt(weighting):
    sos = discrete_weighting_sos(weighting, 1000.0)
    A, B, C, D = sos_state_space(sos)
    rng = np.random.default_rng(1)
    x = rng.standard_normal(400)
    zi = rng.standard_normal((sos.shape[0], 2))
    y_ref, zf_ref = signal.sosfilt(sos, x, zi=zi)
    z = zi.reshape(-1).copy()
    y = np.empty_like(x)
    for k, w in enumerate(x):
        y[k] = C @ z + D * w
        z = A @ z + B * w
    np.testing.assert_allclose(y, y_ref, rtol=1e-10, atol=1e-12)
    np.testing.assert_allclose(z, zf_ref.reshape(-1), rtol=1e-10, atol=1e-12)


def test_doubling_riccati_equals_scipy_with_a_cross_term():
    rng = np.random.default_rng(2)
    n, m = 8, 2
    A = rng.standard_normal((n, n))
    A *= 0.95 / np.abs(np.linalg.eigvals(A)).max()
    B = rng.standard_normal((n, m))
    L = rng.standard_normal((n + m, n + m))
    J = L @ L.T + 0.1 * np.eye(n + m)  # [[Q, N], [Nᵀ, R]] positive definite
    Q, N, R = J[:n, :n], J[:n, n:], J[n:, n:]
    P = dare_doubling(A, B, Q, R, N)
    np.testing.assert_allclose(P, linalg.solve_discrete_are(A, B, Q, R, s=N), rtol=1e-8,
                               atol=1e-10)


def _core(name="SeatDamper", **kw):
    task = make_task(name, full_state=True, observation_version=1, episode_s=0.2,
                     warmup_s=0.3, **kw)
    core = RideBatch(task, 2)
    rngs = [np.random.default_rng(s) for s in (0, 1)]
    obs = core.reset([0, 1], rngs, [{"trailer_load": "loaded"}, {"trailer_load": "unloaded"}])
    return core, obs


def test_without_control_authority_the_law_commands_the_passive_damper():
    core, obs = _core()
    ctrl = ClippedISOLQR(core, rho=1e9, q_stroke=0.1)
    c = ctrl.coefficients(obs)
    np.testing.assert_allclose(c, ctrl.c_nom[core.config_index], rtol=1e-3)
    # and a cheap force moves it away
    assert np.abs(ClippedISOLQR(core, rho=1e-3).coefficients(obs) - c).max() > 10.0


def test_gain_shapes_and_stroke_factors():
    core, _ = _core("AllDampers")
    lim = np.array([d.stroke_limit_m for d in core.task.dampers])
    k1 = iso_lqr_design(core.model, ctrl_elements(core), core.c_max, lim, dt_s=core.dt_s,
                        n_sub=core.n_sub, rho=0.01, q_stroke=[0.1, 0.1, 0.1, 0.2])
    kf = iso_lqr_design(core.model, ctrl_elements(core), core.c_max, lim, dt_s=core.dt_s,
                        n_sub=core.n_sub, rho=0.01, q_stroke=[0.1, 0.1, 0.1, 0.2],
                        stroke_factors=[1.0, 3.0])
    assert k1.shape == (2, 4, kf.shape[-1]) and kf.shape[:3] == (2, 2, 4)
    np.testing.assert_allclose(kf[:, 0], k1, rtol=1e-6, atol=1e-9)
    assert not np.allclose(kf[:, 1], k1)
    with pytest.raises(ValueError, match="one value per damper"):
        iso_lqr_design(core.model, ctrl_elements(core), core.c_max, lim, dt_s=core.dt_s,
                       n_sub=core.n_sub, rho=0.01, q_stroke=[0.1, 0.2])


def ctrl_elements(core):
    return tuple(d.element for d in core.task.dampers)


def test_needs_version_1_full_state_observations():
    task = make_task("SeatDamper", full_state=True, episode_s=0.2, warmup_s=0.3)
    with pytest.raises(ValueError, match="observation_version=1"):
        ClippedISOLQR(RideBatch(task, 1))
    with pytest.raises(ValueError, match="rho must be finite and > 0"):
        ClippedISOLQR(_core()[0], rho=0.0)
    with pytest.raises(ValueError, match="q_stroke_gain"):
        ClippedISOLQR(_core()[0], q_stroke_gain=-1.0)
    assert make_spec("clipped_iso_lqr").observation_version == 1


def test_rides_better_than_the_continuous_lqr_on_its_own_cost():
    """On a few validation episodes the ISO design beats the unweighted continuous LQR of
    the same weights (the cost it is designed for is the reward's)."""
    task = make_task("SeatDamper", episode_s=4.0)
    scen = validation_scenarios(6, task)
    tgt = task.target_metric
    passive = rollout(task, make_spec("passive"), scen).metrics[tgt]
    lqr = rollout(task, make_spec("clipped_lqr", {"rho": 3.16, "q_stroke": 0.1, "w_x": 0.0}),
                  scen).metrics[tgt]
    iso = rollout(task, make_spec("clipped_iso_lqr", {"rho": 0.1, "q_stroke": 0.1,
                                                      "w_x": 0.0}), scen).metrics[tgt]
    assert np.mean(iso / passive) < np.mean(lqr / passive) - 0.03
    assert np.mean(iso / passive) < 0.75


def test_road_severity_adaptation_spends_less_stroke_on_rough_roads():
    task = make_task("SeatDamper", episode_s=3.0, roads=("iso_c",))
    scen = [(500_000 + i, {"road": "iso_c", "speed_m_s": 30.0, "trailer_load": "loaded"})
            for i in range(3)]
    base = {"rho": 0.01, "q_stroke": 0.03, "w_x": 0.0}
    fixed = rollout(task, make_spec("clipped_iso_lqr", base), scen)
    adapt = rollout(task, make_spec("clipped_iso_lqr", {**base, "q_stroke_gain": 1.0}), scen)
    assert adapt.metrics["seat_stroke_rms_m"].mean() < 0.97 * fixed.metrics[
        "seat_stroke_rms_m"].mean()


def test_preview_design_adds_the_preview_points_as_states():
    core, _ = _core()
    lim = np.array([d.stroke_limit_m for d in core.task.dampers])
    kw = {"dt_s": core.dt_s, "n_sub": core.n_sub, "rho": 0.1, "q_stroke": 0.1}
    k0 = iso_lqr_design(core.model, ctrl_elements(core), core.c_max, lim, **kw)
    k5 = iso_lqr_design(core.model, ctrl_elements(core), core.c_max, lim, preview_steps=5,
                        **kw)
    assert k5.shape[-1] == k0.shape[-1] + 5
    # the preview changes the gains on the road under axle 1 and adds its own
    assert np.abs(k5[..., -5:]).max() > 0.0


def test_preview_lqr_uses_the_road_ahead_to_ride_better():
    from ride_env_agents.iso_lqr import PreviewISOLQR

    task = make_task("SeatDamperPreview", episode_s=4.0)
    scen = validation_scenarios(6, task)
    tgt = task.target_metric
    p = {"rho": 0.1, "q_stroke": 0.1, "w_x": 0.0}
    base = rollout(task, make_spec("clipped_iso_lqr", p), scen).metrics
    prev = rollout(task, make_spec("preview_iso_lqr", p), scen).metrics
    better = prev[tgt] / base[tgt]
    stroke = prev["seat_stroke_rms_m"] / base["seat_stroke_rms_m"]
    assert np.mean(better) < 1.0 or np.mean(stroke) < 0.97
    with pytest.raises(ValueError, match="preview sensor"):
        PreviewISOLQR(_core()[0])
    core = RideBatch(make_task("SeatDamperPreview", full_state=True, preview_step_s=0.02,
                               episode_s=0.2, warmup_s=0.3), 1)
    with pytest.raises(ValueError, match="one control step"):
        PreviewISOLQR(core)
