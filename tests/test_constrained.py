"""Stroke as a constraint (ride_env_agents.constrained, TrainConfig.constraint): the cost is the
benchmark's exceedance fraction recomputed from the raw physics, the shaped reward is
r − λ·s·c under VecNormalize, λ follows dual ascent (up when violated, down to 0 when
slack), the config is strict, and λ survives a checkpoint and --resume."""

from __future__ import annotations

import dataclasses
import json
from pathlib import Path

import numpy as np
import pytest
import yaml
from test_train import ROOT, tiny, write_yaml

from ride_env.config import ConfigError
from ride_env.envs import make_task
from ride_env.envs.sb3 import RideSB3VecEnv
from ride_env_agents import train as T
from ride_env_agents.constrained import (
    OFF_POLICY_UPDATE_STEPS,
    ConstraintConfig,
    StrokeConstraint,
    StrokeCostVecEnv,
)
from ride_env_agents.train import TrainConfig, load_train_config

TINY_STROKE_M = 0.002  # a usable stroke every damper exceeds often: the cost is positive


def narrow(task):
    """The task with every damper's usable stroke TINY_STROKE_M."""
    return dataclasses.replace(task, dampers=tuple(
        dataclasses.replace(d, stroke_limit_m=TINY_STROKE_M) for d in task.dampers))


def independent_cost(core) -> np.ndarray:
    """max over dampers of the fraction of the step's samples with |stroke| > limit,
    counted one damper and one member at a time."""
    y = core.last_samples
    out = []
    for i in range(y.shape[0]):
        fr = [np.count_nonzero(np.abs(y[i, core.sample_index[f"{d.element}_stroke"]])
                               > d.stroke_limit_m) / y.shape[2] for d in core.task.dampers]
        out.append(max(fr))
    return np.array(out)


# --------------------------------------------------------------------------- the wrapper


@pytest.mark.parametrize("task_name", ["SeatDamper", "CabDampers"])
def test_cost_and_shaped_reward_against_a_lockstep_unwrapped_env(task_name):
    """Two same-seed envs in lockstep: the cost equals a recomputation from the bare env's
    samples; the reward VecNormalize receives is the bare reward − λ·s·c."""
    from stable_baselines3.common.vec_env import VecNormalize

    task = narrow(make_task(task_name, episode_s=0.3, warmup_s=0.2))  # episodes of 30 steps
    con = StrokeConstraint(ConstraintConfig(cost_scale=7.0))
    con.value = 0.3
    wrapped = StrokeCostVecEnv(RideSB3VecEnv(3, task, seed=5), con)
    vn = VecNormalize(wrapped, norm_obs=True, norm_reward=True, gamma=0.9)
    bare = RideSB3VecEnv(3, task, seed=5)
    vn.reset()
    bare.reset()
    rng = np.random.default_rng(0)
    costs = []
    for _ in range(45):  # past an episode end (the same-step reset must not disturb it)
        a = rng.uniform(-1, 1, (3, bare.action_space.shape[0])).astype(np.float32)
        _, _, done, infos = vn.step(a)
        shaped = vn.get_original_reward()  # what VecNormalize's return statistics saw
        _, r, bdone, _ = bare.step(a)
        c = independent_cost(bare.core)
        np.testing.assert_array_equal(done, bdone)
        np.testing.assert_allclose([i["stroke_cost"] for i in infos], c, rtol=0, atol=1e-12)
        np.testing.assert_allclose(shaped, r - 0.3 * 7.0 * c, rtol=1e-6, atol=1e-6)
        np.testing.assert_allclose([i["reward_unshaped"] for i in infos], r, rtol=1e-6)
        costs.append(c)
    costs = np.array(costs)
    assert costs.max() > 0.05 and costs.min() < costs.max()  # the check is not vacuous
    # the collected cost is the mean over member steps
    assert con.pending == costs.size
    assert con.update(45)[0] == pytest.approx(costs.mean(), rel=1e-12)


