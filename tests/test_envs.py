"""The Gymnasium and SB3 environments: API checkers, determinism, lockstep equality with
single envs, pickling, bad actions, passive equivalence, and a PPO smoke run."""

from __future__ import annotations

import pickle
import warnings

import gymnasium as gym
import numpy as np
import pytest

import ride_env
from ride_env.envs import ENV_IDS, EVAL_SEED_BASE, RideEnv, RideVectorEnv, evaluation_scenarios

SHORT = {"episode_s": 0.1, "warmup_s": 0.5}  # 10 control steps: autoresets come quickly


def test_ids_registered_on_import():
    assert len(ENV_IDS) == 10  # -v0 and -v1 of four tasks, -v0 of the two preview tasks
    assert {e.rsplit("-", 1)[1] for e in ENV_IDS} == {"v0", "v1"}
    for env_id in ENV_IDS:
        assert env_id in gym.registry
        assert gym.spec(env_id).vector_entry_point is not None


@pytest.mark.parametrize("env_id", ENV_IDS)
def test_gymnasium_and_sb3_checkers_pass_without_warnings(env_id):
    from gymnasium.utils.env_checker import check_env
    from stable_baselines3.common.env_checker import check_env as sb3_check_env

    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        env = gym.make(env_id, episode_s=1.0, warmup_s=0.5)
        check_env(env.unwrapped, skip_render_check=True)
        sb3_check_env(env.unwrapped, warn=True)
    messages = [str(w.message) for w in caught]
    if env_id.replace("-v0", "-v1") in ENV_IDS and env_id.endswith("-v0"):
        # Gymnasium's own notice that a newer version exists
        old = [m for m in messages if "is out of date" in m and "`v1`" in m]
        assert len(old) == 1
        messages = [m for m in messages if m not in old]
    assert messages == []


def _rollout(env, seed, n, actions):
    obs, _ = env.reset(seed=seed)
    out = [obs]
    rewards = []
    for i in range(n):
        obs, r, term, trunc, _ = env.step(actions[i])
        out.append(obs)
        rewards.append(r)
        assert not term
        if trunc:
            obs, _ = env.reset()
            out.append(obs)
    return np.array(out), np.array(rewards)


def test_same_seed_same_actions_same_trajectory():
    rng = np.random.default_rng(0)
    acts = rng.uniform(-1, 1, (25, 4)).astype(np.float32)
    a = _rollout(gym.make("ride_env/AllDampers-v0", sensor_noise=0.05, **SHORT), 7, 25, acts)
    b = _rollout(gym.make("ride_env/AllDampers-v0", sensor_noise=0.05, **SHORT), 7, 25, acts)
    np.testing.assert_array_equal(a[0], b[0])
    np.testing.assert_array_equal(a[1], b[1])
    c = _rollout(gym.make("ride_env/AllDampers-v0", sensor_noise=0.05, **SHORT), 8, 25, acts)
    assert not np.array_equal(a[0], c[0])


@pytest.mark.parametrize("mode", list(gym.vector.AutoresetMode))
def test_vector_env_equals_single_envs_in_lockstep_in_every_autoreset_mode(mode):
    """The native vector env against Gymnasium's SyncVectorEnv of single envs, in each of
    Gymnasium's three autoreset modes (next step: the default; same step: with
    ``final_obs``/``final_info``; disabled: ended members reset by ``reset_mask``)."""
    n, steps = 3, 25
    kw = dict(SHORT, sensor_noise=0.02)
    extra = {} if mode is gym.vector.AutoresetMode.NEXT_STEP else {"autoreset_mode": mode}
    vec = gym.make_vec("ride_env/CabDampers-v0", num_envs=n,
                       vectorization_mode="vector_entry_point", **kw, **extra)
    ref = gym.vector.SyncVectorEnv([lambda: RideEnv("CabDampers", **kw) for _ in range(n)],
                                   autoreset_mode=mode)
    assert vec.metadata["autoreset_mode"] == mode == vec.autoreset_mode
    o1, _ = vec.reset(seed=11)
    o2, _ = ref.reset(seed=11)
    np.testing.assert_allclose(o1, o2, rtol=1e-6, atol=1e-7)
    rng = np.random.default_rng(1)
    n_trunc = n_final = 0
    for _ in range(steps):
        a = rng.uniform(-1, 1, (n, 2)).astype(np.float32)
        r1 = vec.step(a)
        r2 = ref.step(a)
        np.testing.assert_allclose(r1[0], r2[0], rtol=1e-6, atol=1e-7)
        np.testing.assert_allclose(r1[1], r2[1], rtol=1e-6, atol=1e-9)
        np.testing.assert_array_equal(r1[2], r2[2])
        np.testing.assert_array_equal(r1[3], r2[3])
        assert ("final_obs" in r1[4]) == ("final_obs" in r2[4])
        if "final_obs" in r2[4]:
            np.testing.assert_array_equal(r1[4]["_final_obs"], r2[4]["_final_obs"])
            for i in np.flatnonzero(r2[4]["_final_obs"]):
                np.testing.assert_allclose(r1[4]["final_obs"][i], r2[4]["final_obs"][i],
                                           rtol=1e-6, atol=1e-7)
                np.testing.assert_allclose(r1[4]["final_info"]["a_v_m_s2"][i],
                                           r2[4]["final_info"]["a_v_m_s2"][i], rtol=1e-9)
                n_final += 1
        n_trunc += int(r1[3].sum())
        if mode is gym.vector.AutoresetMode.DISABLED and r1[3].any():
            mask = r1[3].copy()
            o1, _ = vec.reset(options={"reset_mask": mask})
            o2, _ = ref.reset(options={"reset_mask": mask})
            np.testing.assert_allclose(o1[mask], o2[mask], rtol=1e-6, atol=1e-7)
    assert n_trunc == 2 * n  # two autoresets of every member were compared
    assert n_final == (2 * n if mode is gym.vector.AutoresetMode.SAME_STEP else 0)


