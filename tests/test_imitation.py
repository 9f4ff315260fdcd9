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