def test_training_chain_order_and_core_through_the_residual_wrapper():
    """VecNormalize(StrokeCost(Residual(RideSB3VecEnv))): the cost wrapper finds the core
    through the chain and sits directly inside VecNormalize."""
    res = {"family": "clipped_lqr", "params": {"rho": 3.0}, "scale": 0.5}
    cfg = tiny(residual=res, constraint={})
    base = RideSB3VecEnv(2, narrow(cfg.make_task()), seed=0)
    con = StrokeConstraint(cfg.constraint)
    venv = T._wrap(base, cfg, con)
    assert type(venv).__name__ == "_StrokeCostVecEnv"
    assert type(venv.venv).__name__ == "_ResidualVecEnv" and venv.venv.venv is base
    assert venv.core is base.core and venv.constraint is con
    venv.reset()
    _, _, _, infos = venv.step(np.zeros((2, 1), np.float32))
    np.testing.assert_allclose([i["stroke_cost"] for i in infos], independent_cost(base.core))
    # evaluation (load_run) wraps without the constraint
    assert type(T._wrap(base, cfg)).__name__ == "_ResidualVecEnv"
    with pytest.raises(TypeError, match="RideSB3VecEnv at the bottom"):
        from stable_baselines3.common.env_util import make_vec_env

        StrokeCostVecEnv(make_vec_env("Pendulum-v1", n_envs=1), con)


def test_dual_ascent_arithmetic_and_bounds():
    con = StrokeConstraint(ConstraintConfig(exceedance_limit=0.004, lambda_init=1.0,
                                            lambda_lr=0.1, lambda_max=1.5))
    con.observe([0.012, 0.0])  # mean 0.006: 50 % over the target
    assert con.due(10) and con.update(10) == (pytest.approx(0.006), pytest.approx(1.05))
    assert not con.due(20)  # nothing observed since
    con.observe([0.1])  # 24 × the target: +2.4, clipped at lambda_max
    assert con.update(20)[1] == 1.5
    for _ in range(20):  # slack: −0.1 per update, clipped at 0
        con.observe([0.0])
        con.update(30)
    assert con.value == 0.0
    assert con.history["lambda"][:2] == [pytest.approx(1.05), 1.5]
    with pytest.raises(RuntimeError, match="no cost observed"):
        con.update(40)
    every = StrokeConstraint(ConstraintConfig(update_freq_steps=100))
    every.observe([0.0])
    assert not every.due(99) and every.due(100)


# --------------------------------------------------------------------------- config


def test_config_block_round_trips_and_resolves_per_algo(tmp_path):
    cfg = tiny(constraint={"exceedance_limit": 0.003, "lambda_lr": "0.2"})
    assert cfg.constraint == ConstraintConfig(exceedance_limit=0.003, lambda_lr=0.2)
    assert TrainConfig.from_dict(yaml.safe_load(cfg.to_yaml())) == cfg
    assert yaml.safe_load(cfg.to_yaml())["constraint"]["exceedance_limit"] == 0.003
    assert "constraint" not in tiny().to_dict() and tiny().constraint is None
    # SAC/TD3 have no rollouts to follow: null resolves to a fixed number of steps
    assert tiny("sac", constraint={}).constraint.update_freq_steps == OFF_POLICY_UPDATE_STEPS
    assert tiny("td3", constraint={"update_freq_steps": 500}).constraint.update_freq_steps == 500
    # a shipped config plus a constraint block, merged key by key from the algo section
    raw = yaml.safe_load((ROOT / "configs/train/SeatDamper.yaml").read_text())
    raw["constraint"] = {"exceedance_limit": 0.004, "cost_scale": 50.0}
    raw["algos"]["ppo"]["constraint"] = {"lambda_lr": 0.02}
    c = load_train_config(write_yaml(tmp_path / "c.yaml", raw)).constraint
    assert (c.exceedance_limit, c.cost_scale, c.lambda_lr) == (0.004, 50.0, 0.02)
    raw["algos"]["sac"]["constraint"] = None  # switched off for one algorithm
    assert load_train_config(write_yaml(tmp_path / "c.yaml", raw), algo="sac").constraint \
        is None