def test_vector_env_with_autoreset_disabled_refuses_to_step_an_ended_member():
    vec = gym.make_vec("ride_env/SeatDamper-v0", num_envs=2,
                       autoreset_mode=gym.vector.AutoresetMode.DISABLED, **SHORT)
    vec.reset(seed=0)
    for _ in range(10):
        trunc = vec.step(np.zeros((2, 1), np.float32))[3]
    assert trunc.all()
    with pytest.raises(gym.error.ResetNeeded, match=r"members \[0, 1\] have ended.*reset_mask"):
        vec.step(np.zeros((2, 1), np.float32))
    with pytest.raises(ValueError, match="autoreset_mode must be one of"):
        gym.make_vec("ride_env/SeatDamper-v0", num_envs=2, autoreset_mode="sometimes")


def test_sb3_vecenv_equals_dummy_vec_env_in_lockstep_with_same_step_autoreset():
    from stable_baselines3.common.vec_env import DummyVecEnv

    from ride_env.envs.sb3 import RideSB3VecEnv

    n = 3
    ours = RideSB3VecEnv(n, "SeatDamper", **SHORT)
    ref = DummyVecEnv([lambda: RideEnv("SeatDamper", **SHORT) for _ in range(n)])
    ours.seed(5)
    ref.seed(5)
    np.testing.assert_allclose(ours.reset(), ref.reset(), rtol=1e-6, atol=1e-7)
    rng = np.random.default_rng(2)
    dones = 0
    for _ in range(23):
        a = rng.uniform(-1, 1, (n, 1)).astype(np.float32)
        o1, r1, d1, i1 = ours.step(a)
        o2, r2, d2, i2 = ref.step(a)
        np.testing.assert_allclose(o1, o2, rtol=1e-6, atol=1e-7)
        np.testing.assert_allclose(r1, r2, rtol=1e-5, atol=1e-7)
        np.testing.assert_array_equal(d1, d2)
        assert r1.dtype == np.float32 and o1.dtype == np.float32
        for a_info, b_info, done in zip(i1, i2, d1, strict=True):
            if done:
                dones += 1
                assert a_info["TimeLimit.truncated"] and b_info["TimeLimit.truncated"]
                np.testing.assert_allclose(a_info["terminal_observation"],
                                           b_info["terminal_observation"], rtol=1e-6, atol=1e-7)
    assert dones == 2 * n


def test_pickle_round_trip_continues_identically():
    env = RideEnv("FifthWheelDamper", **SHORT)
    env.reset(seed=3)
    env.step(np.array([0.3], np.float32))
    clone = pickle.loads(pickle.dumps(env))
    for a in (-0.5, 0.9, 0.1):
        x = env.step(np.array([a], np.float32))
        y = clone.step(np.array([a], np.float32))
        np.testing.assert_array_equal(x[0], y[0])
        assert x[1] == y[1]


