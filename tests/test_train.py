"""Training (ride_env_agents.train, ``ride-env train``): strict configs, PPO and SAC runs with
validation, checkpoints, resume after an interruption, reloading, the CLI, and the rl-zoo3
files in sync with the training configs."""

from __future__ import annotations

import inspect
import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import yaml

from ride_env.config import ConfigError
from ride_env.envs import TASKS, VALIDATION_SEED_BASE
from ride_env_agents import train as T
from ride_env_agents.train import (
    ALGOS,
    ALL_ALGOS,
    TrainConfig,
    evaluate_on_validation,
    load_run,
    load_train_config,
    rl_zoo3_hyperparams,
    rl_zoo3_yaml,
)

ROOT = Path(__file__).parents[1]
TINY_ENV = {"full_state": True, "episode_s": 1.0, "warmup_s": 0.5}  # 100 control steps


def tiny(algo: str = "ppo", **changes) -> TrainConfig:
    """A run of seconds: 2 envs, 1 s episodes, validation and checkpoints every 512 steps."""
    hp = {"ppo": {"n_steps": 64, "batch_size": 128, "n_epochs": 2},
          "sac": {"learning_starts": 200, "buffer_size": 5000, "batch_size": 64},
          "td3": {"learning_starts": 200, "buffer_size": 5000, "batch_size": 64,
                  "action_noise_std": 0.1}}[algo]
    kw = dict(algo=algo, env="SeatDamper", n_envs=2, timesteps=1024, seed=0,
              env_kwargs=TINY_ENV, eval={"freq_steps": 512, "episodes": 3},
              checkpoint_freq_steps=512, policy_kwargs={"net_arch": [32, 32]}, hyperparams=hp)
    kw.update(changes)
    return TrainConfig(**kw)


def write_yaml(path: Path, data) -> Path:
    path.write_text(yaml.safe_dump(data, sort_keys=False))
    return path


# --------------------------------------------------------------------------- configs


@pytest.mark.parametrize("task", list(TASKS))
def test_every_shipped_config_loads_for_every_algo(task):
    path = ROOT / "configs" / "train" / f"{task}.yaml"
    assert T.default_config_path(task) == path
    assert load_train_config(path).algo == "ppo"  # the default
    for algo in ALGOS:
        cfg = load_train_config(path, algo=algo)
        assert (cfg.algo, cfg.env, cfg.env_id) == (algo, task, f"ride_env/{task}-v0")
        assert cfg.env_kwargs["full_state"] is True and cfg.make_task().full_state
        assert cfg.normalize.gamma == cfg.hyperparams["gamma"]  # defaulted from the algo
        # the resolved config (train_config.yaml of a run) reads back equal
        assert TrainConfig.from_dict(yaml.safe_load(cfg.to_yaml())) == cfg
    ppo = load_train_config(path, algo="ppo")
    raw = yaml.safe_load(path.read_text())
    assert ppo.n_envs == raw["algos"]["ppo"]["n_envs"]
    assert ppo.policy_kwargs == raw["algos"]["ppo"]["policy_kwargs"]
    assert load_train_config(path, algo="sac").normalize.norm_reward is False
    # a residual policy sits on the tuned controller of configs/baselines/tuned.yaml
    if ppo.residual:
        from ride_env_agents.tuning import load_tuned

        tuned = load_tuned()[task]["controllers"][ppo.residual["family"]]["params"]
        assert ppo.residual["params"] == tuned


def test_ids_and_task_names_are_accepted():
    assert tiny(env="ride_env/CabDampers-v0").env == "CabDampers"
    assert T.default_config_path("ride_env/AllDampers-v0").name == "AllDampers.yaml"


def _err(tmp_path, raw, algo=None) -> str:
    path = write_yaml(tmp_path / "cfg.yaml", raw)
    with pytest.raises(ValueError) as exc:
        load_train_config(path, algo=algo)
    assert isinstance(exc.value, ConfigError)
    msg = str(exc.value)
    assert msg.startswith(str(path))  # names the file
    return msg


