"""The pickle-free policy format (agents/policies.py): shipped policies load and are
deterministic, crafted pickles are never loaded, unknown classes and malformed files are
refused with clear messages, save -> load gives identical actions."""

from __future__ import annotations

import base64
import json
import pickle
import shutil
import zipfile

import numpy as np
import pytest

pytest.importorskip("stable_baselines3")
pytest.importorskip("safetensors")

from ride_env_agents.policies import (
    POLICY_FILES,
    imitation_policies,
    load_policy,
    policy_dirs,
    save_policy_files,
    shipped_policies,
)


class _Payload:
    """Unpickling this creates ``path`` (what a crafted file could do)."""

    def __init__(self, path):
        self.path = str(path)

    def __reduce__(self):
        return (open, (self.path, "w"))


def _obs(files, n=200, seed=0):
    rng = np.random.default_rng(seed)
    r = files.vecnormalize.obs_rms
    return (r.mean + np.sqrt(r.var) * rng.uniform(-3, 3, (n, r.mean.size))).astype(np.float32)


def _act(files, x):
    return files.model.predict(files.vecnormalize.normalize_obs(x), deterministic=True)[0]


def _crafted_pickles(folder, marker):
    """A vecnormalize.pkl and an SB3-like model.zip (its ``data`` entry with a
    cloudpickle-serialised member) whose loading would create ``marker``."""
    blob = pickle.dumps(_Payload(marker))
    (folder / "vecnormalize.pkl").write_bytes(blob)
    data = {"policy_class": {":type:": "<class 'type'>",
                             ":serialized:": base64.b64encode(blob).decode()}}
    with zipfile.ZipFile(folder / "model.zip", "w") as z:
        z.writestr("data", json.dumps(data))
        z.writestr("_stable_baselines3_version", "2.9.2")


def test_the_payload_is_live(tmp_path):
    # the crafted pickle really runs code when unpickled (so the tests below mean something)
    pickle.loads(pickle.dumps(_Payload(tmp_path / "ran")))
    assert (tmp_path / "ran").exists()


def test_shipped_policies_are_pickle_free_load_and_are_deterministic():
    dirs = {**shipped_policies(), **{f"imitation/{k}": v for k, v in
                                     imitation_policies().items()}}
    assert len(dirs) >= 7
    for name, d in dirs.items():
        assert not list(d.glob("*.pkl")) and not (d / "model.zip").exists(), name
        assert all((d / f).is_file() for f in POLICY_FILES), name
    files = load_policy(shipped_policies()["SeatDamper"])
    x = _obs(files)
    a = _act(files, x)
    np.testing.assert_array_equal(a, _act(load_policy(files.path), x))
    assert a.shape == (200, 1) and np.isfinite(a).all()
    force = load_policy(imitation_policies()["SeatDamper"])
    assert type(force.model).__name__ == "ForcePolicy"
    np.testing.assert_array_equal(_act(force, _obs(force)), _act(force, _obs(force)))


def test_a_folder_of_pickles_is_refused_without_running_them(tmp_path):
    marker = tmp_path / "PWNED"
    bad = tmp_path / "policies" / "SeatDamper"
    bad.mkdir(parents=True)
    _crafted_pickles(bad, marker)
    (bad / "train_config.yaml").write_text("algo: ppo\nenv: SeatDamper\n")
    assert policy_dirs(tmp_path / "policies") == {}  # not a policy directory
    with pytest.raises(ValueError, match=r"lacks policy\.json.*pickles, which are never loaded"):
        load_policy(bad)
    assert not marker.exists()


def test_pickles_beside_a_valid_policy_are_ignored(tmp_path):
    marker = tmp_path / "PWNED"
    d = tmp_path / "SeatDamper"
    shutil.copytree(shipped_policies()["SeatDamper"], d)
    _crafted_pickles(d, marker)
    files = load_policy(d)
    _act(files, _obs(files, 10))
    assert policy_dirs(tmp_path) == {"SeatDamper": d}
    assert not marker.exists()


def _edit(tmp_path, **changes):
    d = tmp_path / "p"
    shutil.copytree(shipped_policies()["SeatDamper"], d)
    meta = json.loads((d / "policy.json").read_text())
    for k, v in changes.items():
        if isinstance(v, dict) and isinstance(meta.get(k), dict):
            meta[k].update(v)
        else:
            meta[k] = v
    (d / "policy.json").write_text(json.dumps(meta))
    return d


