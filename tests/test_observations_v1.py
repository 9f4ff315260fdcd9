"""Version-1 (Markov) observations against the quantities they are computed from, each
recomputed independently: road heights from the road profile itself, ISO filter states by
scipy's ``sosfilt`` over the recorded accelerations, axle sensors from the state and the
equations of motion."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest
from scipy import signal

import ride_env  # noqa: F401  (registers the ids)
from ride_env.envs import RideBatch, make_task, observation_table
from ride_env.iso2631 import discrete_weighting_sos
from ride_env.model import N_AXLES, N_DOF

SHORT = {"episode_s": 0.2, "warmup_s": 0.3, "exact_road": False}


def _names(task):
    return [r.name for r in observation_table(task)]


def _run(task, n_steps, seed=3, action=None):
    core = RideBatch(task, 1, record_samples=True)
    rngs = [np.random.default_rng(seed)]
    obs = [core.reset([0], rngs, [{"road": "iso_c", "speed_m_s": 25.0}])[0]]
    samples = []
    a = core.passive_action("loaded")[None] if action is None else action
    for _ in range(n_steps):
        o, *_ = core.step(a, rngs)
        obs.append(o[0])
        samples.append(core.last_samples[0].copy())
    return core, np.array(obs, dtype=float), np.concatenate(samples, axis=1)


def _entries(task, obs, prefix):
    names = _names(task)
    scale = np.array([r.scale for r in observation_table(task)])
    idx = [i for i, n in enumerate(names) if n.startswith(prefix)]
    return obs[:, idx] * scale[idx], [names[i] for i in idx]


def test_v1_full_state_extends_v0_and_keeps_its_entries():
    t0 = make_task("AllDampers", full_state=True, **SHORT)
    t1 = make_task(t0, observation_version=1)
    n_wk = discrete_weighting_sos("Wk", 1000.0).shape[0]
    n_wd = discrete_weighting_sos("Wd", 1000.0).shape[0]
    assert len(_names(t1)) == len(_names(t0)) + 2 * N_AXLES + 2 * (n_wk + n_wd)
    _, o0, _ = _run(t0, 4)
    _, o1, _ = _run(t1, 4)
    # same physics, same state entries, same speed and previous actions
    np.testing.assert_array_equal(o0[:, :2 * N_DOF], o1[:, :2 * N_DOF])
    np.testing.assert_array_equal(o0[:, -5:], o1[:, -5:])


def test_v1_road_heights_and_rates_are_the_road_profile_under_each_axle():
    task = make_task("SeatDamper", full_state=True, observation_version=1, **SHORT)
    core, obs, _ = _run(task, 6)
    h, names = _entries(task, obs, "road_height")
    height = h[:, [not n.endswith("_rate") for n in names]]
    rate = h[:, [n.endswith("_rate") for n in names]]
    road = core.sim.road  # the episode's road (exact_road=False: read from the profile)
    dt, n_sub = core.dt_s, task.steps_per_action
    for step in range(obs.shape[0]):
        k = step * n_sub
        ref = road.heights(np.array([k - 1]), 2, dt)[:, 0]  # (2, 5): steps k-1, k
        # observations are float32: 1e-7 relative
        np.testing.assert_allclose(height[step], ref[1], rtol=3e-7, atol=1e-12)
        np.testing.assert_allclose(rate[step], (ref[1] - ref[0]) / dt, rtol=1e-5, atol=1e-7)
    assert np.ptp(height[:, 0]) > 0  # the road moves under the truck


def test_v1_filter_states_continue_scipy_sosfilt_over_the_recorded_accelerations():
    task = make_task("SeatDamper", full_state=True, observation_version=1, **SHORT)
    rng = np.random.default_rng(0)
    action = rng.uniform(-1, 1, (1, 1))  # any fixed action: the filter sees what happens
    core, obs, y = _run(task, 5, action=action)
    idx = core.sample_index
    for key, weighting, source in (("driver_vertical_acc_wk", "Wk", "driver_vertical_acc"),
                                   ("driver_longitudinal_acc_wd", "Wd",
                                    "driver_longitudinal_acc")):
        z, _ = _entries(task, obs, key + "_z")
        sos = discrete_weighting_sos(weighting, task.physics_hz)
        zi = z[0].reshape(sos.shape[0], 2)
        acc = y[idx[source]]
        out, zf = signal.sosfilt(sos, acc, zi=zi)
        # the start state comes from a float32 observation: its rounding decays through
        # the filter, so compare at float32 precision
        np.testing.assert_allclose(out, y[idx[key]], rtol=1e-5, atol=1e-6)
        np.testing.assert_allclose(zf.reshape(-1), z[-1], rtol=1e-5, atol=1e-6)
        # and after each control step
        n_sub = task.steps_per_action
        _, z3 = signal.sosfilt(sos, acc[:3 * n_sub], zi=zi)
        np.testing.assert_allclose(z3.reshape(-1), z[3], rtol=1e-5, atol=1e-6)


def test_v1_axle_sensors_follow_from_the_state_and_the_equations_of_motion():
    kw = dict(SHORT)
    ts = make_task("CabDampers", observation_version=1, **kw)
    tf = make_task(ts, full_state=True)
    core, o_s, _ = _run(ts, 4)
    _, o_f, _ = _run(tf, 4)  # same seed and actions: the same physics
    X = o_f[:, :N_DOF] * 0.01
    Xd = o_f[:, N_DOF:2 * N_DOF] * 0.1
    m = core.model.select([0])
    strokes, _ = _entries(ts, o_s, "axle")
    for n in range(1, N_AXLES + 1):
        g = m.elements[f"axle{n}"].g[0]
        np.testing.assert_allclose(strokes[:, n - 1], X @ g, rtol=1e-5, atol=1e-9)
    # M Ẍ = −C Ẋ − K X + Br u + Ar u̇ (passive commands: no semi-active force), with the
    # road and its central-difference rate (the simulator's u̇ at a sample) from the profile
    road = core.sim.road
    dt, n_sub = core.dt_s, ts.steps_per_action
    acc = np.stack([_entries(ts, o_s, f"z{n}_acc")[0][:, 0] for n in range(1, N_AXLES + 1)],
                   axis=1)
    for step in range(1, o_s.shape[0]):
        k = step * n_sub
        u3 = road.heights(np.array([k - 1]), 3, dt)[:, 0]  # steps k-1, k, k+1
        u, ud = u3[1], (u3[2] - u3[0]) / (2 * dt)
        rhs = -m.C[0] @ Xd[step] - m.K[0] @ X[step] + m.Br[0] @ u + m.Ar[0] @ ud
        xdd = np.linalg.solve(m.M[0], rhs)
        np.testing.assert_allclose(acc[step], xdd[-N_AXLES:], rtol=1e-4, atol=1e-6)


@pytest.mark.parametrize("name", ["SeatDamper", "AllDampers"])
def test_v1_ids_make_version_1_observations(name):
    env = gym.make(f"ride_env/{name}-v1", episode_s=0.1, warmup_s=0.2)
    assert env.unwrapped.task.observation_version == 1
    assert env.observation_space.shape == (len(_names(env.unwrapped.task)),)
    obs, _ = env.reset(seed=0)
    assert obs.shape == env.observation_space.shape and np.all(np.isfinite(obs))
    assert gym.make(f"ride_env/{name}-v0").unwrapped.task.observation_version == 0


def test_sensor_table_matches_the_vector_with_several_dampers():
    task = make_task("AllDampers", **SHORT)
    core, obs, _ = _run(task, 2)
    names = _names(task)
    scale = np.array([r.scale for r in observation_table(task)])
    tf = make_task(task, full_state=True)
    _, o_f, _ = _run(tf, 2)
    X = o_f[:, :N_DOF] * 0.01
    m = core.model.select([0])
    for d in task.dampers:
        i = names.index(f"{d.element}_stroke")
        np.testing.assert_allclose(obs[:, i] * scale[i], X @ m.elements[d.element].g[0],
                                   rtol=1e-5, atol=1e-9)


def test_bad_observation_version_is_refused():
    with pytest.raises(ValueError, match="observation_version must be one of 0, 1"):
        make_task("SeatDamper", observation_version=2)
    with pytest.raises(ValueError, match="observation_version"):
        make_task("SeatDamper", observation_version=True)


def test_preview_sensor_reads_the_road_ahead_of_axle_1():
    """preview k = the road under axle 1 k·preview_step_s later. Reference: the exact
    axle-1 series the simulator reads (each harmonic phase-shifted, no interpolation),
    while the sensor interpolates the road's spatial grid."""
    task = make_task("SeatDamperPreview", full_state=True, episode_s=0.2, warmup_s=0.3,
                     exact_road=True)
    assert task.preview_points == 50
    core, obs, _ = _run(task, 3)
    pv, names = _entries(task, obs, "preview")
    assert names[0] == "preview1" and len(names) == 50
    road, dt, n_sub = core.sim.road, core.dt_s, task.steps_per_action
    series, n_t = road.axle_z_m[0, :, 0], int(road.axle_n_t[0])  # axle 1, one period
    per = round(task.preview_step_s / dt)
    scale = np.abs(series).max()
    for step in range(obs.shape[0]):
        k = step * n_sub
        ahead = series[(k + per * np.arange(1, 51)) % n_t]
        np.testing.assert_allclose(pv[step], ahead, rtol=0, atol=1e-6 * scale)
    # and the next control step's preview1 is this step's road one point further on
    np.testing.assert_allclose(pv[1, :-1], pv[0, 1:], rtol=3e-7, atol=1e-12)


def test_preview_noise_and_bad_preview_settings():
    task = make_task("SeatDamperPreview", full_state=True, episode_s=0.2, warmup_s=0.3,
                     exact_road=False)
    _, clean, _ = _run(task, 2)
    _, noisy, _ = _run(make_task(task, preview_noise_m=0.002), 2)
    pc, _ = _entries(task, clean, "preview")
    pn, _ = _entries(task, noisy, "preview")
    d = pn - pc
    assert 0.001 < d.std() < 0.003  # about the 2 mm asked for
    np.testing.assert_array_equal(clean[:, :30], noisy[:, :30])  # the rest is unchanged
    with pytest.raises(ValueError, match="whole multiple"):
        make_task("SeatDamper", preview_s=0.105, preview_step_s=0.01)
    with pytest.raises(ValueError, match="preview_noise_m >= 0"):
        make_task("SeatDamper", preview_s=0.1, preview_noise_m=-1.0)
