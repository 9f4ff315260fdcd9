"""Behaviour cloning (ride_env_agents.imitation): the training scenarios stay on training seeds,
observations are recorded along a replay, and cloning a known law (the tuned clipped ISO
LQR, a clipped linear state feedback) reproduces its actions and its comfort."""

from __future__ import annotations

import numpy as np
import pytest

from ride_env.envs import VALIDATION_SEED_BASE
from ride_env.envs.core import RideBatch
from ride_env.envs.tasks import make_task
from ride_env_agents.evaluation import ControllerSpec
from ride_env_agents.imitation import (
    build_model,
    fit_policy,
    imitation_scenarios,
    record_observations,
    save_policy,
)
from ride_env_agents.oracle import record_actions
from ride_env_agents.policies import ModelPolicy, policy_spec
from ride_env_agents.train import TrainConfig
from ride_env_agents.tuning import load_tuned, make_spec

SHORT = {"full_state": True, "observation_version": 1, "episode_s": 3.0, "warmup_s": 1.0}


def _config(**changes: object) -> TrainConfig:
    raw = {"algo": "ppo", "env": "SeatDamper", "n_envs": 1, "timesteps": 1000,
           "env_kwargs": SHORT, "normalize": {"norm_obs": True, "norm_reward": False},
           "policy_kwargs": {"net_arch": [64, 64], "activation_fn": "tanh"},
           "hyperparams": {"n_steps": 64, "batch_size": 64}}
    return TrainConfig.from_dict({**raw, **changes})


def test_imitation_scenarios_are_training_seeds() -> None:
    scen = imitation_scenarios(12, "SeatDamper", seed_base=1000)
    assert [s for s, _ in scen] == list(range(1000, 1012))
    lo, hi = make_task("SeatDamper").speed_range_m_s
    assert all(lo <= o["speed_m_s"] <= hi for _, o in scen)
    with pytest.raises(ValueError, match="training seeds"):
        imitation_scenarios(10, "SeatDamper", seed_base=VALIDATION_SEED_BASE - 5)


@pytest.mark.parametrize("force", [False, True], ids=["mlp", "force"])
def test_cloning_a_linear_law_reproduces_it(tmp_path, force: bool) -> None:
    cfg = _config()
    task = cfg.make_task()
    params = load_tuned()["SeatDamper"]["controllers"]["clipped_iso_lqr"]["params"]
    law = make_spec("clipped_iso_lqr", params)
    # smooth highway and ISO B roads (the ISO C roads reach the end stops, where a small
    # error of the law changes the episode)
    train = [sc for sc in imitation_scenarios(30, task, seed_base=3000)
             if sc[1]["road"] != "iso_c"]
    acts, _ = record_actions(task, law, train)
    data = record_observations(task, acts, train)
    assert data.obs.shape[:2] == acts.shape[:2] == (20, task.episode_steps)
    assert data.weights.shape == acts.shape
    np.testing.assert_allclose(data.weights.mean(axis=(0, 1)), 1.0, rtol=1e-5)
    # the replay is the law's own run, so the law on the logged observations gives the
    # logged actions back
    ref, _ = record_actions(task, law, train)
    np.testing.assert_allclose(ref, acts)
    model, vn = build_model(cfg, force=force)
    hist = fit_policy(model, vn, data.obs, data.actions, weights=data.weights, epochs=40,
                      batch_size=256, learning_rate=3e-3, holdout_episodes=2, task=task)
    assert hist.train_loss[-1] < 0.2 * hist.train_loss[0]
    assert hist.val_loss[hist.best_epoch] < 0.3 * hist.val_loss[0]
    out = save_policy(tmp_path / "bc", model, vn, cfg)
    test = [sc for sc in imitation_scenarios(6, task, seed_base=4000)
            if sc[1]["road"] != "iso_c"]
    a_law, r_law = record_actions(task, law, test)
    spec = policy_spec(out)
    _, r_bc = record_actions(task, spec, test)
    # on the law's own trajectory, the clone gives the law's commands (force-weighted)
    on_law = record_observations(task, a_law, test)
    w = on_law.weights
    x = vn.normalize_obs(on_law.obs.reshape(-1, on_law.obs.shape[2]))
    a_clone = np.clip(model.predict(x, deterministic=True)[0], -1, 1).reshape(a_law.shape)
    err_bc = np.sum(w * np.abs(a_clone - a_law)) / np.sum(w)
    assert err_bc < (0.03 if force else 0.12)
    if force:  # the plain MLP's small command errors change the closed loop (+5 … 25 %)
        np.testing.assert_allclose(r_bc.metrics["a_wz_m_s2"], r_law.metrics["a_wz_m_s2"],
                                   rtol=0.06)
    # an untrained network is far from the law (the check above can fail)
    fresh, vn2 = build_model(cfg, force=force)
    if force:
        fresh.policy.load_state_dict({k: v for k, v in model.policy.state_dict().items()
                                      if "action_net" not in k and "mlp" not in k},
                                     strict=False)
    vn2.obs_rms = vn.obs_rms
    vn2.training = False

    def build(core: RideBatch) -> ModelPolicy:
        return ModelPolicy(fresh, vn2)

    a_fresh, _ = record_actions(task, ControllerSpec("fresh", build, kind="learned",
                                                     observation_version=1), test)
    x_fresh = vn2.normalize_obs(on_law.obs.reshape(-1, on_law.obs.shape[2]))
    a_fresh = np.clip(fresh.predict(x_fresh, deterministic=True)[0], -1, 1)
    assert np.sum(w * np.abs(a_fresh.reshape(a_law.shape) - a_law)) / np.sum(w) > 4 * err_bc


