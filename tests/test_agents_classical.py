"""Classical semi-active controllers (agents/classical.py): hand-computed actions on known
states, sign cases, the body/base split of g, ADD's finite difference, rollouts, bad
parameters."""

from __future__ import annotations

import json

import numpy as np
import pytest

from ride_env.envs import RideEnv, RideVectorEnv
from ride_env.model import IDX, N_DOF
from ride_env_agents import (
    ADD,
    CONTROLLERS,
    Groundhook,
    Hybrid,
    MixedSHADD,
    Passive,
    SkyhookContinuous,
    SkyhookOnOff,
    element_points,
    element_sign,
)

SHORT = {"full_state": True, "episode_s": 0.1, "warmup_s": 0.1}
SEAT = (200.0, 4000.0)  # seat c_min, c_max (N s/m)
CAB = (1500.0, 20000.0)


@pytest.fixture(scope="module")
def seat_env():
    return RideEnv("SeatDamper", **SHORT)


@pytest.fixture(scope="module")
def cab_env():
    return RideEnv("CabDampers", **SHORT)


@pytest.fixture(scope="module")
def fw_env():
    return RideEnv("FifthWheelDamper", **SHORT)


def action_of(c, c_range):
    """The inverse of the env's linear map."""
    lo, hi = c_range
    return 2.0 * (c - lo) / (hi - lo) - 1.0


def obs_with_rates(env, **rates):
    """One full-state observation with the given coordinate rates (m/s or rad/s)."""
    o = np.zeros(env.core.obs_dim)
    for name, v in rates.items():
        o[N_DOF + IDX[name]] = v / 0.1  # rates are observed / 0.1
    return o[None].astype(np.float32)


def test_seat_g_is_the_documented_one(seat_env):
    # the hand computations below use: seat g = zs − zc − 0.15 θc, i.e. body = zs and
    # base (the cab point under the seat) = zc + 0.15 θc
    g = seat_env.core.model.elements["seat"].g[0]
    expected = np.zeros(N_DOF)
    expected[[IDX["zs"], IDX["zc"], IDX["thc"]]] = [1.0, -1.0, -0.15]
    np.testing.assert_allclose(g, expected, atol=1e-12)


@pytest.mark.parametrize("task", ["SeatDamper", "CabDampers", "FifthWheelDamper"])
def test_body_minus_base_reproduces_g(task):
    model = RideEnv(task, **SHORT).core.model
    for element in ("seat", "cab_front", "cab_rear", "fifth_wheel"):
        g = model.elements[element].g  # the oracle
        g_body, g_base = element_points(model, element)
        s = element_sign(element)
        np.testing.assert_allclose(s * (g_body - g_base), g, atol=1e-12)
        assert g_body.shape == g_base.shape == g.shape
        heave = {"seat": "zs", "fifth_wheel": "ztlr"}.get(element, "zc")
        np.testing.assert_allclose(g_body[:, IDX[heave]], 1.0)
        np.testing.assert_allclose(g_base[:, IDX["zc" if element == "seat" else "zt"]], 1.0)
        assert not np.any((g_body != 0) & (g_base != 0))  # disjoint coordinate owners
    assert element_sign("seat") == 1.0 and element_sign("fifth_wheel") == -1.0
    with pytest.raises(ValueError, match="not controllable"):
        element_sign("tire1")


def test_fifth_wheel_relative_velocity_is_minus_deflection_rate(fw_env):
    ctrl = SkyhookOnOff.for_env(fw_env)
    o = obs_with_rates(fw_env, ztlr=0.2)  # trailer up 0.2 m/s, tractor at rest
    vb, va, vr = ctrl.velocities(o)
    np.testing.assert_allclose([vb[0, 0], va[0, 0], vr[0, 0]], [0.2, 0.0, 0.2], atol=1e-7)
    g = fw_env.core.model.elements["fifth_wheel"].g[0]
    xd = o[0, N_DOF:2 * N_DOF].astype(np.float64) * 0.1
    np.testing.assert_allclose(vr[0, 0], -(g @ xd), atol=1e-7)  # v_rel = −Δ̇
    np.testing.assert_array_equal(ctrl(o), [[1.0]])  # v_body·v_rel > 0: c_max


def test_passive(seat_env, cab_env):
    ctrl = Passive.for_env(seat_env, c_N_s_per_m=1140.0)
    o = np.zeros((3, seat_env.core.obs_dim), dtype=np.float32)
    a = ctrl(o)
    assert a.shape == (3, 1) and a.dtype == np.float32
    np.testing.assert_allclose(a, action_of(1140.0, SEAT), rtol=1e-6)  # = −0.505263
    default = Passive.for_env(seat_env)  # the nominal passive coefficient
    np.testing.assert_allclose(default(o)[0], seat_env.passive_action(), rtol=1e-6)
    cab = Passive.for_env(cab_env, c_N_s_per_m=[7062.0, 8000.0])
    np.testing.assert_allclose(cab(np.zeros((1, cab_env.core.obs_dim)))[0],
                               [action_of(7062.0, CAB), action_of(8000.0, CAB)], rtol=1e-6)
    # Passive ignores the state: it works on sensor observations too
    Passive.for_env(RideEnv("SeatDamper", episode_s=0.1, warmup_s=0.1), c_N_s_per_m=500.0)