def test_unknown_policy_class_and_malformed_files_are_refused(tmp_path):
    d = _edit(tmp_path, policy_class="builtins.EvilPolicy")
    with pytest.raises(ValueError, match=r"policy\.json: algo 'ppo' with policy_class "
                                         r"'builtins\.EvilPolicy' is not allowed; allowed: "
                                         r"ppo/MlpPolicy, ppo/ForcePolicy"):
        load_policy(d)
    shutil.rmtree(d)
    d = _edit(tmp_path, policy_kwargs={"activation_fn": "os.system"})
    with pytest.raises(ValueError, match=r"activation_fn 'os\.system' is not allowed; allowed: "
                                         r"Tanh"):
        _ = load_policy(d).model
    shutil.rmtree(d)
    d = _edit(tmp_path, policy_kwargs={"features_extractor_class": "NatureCNN"})
    with pytest.raises(ValueError, match="features_extractor_class 'NatureCNN' is not allowed"):
        _ = load_policy(d).model
    shutil.rmtree(d)
    d = _edit(tmp_path, policy_kwargs={"net_arch": [64]})
    with pytest.raises(ValueError, match=r"policy\.safetensors: the tensors do not fit"):
        _ = load_policy(d).model
    (d / "policy.safetensors").write_bytes(b"\x80\x04garbage")
    with pytest.raises(ValueError, match=r"policy\.safetensors: not a safetensors file"):
        _ = load_policy(d).model
    (d / "vecnormalize.json").write_text('{"norm_obs": true')
    with pytest.raises(ValueError, match=r"vecnormalize\.json: not valid JSON"):
        load_policy(d)
    (d / "policy.json").write_text('{"format": NaN}')
    with pytest.raises(ValueError, match=r"policy\.json: not valid JSON"):
        load_policy(d)


def test_save_load_round_trip_gives_identical_actions(tmp_path):
    import torch
    from stable_baselines3 import PPO
    from stable_baselines3.common.vec_env import VecNormalize

    from ride_env.envs.sb3 import RideSB3VecEnv
    from ride_env_agents.residual import ResidualVecEnv

    torch.set_num_threads(1)
    res = {"family": "clipped_lqr", "params": {"rho": 10.0}, "scale": 0.5}
    venv = VecNormalize(ResidualVecEnv(RideSB3VecEnv(2, "SeatDamper", seed=0, full_state=True,
                                                     episode_s=0.5, warmup_s=0.5), res))
    venv.reset()
    for _ in range(3):
        venv.step(np.zeros((2, 1), dtype=np.float32))
    venv.training = False
    model = PPO("MlpPolicy", venv, n_steps=16, batch_size=16, seed=0, device="cpu",
                policy_kwargs={"net_arch": [32, 16], "activation_fn": torch.nn.ReLU})
    save_policy_files(tmp_path / "p", model.policy, venv, algo="ppo",
                      env_kwargs={"full_state": True}, residual=res)
    files = load_policy(tmp_path / "p")
    assert files.residual == res and files.env_kwargs == {"full_state": True}
    x = np.random.default_rng(1).normal(size=(300, files.obs_dim)).astype(np.float32)
    ref, _ = model.predict(venv.normalize_obs(x), deterministic=True)
    np.testing.assert_array_equal(_act(files, x), ref)
    np.testing.assert_array_equal(files.vecnormalize.normalize_obs(x), venv.normalize_obs(x))
    # and the ForcePolicy: a shipped imitation policy saved again is the same policy
    force = load_policy(imitation_policies()["SeatDamper"])
    save_policy_files(tmp_path / "f", force.model, force.vecnormalize, algo="ppo",
                      env_kwargs=force.env_kwargs, residual=force.residual)
    again = load_policy(tmp_path / "f")
    x = _obs(force)
    np.testing.assert_array_equal(_act(again, x), _act(force, x))
    for f in POLICY_FILES[1:]:
        assert (tmp_path / "f" / f).read_bytes() == (force.path / f).read_bytes(), f


# --------------------------------------------------------------------------- sb3-contrib

_TINY_ENV = {"episode_s": 1.0, "warmup_s": 0.5}  # 100 control steps


@pytest.fixture(scope="module")
def contrib_runs(tmp_path_factory):
    """A tiny TQC (full state) and a tiny RecurrentPPO (sensors, 2 LSTM layers) trained by
    ``ride_env_agents.train.train`` for a few hundred steps: {algo: run folder}."""
    pytest.importorskip("sb3_contrib")
    from ride_env_agents.train import TrainConfig, train

    tmp = tmp_path_factory.mktemp("contrib")
    common = dict(env="SeatDamper", n_envs=2, seed=0, eval={"freq_steps": 10**6, "episodes": 2},
                  checkpoint_freq_steps=10**6)
    tqc = TrainConfig(algo="tqc", timesteps=400, env_kwargs={**_TINY_ENV, "full_state": True},
                      policy_kwargs={"net_arch": [16, 16], "n_quantiles": 5, "n_critics": 2},
                      hyperparams={"learning_starts": 100, "buffer_size": 2000,
                                   "batch_size": 32}, **common)
    rppo = TrainConfig(algo="recurrent_ppo", timesteps=256, policy="MlpLstmPolicy",
                       env_kwargs={**_TINY_ENV, "full_state": False, "observation_version": 1},
                       policy_kwargs={"net_arch": [16], "lstm_hidden_size": 8,
                                      "n_lstm_layers": 2},
                       hyperparams={"n_steps": 64, "batch_size": 64, "n_epochs": 2}, **common)
    return {c.algo: train(c, tmp / c.algo, progress=False) for c in (tqc, rppo)}