def test_compiled_action_map_is_numpys_bit_for_bit():
    """The compiled action check and action → coefficient map against numpy's arithmetic
    (``c_min + (a + 1) half_span`` clipped), on random actions and the range's ends."""
    from ride_env.envs import _compiled

    rng = np.random.default_rng(3)
    c_min = np.array([300.0, 1500.0, 2.0e3, 1.0e4])
    c_max = np.array([3.0e3, 1.2e4, 2.5e4, 9.0e4])
    half = 0.5 * (c_max - c_min)
    a = np.vstack([rng.uniform(-1.0, 1.0, (200, 4)), np.full((1, 4), -1.0),
                   np.full((1, 4), 1.0), np.nextafter(np.ones((1, 4)), 0.0)])
    ref = np.clip(c_min + (a + 1.0) * half, c_min, c_max)
    assert np.array_equal(_compiled.coefficients(a, c_min, half, c_max), ref)
    assert _compiled.in_unit_box(a)
    for bad in (1.0 + 1e-12, -1.5, np.nan, np.inf):
        b = a.copy()
        b[7, 2] = bad
        assert not _compiled.in_unit_box(b)


def test_bad_actions_raise_or_clip_never_nan():
    env = RideEnv("SeatDamper", **SHORT)
    env.reset(seed=0)
    with pytest.raises(ValueError, match="not a finite number; actions must lie in"):
        env.step(np.array([np.nan], np.float32))
    with pytest.raises(ValueError, match=r"action must have 1 entries per environment"):
        env.step(np.zeros(3, np.float32))
    obs, r, _, _, info = env.step(np.array([7.0], np.float32))
    assert info["action_clipped"] is True and np.all(np.isfinite(obs)) and np.isfinite(r)
    c_max = env.task.dampers[0].c_max_N_s_per_m
    assert env.core.sim.command_N_s_per_m[0, 0] == pytest.approx(c_max)  # clipped to +1 = c_max


def test_reset_options_fix_the_scenario_and_bad_options_are_named():
    env = RideEnv("SeatDamper", **SHORT)
    _, info = env.reset(seed=1, options={"road": "iso_a", "speed_m_s": 22.0,
                                         "trailer_load": "unloaded"})
    assert info == {"road": "iso_a", "speed_m_s": 22.0, "trailer_load": "unloaded"}
    with pytest.raises(ValueError, match="unknown reset option 'speed'"):
        env.reset(options={"speed": 3})
    with pytest.raises(ValueError, match="road='mud' is not allowed"):
        env.reset(options={"road": "mud"})
    with pytest.raises(TypeError, match=r"unexpected keyword argument 'episode_len'.*Did you "
                                         "mean 'episode_s'"):
        RideEnv("SeatDamper", episode_len=3)
    scen = evaluation_scenarios(12)
    assert all(s >= EVAL_SEED_BASE for s, _ in scen) and len({s for s, _ in scen}) == 12
    assert {o["trailer_load"] for _, o in scen} == {"loaded", "unloaded"}


def test_passive_actions_equal_the_passive_simulator_and_the_frequency_domain():
    """Constant passive action: the episode's ISO metrics equal a passive simulation of the
    same road bit for bit and the frequency-domain values within the record's statistics;
    the mean comfort reward is −a_v²/a_ref²."""
    from ride_env.analysis import ride_metrics
    from ride_env.sim import Simulator, random_road

    kw = {"episode_s": 20.0, "warmup_s": 5.0}
    env = RideEnv("SeatDamper", **kw)
    env.reset(seed=EVAL_SEED_BASE, options={"road": "iso_c", "speed_m_s": 20.0,
                                            "trailer_load": "loaded"})
    a = env.passive_action()
    comfort = []
    trunc = False
    while not trunc:
        _, _, _, trunc, step_info = env.step(a)
        comfort.append(step_info["reward_comfort"])
    a_v_env = step_info["a_v_m_s2"]
    a_ref = env.task.reward_reference_m_s2
    assert np.mean(comfort) == pytest.approx(-(a_v_env / a_ref) ** 2, rel=1e-9)

    # the same road through a passive simulator (the env's generator stream: the scenario
    # draws first, then the road)
    core = env.core
    rng = gym.utils.seeding.np_random(EVAL_SEED_BASE)[0]
    core._draw(rng, None)
    road = random_road(core.model.select([0]), "iso_c", 25.0, 1e-3, rng, speed_m_s=20.0,
                       n_batch=1, exact_delays=True)
    sim = Simulator(core.model.select([0]))
    sim.reset(road)
    sim.simulate(20.0, warmup_s=5.0, record=False)
    ref = sim.weighted_rms()
    # equal but for the float32 rounding of the passive action (c differs by ~1e-7)
    assert a_v_env == pytest.approx(float(ref["driver_a_v"][0]), rel=1e-7)
    fd = ride_metrics(core.configs["loaded"].with_values({"operating.speed_m_s": 20.0}),
                      method="exact", road="iso_c")
    # 20 s of a 25 s periodic road: its mean square lies within about ±10 % of the full value
    assert a_v_env == pytest.approx(float(fd.driver_a_v[0]), rel=0.1)