@pytest.mark.parametrize(("block", "where", "message"), [
    ({"lambda_rl": 0.1}, "top", "constraint.lambda_rl: unknown key; allowed: exceedance_limit"),
    ({"lambda_rl": 0.1}, "top", "Did you mean 'lambda_lr'?"),
    ({"exceedance_limit": 0.0}, "top",
     "constraint.exceedance_limit: 0.0 is not allowed; must be a number > 0 and <= 1"),
    ({"exceedance_limit": 1.5}, "top", "constraint.exceedance_limit: 1.5 is not allowed"),
    ({"lambda_lr": -1}, "ppo", "algos.ppo.constraint.lambda_lr: -1 is not allowed; must be a "
                               "number > 0"),
    ({"cost_scale": "big"}, "ppo", "algos.ppo.constraint.cost_scale: 'big' is not allowed"),
    ({"lambda_init": 3.0, "lambda_max": 2.0}, "top",
     "constraint.lambda_init: 3.0 is not allowed; must not exceed lambda_max (2.0)"),
    ({"update_freq_steps": 0}, "top",
     "constraint.update_freq_steps: 0 is not allowed; must be a whole number >= 1"),
    ([0.004], "top", "constraint: [0.004] is not allowed; must be a mapping of constraint"),
])
def test_config_errors_name_path_value_and_rule(tmp_path, block, where, message):
    raw = yaml.safe_load((ROOT / "configs/train/SeatDamper.yaml").read_text())
    if where == "top":
        raw["constraint"] = block
    else:
        raw["algos"][where]["constraint"] = block
    path = write_yaml(tmp_path / "bad.yaml", raw)
    with pytest.raises(ConfigError) as exc:
        load_train_config(path)
    assert str(exc.value).startswith(str(path)) and message in str(exc.value)


def test_config_errors_on_direct_construction():
    with pytest.raises(ConfigError, match=r"constraint.lambda_max: -1 is not allowed"):
        tiny(constraint={"lambda_max": -1})
    with pytest.raises(ConfigError, match=r"constraint.limit: unknown key"):
        tiny(constraint={"limit": 0.004})


# --------------------------------------------------------------------------- training


def _chain_ok(cfg: ConstraintConfig, hist: dict, lam0: float) -> bool:
    """Whether the recorded λ follow λ <- clip(λ + η (c − d)/d, 0, λ_max) from lam0."""
    lam = lam0
    for c, got in zip(hist["cost"], hist["lambda"], strict=True):
        lam = min(max(lam + cfg.lambda_lr * (c - cfg.exceedance_limit) / cfg.exceedance_limit,
                      0.0), cfg.lambda_max)
        if abs(lam - got) > 1e-9:
            return False
    return True


def _tb_scalars(out: Path, tag: str) -> list[float]:
    from tensorboard.backend.event_processing.event_accumulator import EventAccumulator

    vals = []
    for f in sorted((out / "tensorboard").glob("PPO_1/events.out.tfevents.*")):
        acc = EventAccumulator(str(f))
        acc.Reload()
        if tag in acc.Tags()["scalars"]:
            vals += [e.value for e in acc.Scalars(tag)]
    return vals


@pytest.fixture
def narrow_task(monkeypatch):
    """Training (and its validation) on the task with the tiny usable stroke."""
    orig = TrainConfig.make_task
    monkeypatch.setattr(TrainConfig, "make_task", lambda self: narrow(orig(self)))


