"""Fine-tuning from the reward (agents/finetune.py): in force space the noise-free force is
the shipped policy's own action, the critic warm-up leaves the actor alone, the anchor is
the Gaussian KL to the start and pulls a perturbed student back to it, the selection's
start row is the loaded policy's own evaluation, and a run resumes."""

from __future__ import annotations

import copy
import json
from pathlib import Path

import numpy as np
import pytest
import torch

from ride_env.envs.sb3 import make_sb3_env
from ride_env.envs.tasks import make_task
from ride_env_agents.evaluation import cell_scenarios, cell_task, evaluate_rows
from ride_env_agents.finetune import (
    FinetuneConfig,
    _frozen_obs_wrapper,
    build_model,
    deployable,
    finetune,
    training_env,
)
from ride_env_agents.policies import load_policy, policy_spec
from ride_env_agents.residual import ResidualVecEnv

ROOT = Path(__file__).resolve().parents[1]
# the nominal vehicle (sensors cell) keeps the tests short: a fleet task builds all of its
# vehicles' models; the fleet path is the same code with another task
POLICY = ROOT / "agents" / "policies" / "sensors" / "SeatDamper"
TINY = {"episode_s": 1.0, "warmup_s": 0.5}
RUN = {"task_name": "SeatDamper", "vehicles": "nominal", "task_overrides": TINY}
SMALL = FinetuneConfig(timesteps=128, n_envs=2, n_steps=32, batch_size=32, n_epochs=2,
                       learning_rate=1e-3, critic_warmup_rollouts=1, eval_every_rollouts=1,
                       eval_episodes=2)


def _model(cfg: FinetuneConfig):
    from stable_baselines3.common.vec_env import VecNormalize

    files = load_policy(POLICY)
    task = make_task(cell_task("SeatDamper", "sensors", "nominal"), **TINY)
    venv = training_env(files, task, cfg.n_envs, 0)
    return build_model(files, VecNormalize(venv, norm_obs=False, gamma=cfg.gamma), cfg)


def test_the_noise_free_force_is_the_policys_own_action() -> None:
    """In force space (the students' force policy) the env's wrapper turns the network's
    own force into exactly the action the shipped policy takes, step after step, and the
    deployable policy is the force policy with the trained weights."""
    files = load_policy(POLICY)
    model = _model(SMALL)
    assert type(model.policy).__name__ == "ForceSpacePolicy"
    venv = model.get_env()
    obs = venv.reset()
    task = make_task(cell_task("SeatDamper", "sensors", "nominal"), **TINY)
    by_hand = _frozen_obs_wrapper(ResidualVecEnv(make_sb3_env(
        task, SMALL.n_envs, seed=0, **files.env_kwargs), files.residual), files.vecnormalize)
    x = by_hand.reset()
    dep = deployable(model.policy, files)
    for _ in range(40):
        np.testing.assert_array_equal(obs, x)
        with torch.no_grad():
            xt = torch.as_tensor(obs)
            force = model.policy.get_distribution(xt).distribution.mean.numpy()
            action = files.model.get_distribution(xt).distribution.mean.numpy()
            np.testing.assert_array_equal(dep.get_distribution(xt).distribution.mean.numpy(),
                                          action)
        obs, *_ = venv.step(force)
        x, *_ = by_hand.step(action)
    assert type(dep) is files.policy_class


def _split(model) -> tuple[dict, dict]:
    sd = {k: v.clone() for k, v in model.policy.state_dict().items()}
    critic = {k: v for k, v in sd.items() if "value" in k}
    actor = {k: v for k, v in sd.items() if "value" not in k}
    return actor, critic