def test_full_state_observation_and_sensor_noise():
    env = RideEnv("SeatDamper", full_state=True, **SHORT)
    obs, _ = env.reset(seed=0)
    assert obs.shape == (30 + 1 + 1,)
    np.testing.assert_allclose(obs[:15] * 0.01, env.core.sim.state[0, :15], rtol=1e-5,
                               atol=1e-9)
    noisy = RideEnv("SeatDamper", sensor_noise=0.5, **SHORT)
    clean = RideEnv("SeatDamper", **SHORT)
    o1, _ = noisy.reset(seed=4)
    o2, _ = clean.reset(seed=4)
    sensors = [i for i, r in enumerate(noisy.observation_table) if r.noisy]
    assert np.all(o1[sensors] != o2[sensors])
    rest = [i for i, r in enumerate(noisy.observation_table) if not r.noisy]
    np.testing.assert_array_equal(o1[rest], o2[rest])


def test_render_rgb_array():
    env = gym.make("ride_env/AllDampers-v0", render_mode="rgb_array", **SHORT)
    env.reset(seed=0)
    env.step(env.action_space.sample())
    img = env.render()
    assert img.dtype == np.uint8 and img.ndim == 3 and img.shape[2] == 3
    assert img.std() > 0
    # one frame per control step plays in real time; frames follow the motion and the
    # blitted frame equals a full redraw of the same state
    assert env.metadata["render_fps"] == env.unwrapped.task.control_hz
    for _ in range(5):
        env.step(env.action_space.sample())
    img2 = env.render()
    assert img2.shape == img.shape and np.any(img2 != img)
    from ride_env.plots.render import render_side_view

    fresh = render_side_view(env.unwrapped.core, 0, env.unwrapped._history)
    assert np.mean(np.abs(fresh.astype(int) - img2.astype(int))) < 1.0


def test_ppo_runs_end_to_end_on_the_batched_sb3_env(tmp_path):
    from stable_baselines3 import PPO
    from stable_baselines3.common.vec_env import VecNormalize

    from ride_env.envs.sb3 import RideSB3VecEnv

    venv = VecNormalize(RideSB3VecEnv(4, "SeatDamper", seed=0, episode_s=0.3, warmup_s=0.5))
    model = PPO("MlpPolicy", venv, n_steps=32, batch_size=64, n_epochs=1, seed=0, verbose=0,
                device="cpu")
    model.learn(total_timesteps=256)
    model.save(tmp_path / "ppo")
    venv.save(tmp_path / "vecnormalize.pkl")
    loaded = PPO.load(tmp_path / "ppo", device="cpu")
    obs = venv.reset()
    act, _ = loaded.predict(obs, deterministic=True)
    assert act.shape == (4, 1) and np.all(np.abs(act) <= 1.0 + 1e-6)


def test_vector_env_rejects_render_and_counts():
    with pytest.raises(ValueError, match="does not render"):
        RideVectorEnv(2, render_mode="rgb_array")
    with pytest.raises(ValueError, match="must be >= 1"):
        RideVectorEnv(0)
    assert ride_env.envs.TASKS["SeatDamper"].episode_steps == 2000


@pytest.mark.parametrize(("task", "kw"), [
    ("SeatDamper", {}), ("AllDampers", {}), ("AllDampers", {"observation_version": 1}),
    ("AllDampers", {"full_state": True, "observation_version": 1}),
    ("SeatDamper", {"sensor_noise": 0.05, "reward_weights": (1.0, 0.5)})])
