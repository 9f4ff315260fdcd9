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