def test_skyhook_on_off(seat_env):
    ctrl = SkyhookOnOff.for_env(seat_env)
    # v_body = 0.2, v_base = 0.1: v_rel = 0.1, v_body·v_rel > 0 -> c_max -> +1
    np.testing.assert_array_equal(ctrl(obs_with_rates(seat_env, zs=0.2, zc=0.1)), [[1.0]])
    # v_body = 0.2, v_base = 0.3: v_rel = −0.1 < 0 -> c_min -> −1
    np.testing.assert_array_equal(ctrl(obs_with_rates(seat_env, zs=0.2, zc=0.3)), [[-1.0]])
    # v_body = −0.2, v_base = 0.1: v_rel = −0.3, product > 0 -> c_max
    np.testing.assert_array_equal(ctrl(obs_with_rates(seat_env, zs=-0.2, zc=0.1)), [[1.0]])


def test_skyhook_continuous(seat_env):
    sat = SkyhookContinuous.for_env(seat_env, c_sky_N_s_per_m=2000.0)
    # v_body = 0.2, v_rel = 0.1: c = min(4000, 2000·0.2/0.1 = 4000) = c_max -> +1
    np.testing.assert_allclose(sat(obs_with_rates(seat_env, zs=0.2, zc=0.1)), [[1.0]], atol=1e-6)
    ctrl = SkyhookContinuous.for_env(seat_env, c_sky_N_s_per_m=1000.0)
    # c = 1000·0.2/0.1 = 2000 -> a = 2·1800/3800 − 1 = −0.0526316
    np.testing.assert_allclose(ctrl(obs_with_rates(seat_env, zs=0.2, zc=0.1)),
                               [[2 * 1800 / 3800 - 1]], atol=1e-5)
    # with cab pitch 0.2 rad/s: v_base = 0.1 + 0.15·0.2 = 0.13, v_rel = 0.07,
    # c = 1000·0.2/0.07 = 2857.14 -> a = 2·2657.14/3800 − 1 = 0.398496
    np.testing.assert_allclose(ctrl(obs_with_rates(seat_env, zs=0.2, zc=0.1, thc=0.2)),
                               [[action_of(1000 * 0.2 / 0.07, SEAT)]], atol=1e-5)
    # v_body = −0.2, v_rel = −0.3: c = 1000·0.2/0.3 = 666.67 -> a = −0.754386
    np.testing.assert_allclose(ctrl(obs_with_rates(seat_env, zs=-0.2, zc=0.1)),
                               [[2 * (666.6667 - 200) / 3800 - 1]], atol=1e-5)
    # v_body·v_rel < 0 -> c_min; v_rel = 0 -> c_min
    np.testing.assert_array_equal(ctrl(obs_with_rates(seat_env, zs=0.2, zc=0.3)), [[-1.0]])
    np.testing.assert_array_equal(ctrl(obs_with_rates(seat_env, zs=0.1, zc=0.1)), [[-1.0]])


def test_skyhook_continuous_two_dampers(cab_env):
    # cab_front g = zc − 0.9 θc − (zt − 2.95 θt + 3.375 qt); cab_rear body = zc + 1.1 θc
    ctrl = SkyhookContinuous.for_env(cab_env, c_sky_N_s_per_m=5000.0)
    o = obs_with_rates(cab_env, zc=0.2, thc=0.1, zt=0.05)
    # front: v_body = 0.2 − 0.09 = 0.11, v_rel = 0.06, c = 5000·0.11/0.06 = 9166.67
    # rear:  v_body = 0.2 + 0.11 = 0.31, v_rel = 0.26, c = 5000·0.31/0.26 = 5961.54
    expected = [2 * (9166.667 - 1500) / 18500 - 1, 2 * (5961.538 - 1500) / 18500 - 1]
    np.testing.assert_allclose(ctrl(o)[0], expected, atol=1e-5)
    # zt = 0.2: front v_rel = 0.11 − 0.2 = −0.09 -> off; rear v_rel = 0.11 -> on
    onoff = SkyhookOnOff.for_env(cab_env)
    np.testing.assert_array_equal(onoff(obs_with_rates(cab_env, zc=0.2, thc=0.1, zt=0.2)),
                                  [[-1.0, 1.0]])