def test_residual_data_appends_the_base_action() -> None:
    cfg = _config()
    task = cfg.make_task()
    params = load_tuned()["SeatDamper"]["controllers"]["clipped_iso_lqr"]["params"]
    scen = imitation_scenarios(2, task, seed_base=5000)
    acts, r0 = record_actions(task, make_spec("passive"), scen)
    res = {"family": "clipped_iso_lqr", "params": params, "scale": 2.0}
    data = record_observations(task, acts, scen, residual=res)
    assert data.base is not None
    np.testing.assert_array_equal(data.obs[:, :, -1:], data.base)
    np.testing.assert_allclose(data.rollout.metrics["a_wz_m_s2"], r0.metrics["a_wz_m_s2"])
    law, _ = record_actions(task, make_spec("clipped_iso_lqr", params), scen)
    assert not np.allclose(law, acts)
    # the base action on the passive run's observations is the law's feedback there,
    # which differs from the law's own closed-loop run, but not in its range
    assert np.all(np.abs(data.base) <= 1.0)


# ----------------------------------------------------- a stateful base: the adaptive ISO LQR


def _adaptive(task_name: str = "SeatDamper") -> dict:
    return load_tuned()[task_name]["controllers"]["adaptive_iso_lqr"]["params"]


def test_adaptive_base_and_its_severity_estimate_are_logged_per_episode() -> None:
    """On the adaptive law's own replay the logged base actions are its actions, and the
    logged severity entry is log10(1 + g·σ²/(0.1 m/s)²) of an exponential running mean σ²
    of the squared road-height rate under axle 1, recomputed here from the logged
    observations (the memory the policy observes)."""
    cfg = _config()
    task = cfg.make_task()
    params = _adaptive()
    scen = imitation_scenarios(3, task, seed_base=5000)
    acts, _ = record_actions(task, make_spec("adaptive_iso_lqr", params), scen)
    res = {"family": "adaptive_iso_lqr", "params": params, "scale": 2.0, "severity": True}
    data = record_observations(task, acts, scen, residual=res)
    assert data.base is not None
    np.testing.assert_array_equal(data.base, acts)
    np.testing.assert_array_equal(data.obs[:, :, -1:], data.base)
    core = RideBatch(task, 1)
    names = [r.name for r in core.obs_table]
    i = names.index("road_height1_rate")
    rate = data.obs[:, :, i].astype(np.float64) * core.obs_table[i].scale  # m/s
    decay = np.exp(-1.0 / (task.control_hz * params.get("severity_tau_s", 2.0)))
    var = np.empty_like(rate)
    var[:, 0] = rate[:, 0] ** 2  # a fresh estimate starts at the first sample
    for k in range(1, rate.shape[1]):
        var[:, k] = decay * var[:, k - 1] + (1.0 - decay) * rate[:, k] ** 2
    want = np.log10(1.0 + params["q_stroke_gain"] * var / 0.1**2)
    np.testing.assert_allclose(data.obs[:, :, -2], want, rtol=2e-5, atol=1e-6)
    # the rough road's estimate is larger than the highway's
    assert data.obs[2, -1, -2] > 3 * data.obs[0, -1, -2]