def test_config_rejects_unknown_keys_with_the_key_path(tmp_path):
    raw = yaml.safe_load((ROOT / "configs/train/SeatDamper.yaml").read_text())
    raw["algos"]["ppo"]["hyperparams"]["n_step"] = 128
    msg = _err(tmp_path, raw)
    assert "algos.ppo.hyperparams.n_step: unknown key" in msg
    assert "n_epochs" in msg and "Did you mean 'n_steps'?" in msg
    raw = yaml.safe_load((ROOT / "configs/train/SeatDamper.yaml").read_text())
    raw["normalise"] = {"norm_obs": True}
    assert "normalise: unknown key" in _err(tmp_path, raw)
    raw = yaml.safe_load((ROOT / "configs/train/SeatDamper.yaml").read_text())
    raw["env_kwargs"]["full_stat"] = True
    assert "Did you mean 'full_state'?" in _err(tmp_path, raw)
    # a SAC-only argument in the PPO section
    raw = yaml.safe_load((ROOT / "configs/train/SeatDamper.yaml").read_text())
    raw["algos"]["ppo"]["hyperparams"]["tau"] = 0.01
    assert "algos.ppo.hyperparams.tau: unknown key" in _err(tmp_path, raw)
    assert "algos: no section for 'td3'" in _err(tmp_path, {"env": "SeatDamper", "algos": {
        "ppo": {"n_envs": 2, "timesteps": 10}}}, algo="td3")


def test_config_rejects_bad_values_naming_path_value_and_rule(tmp_path):
    raw = yaml.safe_load((ROOT / "configs/train/SeatDamper.yaml").read_text())
    raw["algos"]["ppo"]["hyperparams"]["learning_rate"] = -0.001
    msg = _err(tmp_path, raw)
    assert "algos.ppo.hyperparams.learning_rate: -0.001 is not allowed; must be a number > 0" \
        in msg
    raw = yaml.safe_load((ROOT / "configs/train/SeatDamper.yaml").read_text())
    raw["algos"]["ppo"]["hyperparams"]["batch_size"] = 1000
    msg = _err(tmp_path, raw)
    assert "algos.ppo.hyperparams.batch_size: 1000 is not allowed; must divide the rollout " \
           "n_steps × n_envs = 1024 × 16 = 16384" in msg
    raw = yaml.safe_load((ROOT / "configs/train/SeatDamper.yaml").read_text())
    raw["algos"]["sac"]["policy_kwargs"]["activation_fn"] = "sigmoid"
    msg = _err(tmp_path, raw, algo="sac")
    assert "algos.sac.policy_kwargs.activation_fn: 'sigmoid' is not allowed; allowed: tanh" in msg
    raw = yaml.safe_load((ROOT / "configs/train/SeatDamper.yaml").read_text())
    raw["env_kwargs"]["episode_s"] = "long"
    assert "env_kwargs.episode_s: 'long' is not allowed; must be a number" in _err(tmp_path, raw)
    raw["env_kwargs"]["episode_s"] = 0.0  # the task's own check, under the key path
    assert "env_kwargs: episode_s must cover at least one control step" in _err(tmp_path, raw)
    raw = yaml.safe_load((ROOT / "configs/train/SeatDamper.yaml").read_text())
    raw["env"] = "SeatDampers"
    assert "env: 'SeatDampers' is not allowed; allowed: SeatDamper" in _err(tmp_path, raw)
    raw = yaml.safe_load((ROOT / "configs/train/SeatDamper.yaml").read_text())
    raw["normalize"]["gamma"] = 0.95
    assert "normalize.gamma: 0.95 is not allowed; the reward normaliser must discount like " \
           "the algorithm" in _err(tmp_path, raw)
    with pytest.raises(ConfigError, match=r"--algo: 'a2c' is not allowed; allowed: ppo, sac"):
        load_train_config(ROOT / "configs/train/SeatDamper.yaml", algo="a2c")
    # direct construction and dataclasses.replace validate too
    with pytest.raises(ConfigError, match=r"seed: .* must lie below the validation seeds"):
        tiny(seed=VALIDATION_SEED_BASE - 1)
    with pytest.raises(ConfigError, match=r"n_envs: 0 is not allowed; must be a whole number"):
        tiny(n_envs=0)


def test_learning_rate_schedules_and_action_noise():
    cfg = tiny(hyperparams={"n_steps": 64, "batch_size": 128, "learning_rate": "lin_1e-3"})
    hp, pk, device = T._sb3_kwargs(cfg, 1)
    assert isinstance(hp["learning_rate"], T.LinearDecay) and device == "cpu"
    assert hp["learning_rate"](1.0) == pytest.approx(1e-3) and hp["learning_rate"](0.0) == 0.0
    hp, pk, _ = T._sb3_kwargs(tiny("td3", policy_kwargs={"activation_fn": "relu"}), 4)
    import torch.nn as nn

    assert pk["activation_fn"] is nn.ReLU
    np.testing.assert_array_equal(hp["action_noise"]._sigma, np.full(4, 0.1))