def _batch(run, n):
    """A RideBatch of the run's task with ``n`` validation episodes reset; (core, rngs, obs)."""
    from ride_env.envs import validation_scenarios
    from ride_env.envs.core import RideBatch
    from ride_env_agents.train import load_train_config

    task = load_train_config(run / "train_config.yaml").make_task()
    scen = validation_scenarios(n, task)
    core = RideBatch(task, n)
    rngs = [np.random.default_rng(s) for s, _ in scen]
    return core, rngs, core.reset(list(range(n)), rngs, [o for _, o in scen])


def test_tqc_policy_files_act_like_sb3s_own_predict(contrib_runs):
    from sb3_contrib import TQC

    from ride_env_agents.policies import LearnedPolicy
    from ride_env_agents.train import load_run

    run = contrib_runs["tqc"]
    files = load_policy(run)
    assert (files.algo, files.meta["policy_class"]) == ("tqc", "MlpPolicy")
    assert files.meta["policy_kwargs"]["n_quantiles"] == 5
    assert not list(run.glob("policy*.pkl"))
    model, vn, _ = load_run(run)  # SB3's own zip and pickle (the reference)
    assert isinstance(model, TQC)
    x = _obs(files, 300)
    ref, _ = model.predict(vn.normalize_obs(x), deterministic=True)
    np.testing.assert_array_equal(_act(files, x), ref)
    assert np.ptp(ref) > 1e-3  # not a constant policy
    # through a whole episode of a batch, as the evaluation runs it
    core, rngs, obs = _batch(run, 3)
    pol = LearnedPolicy(files, core)
    pol.reset()
    for _ in range(core.task.episode_steps):
        a = pol(obs, core.load_index)
        ref, _ = model.predict(vn.normalize_obs(obs), deterministic=True)
        np.testing.assert_array_equal(a, np.clip(ref, -1, 1))
        obs, *_ = core.step(a, rngs)


def test_recurrent_policy_files_carry_the_lstm_state_per_member(contrib_runs):
    from sb3_contrib import RecurrentPPO

    from ride_env_agents.policies import LearnedPolicy
    from ride_env_agents.train import load_run

    run = contrib_runs["recurrent_ppo"]
    files = load_policy(run)
    assert (files.algo, files.meta["policy_class"]) == ("recurrent_ppo", "MlpLstmPolicy")
    kw = files.meta["policy_kwargs"]
    assert (kw["lstm_hidden_size"], kw["n_lstm_layers"], kw["enable_critic_lstm"]) == (8, 2, True)
    assert files.tensor_shapes["lstm_actor.weight_hh_l1"] == [32, 8]
    model, vn, _ = load_run(run)
    assert isinstance(model, RecurrentPPO)
    n = 3
    core, rngs, obs = _batch(run, n)
    pol = LearnedPolicy(files, core)
    pol.reset()
    # members restart their episodes at different steps (reset by mask)
    restarts = {30: [False, True, False], 55: [True, False, True], 56: [False, True, False]}
    state, start = None, np.ones(n, dtype=bool)
    changed = 0
    for k in range(core.task.episode_steps):
        if k in restarts:
            pol.reset(restarts[k])
            start = start | np.array(restarts[k])
        a = pol(obs, core.load_index)
        # sb3-contrib's own loop: state and episode_start carried by hand, from the zip
        ref, state = model.predict(vn.normalize_obs(obs), state=state, episode_start=start,
                                   deterministic=True)
        start = np.zeros(n, dtype=bool)
        np.testing.assert_array_equal(a, np.clip(ref, -1, 1), err_msg=f"step {k}")
        # without the restart the member's action would differ: the memory matters
        if k in restarts:
            fresh, _ = model.predict(vn.normalize_obs(obs), state=state, deterministic=True)
            changed += int(not np.allclose(fresh, ref))
        obs, *_ = core.step(a, rngs)
    assert changed >= 1
    # a full reset starts every member over: the first actions come back
    core2, _, obs2 = _batch(run, n)
    pol.reset()
    first = pol(obs2, core2.load_index)
    pol2 = LearnedPolicy(load_policy(run), core2)
    pol2.reset()
    np.testing.assert_array_equal(first, pol2(obs2, core2.load_index))
    with pytest.raises(ValueError, match="reset mask must have 3 entries, got 2"):
        pol.reset([True, False])