def test_warmup_trains_the_critic_alone_then_the_actor_moves() -> None:
    model = _model(SMALL)
    start = load_policy(POLICY).model.state_dict()
    actor0, critic0 = _split(model)
    for k, v in actor0.items():  # the start's actor, buffers and all (log_std: fixed)
        if k != "log_std":
            torch.testing.assert_close(v, start[k], rtol=0, atol=0)
    model.learn(SMALL.n_envs * SMALL.n_steps)  # one rollout: the warm-up
    assert model.rollouts_trained == 1
    actor1, critic1 = _split(model)
    for k in actor0:
        torch.testing.assert_close(actor1[k], actor0[k], rtol=0, atol=0)
    assert any(not torch.equal(critic1[k], critic0[k]) for k in critic0)
    model.learn(SMALL.n_envs * SMALL.n_steps, reset_num_timesteps=False)
    actor2, _ = _split(model)
    assert any(not torch.equal(actor2[k], actor1[k]) for k in actor1 if "policy_net" in k)
    torch.testing.assert_close(actor2["log_std"], actor0["log_std"], rtol=0, atol=0)


def test_anchor_is_the_gaussian_kl_for_an_mlp_policy() -> None:
    from ride_env_agents.finetune import anchored_ppo_class, fix_exploration

    venv = make_sb3_env(make_task("SeatDamper", **TINY), 2, seed=0)
    model = anchored_ppo_class()("MlpPolicy", venv, n_steps=16, batch_size=32, seed=0,
                                 device="cpu", bc_coef=1.0,
                                 policy_kwargs={"net_arch": [16, 16]})
    model.set_reference(model.policy)
    fix_exploration(model, 0.07)
    with torch.no_grad():
        model.policy.action_net.bias.add_(0.3)
    obs = torch.as_tensor(np.random.default_rng(0).normal(
        size=(64, venv.observation_space.shape[0])), dtype=torch.float32)
    with torch.no_grad():
        d = model.policy.get_distribution(obs).distribution
        d0 = model.reference.get_distribution(obs).distribution
        kl = torch.distributions.kl_divergence(d, d0).sum(dim=1).mean()
        torch.testing.assert_close(model.anchor(obs), kl, rtol=1e-5, atol=0.0)
    assert float(kl) > 1.0


def test_anchor_pulls_a_perturbed_student_back() -> None:
    """From a perturbed student (π_0 the start), training with a strong anchor brings the
    policy (a Gaussian over the network's force) back towards π_0; without the anchor the
    KL grows."""
    cfg = FinetuneConfig(**{**SMALL.__dict__, "critic_warmup_rollouts": 0, "n_epochs": 4,
                            "learning_rate": 3e-5, "n_envs": 4, "batch_size": 64})
    dist = {}
    for coef in (0.0, 100.0):
        model = _model(FinetuneConfig(**{**cfg.__dict__, "bc_coef": coef}))
        gen = torch.Generator().manual_seed(1)
        with torch.no_grad():
            w = model.policy.action_net.weight
            w.add_(0.01 * torch.randn(w.shape, generator=gen))
        perturbed = copy.deepcopy(model.policy)
        model.learn(2 * cfg.n_envs * cfg.n_steps)
        obs = torch.as_tensor(model.rollout_buffer.observations.reshape(
            -1, model.observation_space.shape[0]))  # states the policy visits
        with torch.no_grad():
            d0 = model.reference.get_distribution(obs).distribution

            def kl(policy, obs=obs, d0=d0) -> float:
                d = policy.get_distribution(obs).distribution
                return float(torch.distributions.kl_divergence(d, d0).sum(dim=1).mean())

            before, after = kl(perturbed), kl(model.policy)
            torch.testing.assert_close(float(model.anchor(obs)), after, rtol=1e-5, atol=0.0)
        assert before > 0.05
        dist[coef] = (before, after)
    assert dist[100.0][1] < 0.5 * dist[100.0][0]
    assert dist[100.0][1] < 0.5 * dist[0.0][1]