# --------------------------------------------------------------------------- training


def _state(ckpt: Path) -> dict:
    return json.loads((ckpt / "state.json").read_text())


def test_ppo_trains_validates_checkpoints_and_resumes_to_a_larger_target(tmp_path, monkeypatch):
    cfg = tiny("ppo")
    out = T.train(cfg, tmp_path / "run", progress=False)
    for name in ("model.zip", "vecnormalize.pkl", "last_model.zip", "last_vecnormalize.pkl",
                 "best/model.zip", "best/vecnormalize.pkl", "best/metrics.json",
                 "evaluations.json", "train_config.yaml", "meta.json",
                 "policy.json", "policy.safetensors", "vecnormalize.json",
                 "best/policy.json", "best/policy.safetensors", "best/vecnormalize.json"):
        assert (out / name).is_file(), name
    # the pickle-free shipped files are the best model
    from ride_env_agents.policies import load_policy

    shipped = load_policy(out)
    best, vn, _ = T.load_run(out)
    x = np.random.default_rng(0).normal(size=(50, shipped.obs_dim)).astype(np.float32)
    np.testing.assert_array_equal(shipped.model.predict(shipped.vecnormalize.normalize_obs(x),
                                                        deterministic=True)[0],
                                  best.predict(vn.normalize_obs(x), deterministic=True)[0])
    assert list((out / "tensorboard").glob("PPO_1/events.out.tfevents.*"))
    ckpts = sorted(p.name for p in (out / "checkpoints").iterdir())
    assert ckpts == ["step_000000000512", "step_000000001024"]
    assert _state(out / "checkpoints" / ckpts[-1])["num_timesteps"] == 1024
    assert load_train_config(out / "train_config.yaml") == cfg
    meta = json.loads((out / "meta.json").read_text())
    assert meta["timesteps"] == 1024 and meta["resumed_from_steps"] is None
    assert meta["versions"]["stable_baselines3"] and meta["steps_per_s"] > 0
    assert "--config" in meta["command"] and meta["target_metric"] == "a_wz_m_s2"

    # resume to a larger target: the checkpoint is loaded, not a fresh model
    loads = []
    orig = T._algo_class

    def spy(algo):
        cls = orig(algo)

        class Spy(cls):  # type: ignore[misc, valid-type]
            @classmethod
            def load(klass, path, *a, **kw):
                model = cls.load(path, *a, **kw)
                loads.append((Path(path), model.num_timesteps))
                return model
        return Spy

    monkeypatch.setattr(T.sb3, "_algo_class", spy)  # the SB3 glue module
    T.train(cfg, out, timesteps=2048, resume=True, progress=False)
    assert loads == [(out / "checkpoints" / "step_000000001024" / "model.zip", 1024)]
    assert _state(out / "checkpoints" / "step_000000002048")["num_timesteps"] == 2048
    meta = json.loads((out / "meta.json").read_text())
    assert (meta["timesteps"], meta["resumed_from_steps"], meta["timesteps_this_run"]) == (
        2048, 1024, 1024)
    ev = json.loads((out / "evaluations.json").read_text())
    assert ev["steps"] == [512, 1024, 1536, 2048]  # the history before the resume is kept
    assert ev["seeds"] == [VALIDATION_SEED_BASE, VALIDATION_SEED_BASE + 2]
    best = int(np.argmin(ev["metrics"]["a_wz_m_s2"]))
    assert ev["best"]["steps"] == ev["steps"][best] == meta["validation"]["best"]["steps"]
    assert load_train_config(out / "train_config.yaml").timesteps == 2048

    # the shipped model is the best one; reloaded, it reproduces its validation metrics
    model, vn, rcfg = load_run(out)
    assert model.num_timesteps == ev["best"]["steps"] and rcfg.timesteps == 2048
    assert vn.training is False and vn.norm_reward is False
    again = evaluate_on_validation(model, vn, rcfg.make_task(), rcfg.eval.episodes)
    assert again["a_wz_m_s2"] == pytest.approx(ev["best"]["a_wz_m_s2"], rel=1e-9)
    last, lvn, _ = load_run(out, "last_model")
    assert last.num_timesteps == 2048 and lvn.obs_rms.count > 2048  # statistics of training

    # a different config cannot resume the run; a new run cannot overwrite it
    with pytest.raises(ConfigError, match=r"hyperparams.n_epochs: checkpoint 2, now 3"):
        T.train(tiny("ppo", hyperparams={"n_steps": 64, "batch_size": 128, "n_epochs": 3}),
                out, timesteps=4096, resume=True, progress=False)
    with pytest.raises(ValueError, match="already holds a training run"):
        T.train(cfg, out, progress=False)