def test_backends_give_the_same_env(task, kw):
    """Every observation mode, noise and reward weights: numba and numpy backends agree
    (to round-off: the products are summed in other orders, and the stiff longitudinal
    acceleration amplifies that to ~1e-10 of the Wd-weighted reward within a few steps,
    as a start ~1 ulp away does)."""
    fast = RideEnv(task, backend="numba", **kw, **SHORT)
    slow = RideEnv(task, backend="numpy", **kw, **SHORT)
    assert fast.core.sim.backend == "numba" and slow.core.sim.backend == "numpy"
    fast.reset(seed=9)
    slow.reset(seed=9)
    rng = np.random.default_rng(4)
    for _ in range(25):
        a = rng.uniform(-1.2, 1.2, fast.action_space.shape).astype(np.float32)
        x, y = fast.step(a), slow.step(a)
        np.testing.assert_allclose(x[0], y[0], rtol=1e-6, atol=1e-7)
        assert x[1] == pytest.approx(y[1], rel=1e-7, abs=1e-15)
        assert x[3] == y[3]
        assert x[4].keys() == y[4].keys()
        for key, value in y[4].items():
            if isinstance(value, str):
                assert x[4][key] == value
                continue
            np.testing.assert_allclose(np.asarray(x[4][key], dtype=float),
                                       np.asarray(value, dtype=float), rtol=1e-7, atol=1e-15,
                                       err_msg=key)
        if x[3]:
            fast.reset()
            slow.reset()


def test_env_pickles_without_duplicating_its_road():
    """The road is pickled once (no reading tables, no warm-up copy) and the copy steps
    exactly as the original."""
    import pickle

    env = RideEnv("SeatDamper", observation_version=1)
    env.reset(seed=3)
    road = env.core.sim.road
    road_bytes = road.z_m.nbytes + (road.axle_z_m.nbytes if road.axle_z_m is not None else 0)
    blob = pickle.dumps(env)
    assert len(blob) < road_bytes + 600_000, (len(blob), road_bytes)
    other = pickle.loads(blob)
    a = np.array([0.3], np.float32)
    for _ in range(3):
        x, y = env.step(a), other.step(a)
        np.testing.assert_array_equal(x[0], y[0])
        assert x[1] == y[1]


def test_sb3_vecenv_renders_each_member_for_video_recorders():
    from ride_env.envs.sb3 import RideSB3VecEnv

    v = RideSB3VecEnv(2, "SeatDamper", seed=0, render_mode="rgb_array", **SHORT)
    assert v.get_images() == [None, None]  # nothing to show before the first reset
    v.reset()
    for _ in range(15):  # through an autoreset (10 steps per episode)
        v.step(np.zeros((2, 1), np.float32))
    frames = v.get_images()
    assert len(frames) == 2 and all(f.dtype == np.uint8 and f.ndim == 3 for f in frames)
    assert np.any(frames[0] != frames[1])  # two different members
    assert v.render(mode="rgb_array").shape[0] > frames[0].shape[0]  # SB3 tiles them
    assert v.metadata["render_fps"] == v.task.control_hz
    assert v.get_attr("render_mode") == ["rgb_array", "rgb_array"]
    assert RideSB3VecEnv(1, "SeatDamper").get_images() == [None]
    with pytest.raises(ValueError, match="render_mode 'human' is not allowed"):
        RideSB3VecEnv(1, "SeatDamper", render_mode="human")


@pytest.mark.parametrize("exact_road", [True, False])
def test_batched_backends_give_the_same_env(exact_road):
    """A batch beyond the small-batch path (the numba backend's chunks; on grid roads the
    chunks read the road themselves), full-state observations, both loads mixed,
    autoresets: the numba and numpy backends agree to round-off."""
    from ride_env.envs.sb3 import RideSB3VecEnv

    n = 21
    envs = [RideSB3VecEnv(n, "AllDampers", seed=3, full_state=True, backend=b,
                          exact_road=exact_road, **SHORT) for b in ("numba", "numpy")]
    assert {e.core.sim.backend for e in envs} == {"numba", "numpy"}
    obs = [e.reset() for e in envs]
    np.testing.assert_array_equal(obs[0], obs[1])
    assert {s["trailer_load"] for s in envs[0].reset_infos} == {"loaded", "unloaded"}
    rng = np.random.default_rng(8)
    for _ in range(15):
        a = rng.uniform(-1.0, 1.0, (n, envs[0].action_space.shape[0])).astype(np.float32)
        out = []
        for e in envs:
            e.step_async(a)
            out.append(e.step_wait())
        (o1, r1, d1, i1), (o2, r2, d2, i2) = out
        np.testing.assert_allclose(o1, o2, rtol=1e-6, atol=1e-6)
        np.testing.assert_allclose(r1, r2, rtol=1e-6, atol=1e-12)
        np.testing.assert_array_equal(d1, d2)
        for key in ("a_wz_m_s2", "a_v_m_s2", "stroke_m", "damper_c_N_s_per_m"):
            np.testing.assert_allclose(np.array([i[key] for i in i1], dtype=float),
                                       np.array([i[key] for i in i2], dtype=float),
                                       rtol=1e-7, atol=1e-15, err_msg=key)