def test_groundhook(seat_env):
    ctrl = Groundhook.for_env(seat_env, c_ground_N_s_per_m=3000.0)
    # v_body = 0, v_base = 0.1: v_rel = −0.1, −v_base·v_rel = 0.01 > 0,
    # c = 3000·(−0.1)/(−0.1) = 3000 -> a = 2·2800/3800 − 1 = 0.473684
    np.testing.assert_allclose(ctrl(obs_with_rates(seat_env, zc=0.1)),
                               [[2 * 2800 / 3800 - 1]], atol=1e-5)
    # v_body = 0.2, v_base = 0.1: v_rel = 0.1, −v_base·v_rel < 0 -> c_min
    np.testing.assert_array_equal(ctrl(obs_with_rates(seat_env, zs=0.2, zc=0.1)), [[-1.0]])


def test_hybrid(seat_env):
    ctrl = Hybrid.for_env(seat_env, alpha=0.25, c_h_N_s_per_m=2000.0)
    # v_body = 0.2, v_base = −0.1, v_rel = 0.3: σ_sh = 0.2, σ_gh = 0.1,
    # F = 2000·(0.25·0.2 + 0.75·0.1) = 250, c = 250/0.3 = 833.33 -> a = −0.666667
    np.testing.assert_allclose(ctrl(obs_with_rates(seat_env, zs=0.2, zc=-0.1)),
                               [[2 * (833.3333 - 200) / 3800 - 1]], atol=1e-5)
    # v_body = 0.2, v_base = 0.3, v_rel = −0.1: σ_sh = 0, σ_gh = −0.3,
    # F = 2000·0.75·(−0.3) = −450, c = 4500 -> clipped to c_max
    np.testing.assert_array_equal(ctrl(obs_with_rates(seat_env, zs=0.2, zc=0.3)), [[1.0]])
    np.testing.assert_array_equal(ctrl(obs_with_rates(seat_env, zs=0.1, zc=0.1)), [[-1.0]])
    # α = 1 is the continuous skyhook, α = 0 the groundhook (random states)
    o = np.random.default_rng(0).normal(0.0, 3.0, (50, seat_env.core.obs_dim))
    np.testing.assert_allclose(Hybrid.for_env(seat_env, alpha=1.0, c_h_N_s_per_m=900.0)(o),
                               SkyhookContinuous.for_env(seat_env, c_sky_N_s_per_m=900.0)(o))
    np.testing.assert_allclose(Hybrid.for_env(seat_env, alpha=0.0, c_h_N_s_per_m=900.0)(o),
                               Groundhook.for_env(seat_env, c_ground_N_s_per_m=900.0)(o))


def test_add_finite_difference_and_reset(seat_env):
    ctrl = ADD.for_env(seat_env)
    o1 = obs_with_rates(seat_env, zs=0.1, zc=0.05)
    o2 = obs_with_rates(seat_env, zs=0.15, zc=0.05)
    np.testing.assert_array_equal(ctrl(o1), [[-1.0]])  # no previous velocity: a_body = 0
    np.testing.assert_allclose(ctrl.last_body_acceleration, [[0.0]])
    # a_body = (0.15 − 0.1)·100 Hz = 5 m/s², v_rel = 0.1 -> a·v_rel > 0 -> c_max
    np.testing.assert_array_equal(ctrl(o2), [[1.0]])
    np.testing.assert_allclose(ctrl.last_body_acceleration, [[(0.15 - 0.1) * 100.0]], rtol=1e-5)
    # decelerating (a = −5 m/s²) with v_rel > 0 -> c_min
    np.testing.assert_array_equal(ctrl(o1), [[-1.0]])
    ctrl.reset()
    ctrl(o2)
    np.testing.assert_allclose(ctrl.last_body_acceleration, [[0.0]])
    # batch of two: reset only member 0
    ctrl.reset()
    ctrl(np.concatenate([o1, o1]))
    ctrl.reset(np.array([True, False]))
    np.testing.assert_array_equal(ctrl(np.concatenate([o2, o2])), [[-1.0], [1.0]])
    np.testing.assert_allclose(ctrl.last_body_acceleration, [[0.0], [5.0]], rtol=1e-5)
    with pytest.raises(ValueError, match="reset mask"):
        ctrl.reset([True, False, True])


def test_mixed_sh_add(seat_env):
    o_fast = obs_with_rates(seat_env, zs=0.2)
    o = obs_with_rates(seat_env, zs=0.15, zc=0.05)  # v_body = 0.15, v_rel = 0.1
    ctrl = MixedSHADD.for_env(seat_env, alpha_switch_rad_s=2 * np.pi)
    ctrl(o_fast)
    # a = (0.15 − 0.2)·100 = −5: a² − α²v² = 25 − 39.48·0.0225 > 0 -> ADD: a·v_rel < 0 -> off
    np.testing.assert_array_equal(ctrl(o), [[-1.0]])
    # a = 0 now: a² − α²v² < 0 -> skyhook: v_body·v_rel > 0 -> on
    np.testing.assert_array_equal(ctrl(o), [[1.0]])
    slow = MixedSHADD.for_env(seat_env, alpha_switch_rad_s=100.0)
    slow(o_fast)
    # 25 − 10000·0.0225 = −200 ≤ 0 -> skyhook -> on
    np.testing.assert_array_equal(slow(o), [[1.0]])