def test_zero_residual_on_the_adaptive_base_is_the_adaptive_law_and_resets() -> None:
    pytest.importorskip("stable_baselines3")
    from ride_env.envs.sb3 import RideSB3VecEnv
    from ride_env_agents.evaluation import rollout
    from ride_env_agents.residual import ResidualVecEnv, check_residual

    tiny = {"full_state": True, "observation_version": 1, "episode_s": 0.5, "warmup_s": 0.5}
    params = _adaptive()
    spec = {"family": "adaptive_iso_lqr", "params": params, "scale": 1.0, "severity": True}
    venv = ResidualVecEnv(RideSB3VecEnv(2, "SeatDamper", seed=3, **tiny), spec)
    obs = venv.reset()
    assert obs.shape == (2, venv.venv.observation_space.shape[0] + 2)
    task = make_task("SeatDamper", **tiny)
    ref = rollout(task, make_spec("adaptive_iso_lqr", params), [(3, {}), (4, {})])
    before = obs
    for _ in range(task.episode_steps):
        before = obs
        obs, _, done, infos = venv.step(np.zeros((2, 1), dtype=np.float32))
    assert done.all()
    got = np.array([i["a_wz_m_s2"] for i in infos])
    np.testing.assert_allclose(got, ref.metrics["a_wz_m_s2"], rtol=1e-9)
    # the terminal observation keeps the extra entries of the step before
    term = infos[0]["terminal_observation"]
    assert term.shape == obs.shape[1:]
    np.testing.assert_array_equal(term[-2:], before[0, -2:])
    # the new episodes' estimates start afresh from their first observation
    base = venv.residual.base
    i = [r.name for r in venv.core.obs_table].index("road_height1_rate")
    r2 = (obs[:, i].astype(np.float64) * venv.core.obs_table[i].scale) ** 2
    np.testing.assert_allclose(base._var, r2, rtol=1e-6)
    assert check_residual(spec)["severity"] is True
    assert "severity" not in check_residual({**spec, "severity": False})
    with pytest.raises(ValueError, match=r"residual\.severity"):
        check_residual({"family": "clipped_iso_lqr", "severity": True})
    with pytest.raises(ValueError, match=r"residual\.severity"):
        check_residual({**spec, "severity": "yes"})


def test_a_learned_policy_resets_its_stateful_base() -> None:
    """ModelPolicy.reset clears the base's estimate (by mask), so a policy run twice on the
    same episode gives the same commands."""
    from ride_env_agents.residual import ResidualAction

    task = make_task("SeatDamper", **SHORT)
    core = RideBatch(task, 2)
    res = ResidualAction(core, {"family": "adaptive_iso_lqr", "params": _adaptive(),
                                "scale": 1.0})
    pol = ModelPolicy(_ZeroModel(), None, res)
    obs = core.reset([0, 1], [np.random.default_rng(s) for s in (0, 1)],
                     [{"road": "iso_c"}, {"road": "smooth_highway"}])
    pol.reset()
    pol(obs)
    assert np.all(np.isfinite(res.base._var))
    pol.reset(np.array([True, False]))
    assert np.isnan(res.base._var[0]) and np.isfinite(res.base._var[1])


class _ZeroModel:
    def predict(self, x, deterministic=True):
        return np.zeros((x.shape[0], 1), dtype=np.float32), None