def test_finetune_selects_writes_and_resumes(tmp_path: Path) -> None:
    out = tmp_path / "ft"
    res = finetune(POLICY, out, SMALL, **RUN,
                   progress=False, log=None)
    assert [h["steps"] for h in res["history"]] == [64, 128]
    # the start row is the loaded policy's own evaluation on the selection cell
    task = make_task(cell_task("SeatDamper", "sensors", "nominal"), **TINY)
    scen = cell_scenarios(2, task, roads="validation")
    rows, _ = evaluate_rows(task, [("p", policy_spec(POLICY))], scen)
    assert res["start"]["mean"] == pytest.approx(rows["p"]["mean"], rel=1e-12)
    # the kept policy, loaded from the files, scores what the selection recorded
    kept, _ = evaluate_rows(task, [("k", policy_spec(out))], scen)
    assert kept["k"]["mean"] == pytest.approx(res["best"]["mean"], rel=1e-9)
    assert res["best"]["mean"] <= res["start"]["mean"]
    saved = json.loads((out / "finetune.json").read_text())
    assert saved["history"] == res["history"]
    with pytest.raises(ValueError, match="holds a checkpoint"):
        finetune(POLICY, out, SMALL, **RUN,
                 progress=False, log=None)
    more = FinetuneConfig(**{**SMALL.__dict__, "timesteps": 192})
    res2 = finetune(POLICY, out, more, **RUN,
                    resume=True, progress=False, log=None)
    assert [h["steps"] for h in res2["history"]] == [64, 128, 192]
    assert res2["history"][:2] == res["history"]
    assert res2["history"][2]["rollouts_trained"] == 3
    import csv

    rows = [r for r in csv.DictReader((out / "logs" / "progress.csv").open())
            if r.get("train/n_updates")]  # the updates' rows (the others: rollout times)
    assert [int(r["train/n_updates"]) for r in rows] == [2, 4]  # n_epochs per rollout
    assert rows[0]["train/critic_warmup"] == "1" and rows[1]["train/critic_warmup"] == "0"
    assert (out / "logs" / "resumed_at_128" / "progress.csv").is_file()
    with pytest.raises(ValueError, match="no checkpoint"):
        finetune(POLICY, tmp_path / "empty", SMALL, task_name="SeatDamper", resume=True,
                 progress=False, log=None)


@pytest.mark.parametrize(("field", "value", "match"), [
    ("timesteps", 0, "finetune.timesteps=0"),
    ("exploration_std", 0.0, "finetune.exploration_std"),
    ("bc_coef", float("nan"), "finetune.bc_coef"),
    ("batch_size", 10_000, "larger than a rollout"),
    ("eval_split", "held_out", "held-out vehicles stay held out"),
])
def test_bad_settings_are_refused(field: str, value: object, match: str) -> None:
    with pytest.raises(ValueError, match=match):
        FinetuneConfig(**{field: value}).check()



def test_script_refuses_bad_settings_with_the_field_named(capsys: pytest.CaptureFixture[str],
                                                          tmp_path: Path) -> None:
    import importlib.util

    spec = importlib.util.spec_from_file_location(
        "finetune_student", ROOT / "scripts" / "finetune_student.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    assert mod._floats("0.05") == 0.05
    assert mod._floats("0.01,0.05") == (0.01, 0.05)
    rc = mod.main(["--task", "SeatDamper", "--policy", str(POLICY), "--out", str(tmp_path),
                   "--exploration-std", "0.01,2.0"])
    assert rc == 2
    assert "finetune.exploration_std=(0.01, 2.0)" in capsys.readouterr().err


def test_training_env_takes_the_reward_changes() -> None:
    files = load_policy(POLICY)
    task = make_task(cell_task("SeatDamper", "sensors", "nominal"), **TINY)
    assert files.env_kwargs["stroke_penalty_weight"] == 500.0
    for changes, weight in ((None, 500.0), ({"stroke_penalty_weight": 0.0}, 0.0)):
        venv = training_env(files, task, 1, 0, env_changes=changes)
        assert venv.unwrapped.core.task.stroke_penalty_weight == weight
    with pytest.raises(ValueError, match=r"finetune\.stroke_penalty_weight"):
        FinetuneConfig(stroke_penalty_weight=-1.0).check()