def test_sac_interrupted_by_ctrl_c_resumes_with_its_replay_buffer(tmp_path, monkeypatch):
    cfg = tiny("sac")
    out = tmp_path / "sac"
    orig_eval = T._Run.evaluate

    def interrupt(self, model, steps):
        orig_eval(self, model, steps)
        raise KeyboardInterrupt

    monkeypatch.setattr(T._Run, "evaluate", interrupt)
    with pytest.raises(KeyboardInterrupt):
        T.train(cfg, out, progress=False)
    monkeypatch.undo()
    (ckpt,) = (out / "checkpoints").iterdir()
    state = _state(ckpt)
    assert state["reason"] == "interrupted" and state["num_timesteps"] == 512
    assert (ckpt / "replay_buffer.pkl").is_file() and not (out / "meta.json").exists()
    # a checkpoint killed while being written (no state.json) is ignored
    junk = out / "checkpoints" / "step_000000000768"
    junk.mkdir()
    (junk / "model.zip").write_bytes(b"partial")

    sizes = []
    orig_load = T._algo_class("sac").load_replay_buffer

    def spy(self, path, *a, **kw):
        orig_load(self, path, *a, **kw)
        sizes.append(self.replay_buffer.size())

    monkeypatch.setattr(T._algo_class("sac"), "load_replay_buffer", spy)
    T.train(cfg, out, resume=True, progress=False)
    # the buffer holds the transitions of the first 512 steps (256 per env; SB3 stores a
    # step's transition after the callback that was interrupted, so that one may be lost)
    assert len(sizes) == 1 and sizes[0] in (255, 256)
    meta = json.loads((out / "meta.json").read_text())
    assert (meta["timesteps"], meta["resumed_from_steps"]) == (1024, 512)
    assert _state(out / "checkpoints" / "step_000000001024")["num_timesteps"] == 1024
    # only the latest checkpoint keeps its replay buffer
    assert not (ckpt / "replay_buffer.pkl").exists()
    assert (out / "checkpoints" / "step_000000001024" / "replay_buffer.pkl").is_file()
    model, _, _ = load_run(out)
    a, _ = model.predict(np.zeros((5, model.observation_space.shape[0]), np.float32),
                         deterministic=True)
    assert a.shape == (5, 1) and np.all(np.abs(a) <= 1.0)


# --------------------------------------------------------------------------- CLI


def test_cli_train_end_to_end(tmp_path, monkeypatch, capsys, cli):
    main = cli
    raw = tiny("ppo", timesteps=512).to_dict()
    raw["eval"]["freq_steps"] = 0  # validation at the end only
    path = write_yaml(tmp_path / "tiny.yaml", raw)
    monkeypatch.chdir(tmp_path)
    argv = ["train", "--env", "ride_env/SeatDamper-v0", "--config", str(path), "--seed", "3",
            "--no-progress"]
    assert main(argv) == 0
    out = tmp_path / "results" / "train" / "SeatDamper_ppo_seed3"  # the default --out
    text = capsys.readouterr().out
    assert "trained ppo on ride_env/SeatDamper-v0: 512 steps" in text
    assert "results/train/SeatDamper_ppo_seed3/policy.json" in text
    cfg = load_train_config(out / "train_config.yaml")
    assert (cfg.seed, cfg.timesteps) == (3, 512)
    assert json.loads((out / "evaluations.json").read_text())["steps"] == [512]
    # again without --resume: refused; --resume with a larger --timesteps extends it
    assert main(argv) == 2
    assert "already holds a training run" in capsys.readouterr().err
    assert main([*argv, "--resume", "--timesteps", "640"]) == 0
    assert json.loads((out / "meta.json").read_text())["timesteps"] == 640
    assert json.loads((out / "evaluations.json").read_text())["steps"] == [512, 640]
    # bad input: one line on stderr, exit code 2
    assert main(["train", "--env", "CabDampers", "--config", str(path)]) == 2
    assert "does not match the config's env 'SeatDamper'" in capsys.readouterr().err
    raw["hyperparams"]["gae_lambda"] = 2.0
    write_yaml(path, raw)
    assert main(["train", "--config", str(path), "--out", "x"]) == 2
    err = capsys.readouterr().err
    assert "hyperparams.gae_lambda: 2.0 is not allowed; must be a number >= 0 and <= 1" in err
    assert main(["train"]) == 2 and "give --env" in capsys.readouterr().err