def test_alpha_per_damper_keeps_the_base_law_where_it_is_zero(tmp_path) -> None:
    """A force residual with alpha 0 on the seat and 1 elsewhere commands the seat's base
    action (wherever the stroke rate is not clamped) and the others' clone; the per-damper
    alpha survives saving and loading."""
    from ride_env_agents.imitation import set_policy_alpha
    from ride_env_agents.policies import load_policy

    cfg = _config(env="AllDampers")
    task = cfg.make_task()
    params = load_tuned()["AllDampers"]["controllers"]["clipped_iso_lqr"]["params"]
    res = {"family": "clipped_iso_lqr", "params": params, "scale": 2.0}
    cfg = _config(env="AllDampers", residual=res)
    scen = imitation_scenarios(2, task, seed_base=6000)
    acts, _ = record_actions(task, make_spec("passive"), scen)
    data = record_observations(task, acts, scen, residual=res)
    model, vn = build_model(cfg, force=True)
    fit_policy(model, vn, data.obs, data.actions, base=data.base, scale=2.0, epochs=2,
               batch_size=256, task=task)
    out = save_policy(tmp_path / "bc", model, vn, cfg)
    set_policy_alpha(out, [0.0, 1.0, 1.0, 1.0])
    with pytest.raises(ValueError, match="one per"):
        set_policy_alpha(out, [0.0, 1.0])
    pol = load_policy(out).model
    np.testing.assert_array_equal(pol.alpha.numpy(), [0.0, 1.0, 1.0, 1.0])
    x = vn.normalize_obs(data.obs.reshape(-1, data.obs.shape[2]))
    r = pol.predict(x, deterministic=True)[0]
    import torch

    rate = pol.rate(torch.as_tensor(x)).detach().numpy()
    free = np.abs(rate[:, 0]) >= float(pol.rate_eps[0]) * 1.001
    assert free.mean() > 0.9
    np.testing.assert_allclose(r[free, 0], 0.0, atol=1e-5)  # the residual is zero
    assert np.abs(r[:, 1:]).max() > 1e-3


def test_the_frame_stack_is_the_past_observations() -> None:
    """residual.history: the stacked entries at step t are the observations at t − s and
    t − 2s (the first observation where the episode has no such past), and a reset by
    mask starts only those members' stacks afresh."""
    from ride_env_agents.residual import ResidualAction, check_residual

    cfg = _config()
    task = cfg.make_task()
    params = load_tuned()["SeatDamper"]["controllers"]["clipped_iso_lqr"]["params"]
    res = {"family": "clipped_iso_lqr", "params": params, "scale": 2.0, "history": 2,
           "history_stride": 3}
    scen = imitation_scenarios(2, task, seed_base=5000)
    acts, _ = record_actions(task, make_spec("passive"), scen)
    data = record_observations(task, acts, scen, residual=res)
    core = RideBatch(task, 2)
    d = core.obs_dim
    assert data.obs.shape[2] == 3 * d + 1
    o = data.obs[:, :, :d]
    steps = np.arange(o.shape[1])
    for j, lag in ((1, 3), (2, 6)):
        np.testing.assert_array_equal(data.obs[:, :, j * d:(j + 1) * d],
                                      o[:, np.maximum(steps - lag, 0)])
    np.testing.assert_array_equal(data.obs[:, :, -1:], data.base)
    ra = ResidualAction(core, res)
    x = [np.full((2, d), float(k), dtype=np.float32) for k in range(3)]
    for k in range(2):
        ra.augment(x[k], ra.base_action(x[k]))
    ra.reset(np.array([False, True]))
    out = ra.augment(x[2], ra.base_action(x[2]))
    # member 0: the past is [1, 0] → lags 3 and 6 both before its start: 0; member 1: fresh
    np.testing.assert_array_equal(out[0, d:3 * d], 0.0)
    np.testing.assert_array_equal(out[1, d:3 * d], 2.0)
    assert ra.extra_dim == 2 * d + 1 and ra.stateful
    for bad in ({"history": -1}, {"history": 1.5}, {"history_stride": 2}):
        with pytest.raises(ValueError, match=r"residual\.history"):
            check_residual({"family": "passive", **bad})


def test_the_end_stop_weight_is_one_sided() -> None:
    """Near an end stop moving outward (ow = k·sign(Δ̇)), a force softer than the
    oracle's (|f̂| < |f*|) costs (1 + k)·err², a stiffer one err²; elsewhere (ow = 0)
    both cost err²."""
    torch = pytest.importorskip("torch")
    from ride_env_agents.imitation import _force_loss

    target = torch.tensor([[1.0], [1.0], [-1.0], [-1.0], [1.0]])
    pred = torch.tensor([[0.5], [1.5], [-0.5], [-1.5], [0.5]])  # soft, stiff, soft, stiff
    zero = torch.zeros_like(target)
    ow = torch.tensor([[4.0], [4.0], [-4.0], [-4.0], [0.0]])
    per = [float(_force_loss(pred[i:i + 1], target[i:i + 1], zero[i:i + 1], zero[i:i + 1],
                             torch.ones(1, 1), ow[i:i + 1], 1.0)) for i in range(5)]
    np.testing.assert_allclose(per, [5 * 0.25, 0.25, 5 * 0.25, 0.25, 0.25])