def test_vectorised_equals_row_by_row(cab_env):
    o = np.random.default_rng(1).normal(0.0, 2.0, (20, cab_env.core.obs_dim))
    for cls in (Passive, SkyhookOnOff, SkyhookContinuous, Groundhook, Hybrid):
        ctrl = cls.for_env(cab_env)
        rows = np.concatenate([ctrl(o[i:i + 1]) for i in range(len(o))])
        np.testing.assert_array_equal(ctrl(o), rows)


@pytest.mark.parametrize("task", ["SeatDamper", "CabDampers", "FifthWheelDamper", "AllDampers"])
def test_rollouts_finite_and_in_range(task):
    env = RideVectorEnv(2, task, **SHORT)
    for name, cls in CONTROLLERS.items():
        ctrl = cls.for_env(env)
        obs, _ = env.reset(seed=3)
        for _ in range(12):  # crosses an autoreset
            a = ctrl(obs)
            assert a.shape == (2, env.core.n_act) and a.dtype == np.float32
            assert np.all(a >= -1.0) and np.all(a <= 1.0), name
            obs, rew, _, trunc, info = env.step(a)
            assert np.all(np.isfinite(rew)), name
            assert not np.any(info.get("action_clipped", False)), name
            ctrl.reset(trunc)
        d = ctrl.describe()
        assert d["controller"] == name
        json.dumps(d)


def test_bad_parameters_and_inputs(seat_env, cab_env):
    with pytest.raises(ValueError, match="c_N_s_per_m"):
        Passive.for_env(seat_env, c_N_s_per_m=-1.0)
    with pytest.raises(ValueError, match="range"):
        Passive.for_env(seat_env, c_N_s_per_m=5000.0)
    with pytest.raises(ValueError, match="one value per damper"):
        Passive.for_env(cab_env, c_N_s_per_m=[2000.0, 3000.0, 4000.0])
    with pytest.raises(ValueError, match="c_sky_N_s_per_m"):
        SkyhookContinuous.for_env(seat_env, c_sky_N_s_per_m=-10.0)
    with pytest.raises(ValueError, match="c_ground_N_s_per_m"):
        Groundhook.for_env(seat_env, c_ground_N_s_per_m=-10.0)
    with pytest.raises(ValueError, match=r"alpha must be in \[0, 1\]"):
        Hybrid.for_env(seat_env, alpha=1.5)
    with pytest.raises(ValueError, match=r"alpha must be in \[0, 1\]"):
        Hybrid.for_env(seat_env, alpha=-0.1)
    with pytest.raises(ValueError, match="c_h_N_s_per_m"):
        Hybrid.for_env(seat_env, alpha=0.5, c_h_N_s_per_m=-1.0)
    with pytest.raises(ValueError, match="alpha_switch_rad_s"):
        MixedSHADD.for_env(seat_env, alpha_switch_rad_s=-1.0)
    sensors = RideEnv("SeatDamper", episode_s=0.1, warmup_s=0.1)
    for cls in (SkyhookOnOff, SkyhookContinuous, Groundhook, Hybrid, ADD, MixedSHADD):
        with pytest.raises(ValueError, match="full_state=True"):
            cls.for_env(sensors)
    with pytest.raises(ValueError, match="RideEnv"):
        SkyhookOnOff.for_env(object())
    with pytest.raises(ValueError, match="observations must have shape"):
        SkyhookOnOff.for_env(seat_env)(np.zeros((2, 5)))


def test_load_dependent_fifth_wheel_rows(fw_env):
    # the trailer point's pitch coefficient depends on the trailer load (CG position)
    g = fw_env.core.model.elements["fifth_wheel"].g
    assert not np.allclose(g[0], g[1])
    ctrl = SkyhookOnOff.for_env(fw_env)
    o = np.zeros((3, fw_env.core.obs_dim))
    o[:, N_DOF + IDX["thtlr"]] = 1.0  # trailer pitch rate 0.1 rad/s, all else at rest
    with pytest.raises(ValueError, match="config_index"):
        ctrl(o)  # batch of 3, bound env has 1: the load must be given
    _, _, vr = ctrl.velocities(o, config_index=[0, 1, 0])
    g_body, _ = element_points(fw_env.core.model, "fifth_wheel")
    np.testing.assert_allclose(vr[:, 0], 0.1 * g_body[[0, 1, 0], IDX["thtlr"]])
