"""The envs through torchrl's own wrappers and checker (a real third-party client).

torchrl's ``GymEnv`` probes the constructor with ``frameskip`` and retries without it only
on Python's "unexpected keyword argument" TypeError; its ``GymWrapper`` of a Gymnasium
vector env needs the ``SAME_STEP`` or (preferred) ``DISABLED`` autoreset mode.
"""
from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest

import ride_env  # noqa: F401  (registers the ids)

torchrl_envs = pytest.importorskip("torchrl.envs")
from torchrl.envs.utils import check_env_specs  # noqa: E402

SHORT = {"episode_s": 0.05, "warmup_s": 0.2}  # 5 control steps


def test_torchrl_gymenv_passes_check_env_specs():
    env = torchrl_envs.GymEnv("ride_env/SeatDamper-v1", **SHORT)
    check_env_specs(env, seed=0)
    td = env.rollout(8, break_when_any_done=False)
    assert td["next", "observation"].shape == (8, env.observation_spec["observation"].shape[0])
    # the time limit of the task reaches torchrl as truncation after 5 steps
    assert td["next", "truncated"].squeeze(-1).nonzero().flatten().tolist()[0] == 4


def test_torchrl_wraps_the_native_vector_env_with_autoreset_disabled():
    venv = gym.make_vec("ride_env/AllDampers-v1", num_envs=3,
                        autoreset_mode=gym.vector.AutoresetMode.DISABLED, **SHORT)
    env = torchrl_envs.GymWrapper(venv)
    assert tuple(env.batch_size) == (3,)
    check_env_specs(env, seed=0)
    td = env.rollout(12, break_when_any_done=False)
    trunc = td["next", "truncated"].squeeze(-1).numpy()  # (members, steps)
    assert trunc.shape == (3, 12)
    for member in trunc:
        np.testing.assert_array_equal(np.flatnonzero(member), [4, 9])
    # torchrl resets ended members itself (reset_mask); the episodes go on
    assert np.isfinite(td["next", "observation"].numpy()).all()