def test_multiplier_rises_when_violated_and_survives_resume(tmp_path, narrow_task):
    con = {"exceedance_limit": 0.5, "lambda_lr": 0.2, "lambda_max": 50.0, "cost_scale": 1.0}
    cfg = tiny(constraint=con)
    out = T.train(cfg, tmp_path / "run", progress=False)
    ev = json.loads((out / "evaluations.json").read_text())
    h = ev["constraint"]["updates"]
    # one update per PPO rollout (2 envs × 64 steps), the cost well above the target
    assert h["steps"] == list(range(128, 1025, 128))
    assert min(h["cost"]) > 0.6 and all(np.diff(h["lambda"]) > 0)
    assert _chain_ok(cfg.constraint, h, 0.0)
    assert ev["constraint"]["lambda"] == h["lambda"][-1] > 0.5
    # validation records λ; TensorBoard has the scalars; the final checkpoint has λ
    lam_at = {e["steps"]: e.get("constraint_lambda") for e in
              json.loads((out / "checkpoints" / "step_000000001024" / "state.json"
                          ).read_text())["evaluations"]}
    # validated at the last step of the 4th rollout, before its update
    assert lam_at[512] == h["lambda"][2] and lam_at[1024] == h["lambda"][6]
    state = json.loads((out / "checkpoints" / "step_000000001024" / "state.json").read_text())
    assert state["constraint"]["lambda"] == h["lambda"][-1]
    assert _tb_scalars(out, "constraint/lambda") == pytest.approx(h["lambda"], rel=1e-6)
    assert _tb_scalars(out, "constraint/cost") == pytest.approx(h["cost"], rel=1e-6)
    meta = json.loads((out / "meta.json").read_text())
    assert meta["constraint"]["lambda"] == h["lambda"][-1]

    # resume: λ continues from the checkpoint's value, not from lambda_init
    T.train(cfg, out, timesteps=1536, resume=True, progress=False)
    h2 = json.loads((out / "evaluations.json").read_text())["constraint"]["updates"]
    assert h2["steps"][:8] == h["steps"] and h2["lambda"][:8] == h["lambda"]
    assert h2["steps"][8:] == list(range(1152, 1537, 128))
    assert _chain_ok(cfg.constraint, h2, 0.0)  # one unbroken dual-ascent chain
    assert h2["lambda"][-1] > h["lambda"][-1]
    # a changed constraint cannot resume the run
    with pytest.raises(ConfigError, match=r"constraint.lambda_lr: checkpoint 0.2, now 0.3"):
        T.train(tiny(constraint={**con, "lambda_lr": 0.3}), out, timesteps=2048, resume=True,
                progress=False)


def test_multiplier_falls_to_zero_when_slack(tmp_path):
    """limit 1.0 (every sample may be beyond; the task's own stroke): each update lowers λ
    by η (1 − c) until it reaches 0."""
    cfg = tiny(timesteps=768, eval={"freq_steps": 0, "episodes": 2}, constraint={
        "exceedance_limit": 1.0, "lambda_init": 2.0, "lambda_lr": 0.5, "cost_scale": 1.0})
    out = T.train(cfg, tmp_path / "run", progress=False)
    h = json.loads((out / "evaluations.json").read_text())["constraint"]["updates"]
    assert len(h["lambda"]) == 6 and h["lambda"][0] < 2.0
    assert all(np.diff(h["lambda"]) <= 0) and h["lambda"][-1] == 0.0
    assert _chain_ok(cfg.constraint, h, 2.0)


def test_off_policy_updates_every_update_freq_steps(tmp_path, narrow_task):
    cfg = tiny("sac", timesteps=600, eval={"freq_steps": 0, "episodes": 2},
               constraint={"exceedance_limit": 0.5, "update_freq_steps": 200})
    out = T.train(cfg, tmp_path / "run", progress=False)
    h = json.loads((out / "evaluations.json").read_text())["constraint"]["updates"]
    assert h["steps"] == [200, 400, 600] and all(np.diff(h["lambda"]) > 0)
    assert _chain_ok(cfg.constraint, h, 0.0)