def test_other_commands_do_not_import_torch_or_the_training_code():
    code = ("import sys, tomllib; from importlib.metadata import EntryPoint; "
            "from ride_env.cli import build_parser; "
            "eps = tomllib.load(open('pyproject.toml', 'rb'))['project']['entry-points']"
            "['ride_env.commands']; "
            "p = build_parser([EntryPoint(k, v, 'ride_env.commands') for k, v in eps.items()]); "
            "assert {'train', 'benchmark'} <= set(p._subparsers._group_actions[0].choices); "
            "print(sorted(m for m in ('torch', 'stable_baselines3', 'ride_env_agents.train') "
            "if m in sys.modules))")
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                       cwd=ROOT)
    assert r.returncode == 0, r.stderr
    assert r.stdout.strip() == "[]"


# --------------------------------------------------------------------------- rl-zoo3


@pytest.mark.parametrize("algo", ALL_ALGOS)
def test_rl_zoo3_files_are_in_sync_and_valid_for_sb3(algo):
    from ride_env_agents.train.zoo import zoo_file

    # rl-zoo3's own names (rl_zoo3/utils.py ALGOS; hyperparams/<algo>.yml)
    name = {"ppo": "ppo", "sac": "sac", "td3": "td3", "tqc": "tqc", "recurrent_ppo": "ppo_lstm"}
    assert zoo_file(algo) == f"{name[algo]}.yml"
    text = (ROOT / "configs" / "rl_zoo3" / zoo_file(algo)).read_text()
    assert text == rl_zoo3_yaml(algo), "run: python scripts/export_rl_zoo3.py"
    assert f"--algo {name[algo]} " in text and f"rl_zoo3/{name[algo]}.yml" in text
    import torch.nn as nn
    from stable_baselines3.common.vec_env import VecNormalize

    zoo = yaml.safe_load(text)
    # the contrib algorithms: the tasks whose configs have their section (the leaderboard's)
    tasks = list(TASKS) if algo in ALGOS else ["SeatDamper", "AllDampers"]
    assert list(zoo) == [f"ride_env/{t}-v0" for t in tasks] == list(rl_zoo3_hyperparams(algo))
    cls = T._algo_class(algo)
    ctor = set(inspect.signature(cls.__init__).parameters)
    for env_id, entry in zoo.items():
        cfg = load_train_config(T.default_config_path(env_id), algo=algo)
        e = dict(entry)
        policy = "MlpLstmPolicy" if algo == "recurrent_ppo" else "MlpPolicy"
        assert (e.pop("n_envs"), e.pop("n_timesteps"), e.pop("policy")) == (
            cfg.n_envs, cfg.timesteps, policy)
        assert e.pop("env_kwargs") == cfg.env_kwargs
        assert cfg.env_kwargs["full_state"] is (algo != "recurrent_ppo")
        norm = eval(e.pop("normalize"))  # rl-zoo3 evaluates these strings
        assert set(norm) <= set(inspect.signature(VecNormalize.__init__).parameters)
        assert norm["gamma"] == e["gamma"]
        pk = eval(e.pop("policy_kwargs"), {"nn": nn})
        assert pk["net_arch"] == ([64, 64] if algo == "recurrent_ppo" else [128, 128])
        assert issubclass(pk["activation_fn"], nn.Module)
        # every policy kwarg is the policy class's own (rl-zoo3 passes them through)
        pol_args = set(inspect.signature(cls.policy_aliases[policy].__init__).parameters)
        assert set(pk) <= pol_args, set(pk) - pol_args
        if algo == "td3":
            assert (e.pop("noise_type"), e.pop("noise_std")) == ("normal", 0.1)
        if algo == "tqc":
            assert pk["n_quantiles"] == 25 and e["top_quantiles_to_drop_per_net"] == 2
        if algo == "recurrent_ppo":
            assert pk["lstm_hidden_size"] == 64 and pk["enable_critic_lstm"] is True
        assert set(e) <= ctor, set(e) - ctor  # the rest goes to the SB3 constructor
    assert not (ROOT / "configs" / "rl_zoo3" / "recurrent_ppo.yml").exists()