@pytest.mark.parametrize("change, match", [
    ({"lstm_hidden_size": 100_000}, r"lstm_hidden_size must be a whole number from 1 to 8192, "
                                    r"got 100000"),
    ({"lstm_hidden_size": "8"}, r"lstm_hidden_size must be a whole number"),
    ({"n_lstm_layers": 1000}, r"n_lstm_layers must be a whole number from 1 to 8, got 1000"),
    ({"lstm_hidden_size": 4096, "n_lstm_layers": 8},
     r"with an LSTM of 8 x 4096 declares about 2,01\d,\d{3},\d{3} parameters; at most "
     r"10,000,000"),
    ({"shared_lstm": True}, r"shared_lstm and enable_critic_lstm cannot both be true"),
    ({"enable_critic_lstm": "yes"}, r"enable_critic_lstm must be true or false"),
    ({"lstm_kwargs": {"proj_size": 4}}, r"lstm_kwargs .* is not allowed"),
    ({"lstm_hidden_size": 16}, r"policy\.safetensors: the tensors do not fit the architecture "
                               r"of policy\.json: \S+ has shape \[16, 8\], the architecture "
                               r"needs \[16, 16\]"),
    ({"n_lstm_layers": 3}, r"policy\.safetensors: the tensors do not fit.*_l2 is missing"),
])
def test_a_malformed_or_oversized_lstm_declaration_is_refused(contrib_runs, tmp_path, change,
                                                             match):
    d = tmp_path / "p"
    d.mkdir()
    for f in POLICY_FILES:
        shutil.copy(contrib_runs["recurrent_ppo"] / f, d / f)
    meta = json.loads((d / "policy.json").read_text())
    meta["policy_kwargs"].update(change)
    (d / "policy.json").write_text(json.dumps(meta))
    with pytest.raises(ValueError, match=match) as e:
        load_policy(d)
    assert str(d) in str(e.value)  # names the file


def test_an_oversized_tqc_declaration_is_refused(contrib_runs, tmp_path):
    d = tmp_path / "p"
    shutil.copytree(contrib_runs["tqc"], d, ignore=shutil.ignore_patterns("checkpoints"))
    meta = json.loads((d / "policy.json").read_text())
    meta["policy_kwargs"]["n_quantiles"] = 10**6
    (d / "policy.json").write_text(json.dumps(meta))
    with pytest.raises(ValueError, match=rf"{d / 'policy.json'}: policy_kwargs n_quantiles must "
                                         r"be a whole number from 1 to 1000"):
        load_policy(d)
    meta["policy_kwargs"]["n_quantiles"] = 900
    meta["policy_kwargs"]["net_arch"] = [2048, 2048]
    (d / "policy.json").write_text(json.dumps(meta))
    with pytest.raises(ValueError, match=r"with 2 critics of 900 quantiles declares about"):
        load_policy(d)


def test_convert_script_converts_trusted_contrib_runs(contrib_runs, tmp_path, capsys):
    import importlib.util
    from pathlib import Path

    root = Path(__file__).parents[1]
    spec = importlib.util.spec_from_file_location("convert_policy",
                                                  root / "scripts" / "convert_policy.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    dirs = []
    for algo, run in contrib_runs.items():
        d = tmp_path / algo
        d.mkdir()
        for f in ("model.zip", "vecnormalize.pkl", "train_config.yaml"):
            shutil.copy(run / f, d / f)
        dirs.append(d)
    assert mod.main([str(d) for d in dirs] + ["--episodes", "2", "--episode-s", "1.0"]) == 0
    out = capsys.readouterr().out
    assert out.count("-> OK") == 2 and "actions identical True" in out
    for algo, d in zip(contrib_runs, dirs, strict=True):
        assert load_policy(d).algo == algo
        # the converted files are those ride-env train wrote itself (the same weights)
        assert (d / "policy.safetensors").read_bytes() == (
            contrib_runs[algo] / "policy.safetensors").read_bytes()


@pytest.mark.parametrize("algo", ["tqc", "recurrent_ppo"])
def test_the_declared_parameter_count_is_the_networks_own(contrib_runs, algo, monkeypatch):
    """The closed-form count of declared_shapes is exact: the limit set to the built
    network's own parameter count passes, one less is refused."""
    import ride_env_agents.policies as P

    files = load_policy(contrib_runs[algo])
    n = sum(t.numel() for t in files.model.state_dict().values())
    args = (algo, files.meta["policy_kwargs"], files.obs_dim, files.act_dim)
    monkeypatch.setattr(P, "MAX_POLICY_PARAMETERS", n)
    P.declared_shapes(*args)
    monkeypatch.setattr(P, "MAX_POLICY_PARAMETERS", n - 1)
    with pytest.raises(ValueError, match=f"declares about {n:,} parameters"):
        P.declared_shapes(*args)