def test_export_script_check_mode():
    r = subprocess.run([sys.executable, str(ROOT / "scripts" / "export_rl_zoo3.py"), "--check"],
                       capture_output=True, text=True)
    assert r.returncode == 0, r.stderr


def test_residual_policy_trains_and_validates_like_the_benchmark(tmp_path):
    """A residual PPO run: the wrapper trains, the saved policy evaluates through
    ride_env_agents.policies exactly as the training's own validation did."""
    from ride_env.envs import make_task, validation_scenarios
    from ride_env_agents.evaluation import rollout
    from ride_env_agents.policies import policy_spec

    res = {"family": "clipped_lqr", "params": {"rho": 3.0}, "scale": 0.5}
    cfg = tiny(residual=res, timesteps=256, eval={"freq_steps": 256, "episodes": 2})
    out = T.train(cfg, tmp_path / "run", progress=False)
    saved = yaml.safe_load((out / "train_config.yaml").read_text())
    assert saved["residual"] == {"family": "clipped_lqr", "params": {"rho": 3.0},
                                 "scale": 0.5}
    best = json.loads((out / "best" / "metrics.json").read_text())
    task = cfg.make_task()
    r = rollout(make_task(task), policy_spec(out), validation_scenarios(2, task))
    assert best["a_wz_m_s2"] == pytest.approx(float(np.mean(r.metrics["a_wz_m_s2"])),
                                              rel=1e-6)
    with pytest.raises(ConfigError, match="residual"):
        tiny(residual={"family": "add"})


def test_the_progress_total_is_the_steps_sb3_really_makes(tmp_path):
    """PPO collects whole rollouts (2 envs × 64 steps here): asked for 300 it makes 384,
    and the progress bar's total says so (not 300)."""
    from ride_env_agents.train import planned_steps

    cfg = tiny("ppo", timesteps=300, eval={"freq_steps": 0, "episodes": 2})
    assert planned_steps(cfg) == 384
    assert planned_steps(cfg, start_steps=256) == 384 and planned_steps(cfg, 384) == 384
    T.train(cfg, tmp_path / "run", progress=False)
    assert json.loads((tmp_path / "run" / "evaluations.json").read_text())["steps"] == [384]
    assert planned_steps(tiny("sac", timesteps=301)) == 302  # whole steps of both envs


@pytest.mark.parametrize("algo", ["ppo", "sac", "td3"])
def test_the_checked_arguments_are_sb3s_own(algo):
    """Every hyperparameter and policy_kwargs key a training config may set is a parameter
    of SB3's own constructor (read from SB3 here), so the checks cannot drift from SB3;
    TD3's ``action_noise_std`` is ride-env's, turned into SB3's ``action_noise``."""
    import stable_baselines3 as sb3
    from stable_baselines3.common.policies import ActorCriticPolicy
    from stable_baselines3.sac.policies import SACPolicy
    from stable_baselines3.td3.policies import TD3Policy

    from ride_env_agents.train.checks import HYPERPARAMS, POLICY_KWARGS

    cls, policy = {"ppo": (sb3.PPO, ActorCriticPolicy), "sac": (sb3.SAC, SACPolicy),
                   "td3": (sb3.TD3, TD3Policy)}[algo]
    own = set(inspect.signature(cls.__init__).parameters)
    translated = {"action_noise_std": "action_noise"} if algo == "td3" else {}
    assert {translated.get(k, k) for k in HYPERPARAMS[algo]} <= own
    assert set(POLICY_KWARGS[algo]) <= set(inspect.signature(policy.__init__).parameters)


def test_validation_curves_report_the_normalised_score(tmp_path, monkeypatch):
    """With a ceiling cached for the validation episodes (``compute_oracle.py --split
    validation``), every validation record carries the normalised score; its references
    are the passive vehicle and the ceiling's replay on exactly those episodes."""
    import ride_env_agents.oracle as O
    from ride_env.envs import validation_scenarios
    from ride_env_agents.evaluation import normalised_score, rollout
    from ride_env_agents.tuning import make_spec

    cfg = tiny("ppo", timesteps=512)
    task = cfg.make_task()
    scen = validation_scenarios(cfg.eval.episodes, task)
    # any fixed command sequence serves as the cached ceiling: the LQR's own actions
    acts, _ = O.record_actions(task, make_spec("clipped_lqr", {"rho": 3.16, "q_stroke": 0.1}),
                               scen)
    tgt = task.target_metric
    oracle = rollout(task, O.replay_spec(acts), scen).metrics[tgt]
    passive = rollout(task, make_spec("passive"), scen).metrics[tgt]
    assert np.all(oracle < passive)
    O.save_oracle(task, scen, acts, {"replay": {"oracle": oracle.tolist(),
                                                "passive": passive.tolist()}},
                  cache_dir=tmp_path / "ceil")
    ref = O.ceiling_reference(task, scen, tmp_path / "ceil")
    np.testing.assert_allclose(ref["passive"], passive, rtol=1e-12)
    np.testing.assert_allclose(ref["oracle"], oracle, rtol=1e-12)
    assert O.ceiling_reference(task, validation_scenarios(2, task), tmp_path / "ceil") is None

    monkeypatch.setattr(O, "validation_cache_dir", lambda: tmp_path / "ceil")
    out = T.train(cfg, tmp_path / "run", progress=False)
    ev = json.loads((out / "evaluations.json").read_text())
    assert ev["score_reference"].endswith("SeatDamper.npz")
    score = ev["metrics"]["score"][-1]
    assert isinstance(score, float)
    model, vn, rcfg = load_run(out)
    again = evaluate_on_validation(model, vn, rcfg.make_task(), rcfg.eval.episodes,
                                   reference=ref)
    assert again["score"] == pytest.approx(ev["best"]["score"], rel=1e-9)
    # the score of a policy is the benchmark's: passive 0, the ceiling 100
    assert normalised_score(passive, ref["passive"], ref["oracle"])["mean"] == 0.0
    # a changed model is refused, not silently scored
    O.save_oracle(task, scen, acts, {"replay": {"oracle": (oracle * 1.01).tolist(),
                                                "passive": passive.tolist()}},
                  cache_dir=tmp_path / "bad")
    with pytest.raises(ValueError, match="does not replay"):
        O.ceiling_reference(task, scen, tmp_path / "bad")


def test_training_scores_against_the_shipped_validation_ceiling(tmp_path):
    """The shipped ceiling of the 30 validation episodes (``agents/oracle/validation``,
    ``compute_oracle.py --split validation``) is what a run with the shipped evaluation
    (SeatDamper's physics, ``eval.episodes`` 30) scores against: ``score_reference`` names
    it (not None) and the logged score is the per-episode score recomputed here from the
    passive and oracle values ``compute_oracle.py`` stored in its JSON."""
    from ride_env.envs import make_task, validation_scenarios
    from ride_env_agents.evaluation import rollout
    from ride_env_agents.oracle import validation_cache_dir
    from ride_env_agents.policies import policy_spec

    shipped = load_train_config(ROOT / "configs" / "train" / "SeatDamper.yaml")
    assert shipped.eval.episodes == 30
    cfg = tiny("ppo", timesteps=128, env_kwargs=shipped.env_kwargs,
               eval={"freq_steps": 0, "episodes": shipped.eval.episodes})
    out = T.train(cfg, tmp_path / "run", progress=False)
    ev = json.loads((out / "evaluations.json").read_text())
    npz = validation_cache_dir() / "SeatDamper.npz"
    assert ev["score_reference"] == str(npz)
    stored = json.loads(npz.with_suffix(".json").read_text())["replay"]
    p, o = np.asarray(stored["passive"]), np.asarray(stored["oracle"])
    assert p.shape == o.shape == (30,) and np.all(o < p)
    task = cfg.make_task()
    x = rollout(make_task(task), policy_spec(out), validation_scenarios(30, task)).metrics[
        task.target_metric]
    want = float(np.mean(100.0 * (p - x) / (p - o)))
    (score,) = ev["metrics"]["score"]
    assert np.isfinite(score) and score == pytest.approx(want, rel=1e-6, abs=1e-6)
