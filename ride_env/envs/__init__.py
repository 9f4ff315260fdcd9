"""Gymnasium environments for semi-active damping (registered on ``import ride_env``).

* :class:`RideEnv`: one environment (a batch of one of the shared core);
* :class:`RideVectorEnv`: the native Gymnasium ``VectorEnv`` (``gym.make_vec``);
* ``ride_env.envs.sb3.RideSB3VecEnv``: the native Stable-Baselines3 ``VecEnv``
  (imported on use, it needs stable-baselines3);
* :class:`RideTask`, :data:`TASKS`: the presets;
* :mod:`ride_env.envs.scenarios`: the training / validation / held-out seed ranges
  (:data:`TRAINING_SEED_BASE`, :data:`VALIDATION_SEED_BASE`, :data:`EVAL_SEED_BASE`,
  :data:`HELD_OUT_SET_STRIDE`, :func:`seed_split`) and their episode lists
  (:func:`training_scenarios`, :func:`validation_scenarios`, :func:`evaluation_scenarios`,
  and the out-of-distribution :func:`ood_scenarios`).
"""

from ride_env.envs.core import STROKE_COST_LIMIT, RideBatch, observation_table
from ride_env.envs.gym_env import RideEnv, RideVectorEnv
from ride_env.envs.scenarios import (
    EVAL_SEED_BASE,
    HELD_OUT_SET_STRIDE,
    OOD_SEED_BASE,
    TRAINING_SEED_BASE,
    VALIDATION_SEED_BASE,
    evaluation_scenarios,
    ood_scenarios,
    seed_split,
    training_scenarios,
    validation_scenarios,
)
from ride_env.envs.tasks import DEFAULT_DAMPERS, TASKS, DamperSpec, RideTask, make_task

__all__ = [
    "DEFAULT_DAMPERS",
    "EVAL_SEED_BASE",
    "HELD_OUT_SET_STRIDE",
    "OOD_SEED_BASE",
    "STROKE_COST_LIMIT",
    "TASKS",
    "TRAINING_SEED_BASE",
    "VALIDATION_SEED_BASE",
    "DamperSpec",
    "RideBatch",
    "RideEnv",
    "RideTask",
    "RideVectorEnv",
    "evaluation_scenarios",
    "make_task",
    "observation_table",
    "ood_scenarios",
    "register_envs",
    "seed_split",
    "training_scenarios",
    "validation_scenarios",
]

#: Registered ids: ``ride_env/<task>-v0`` for every task and ``ride_env/<task>-v1``
#: (observation version 1, Markov observations; same dynamics and reward) for the tasks
#: whose preset has version 0 (the preview tasks have version-1 observations at -v0).
ENV_IDS = tuple(f"ride_env/{name}-v{v}" for v in (0, 1) for name, t in TASKS.items()
                if v == 0 or t.observation_version == 0)


def register_envs() -> None:
    """Register every task with Gymnasium (idempotent)."""
    import gymnasium as gym

    for version in (0, 1):
        for name, task in TASKS.items():
            env_id = f"ride_env/{name}-v{version}"
            if env_id in gym.registry or (version and task.observation_version):
                continue
            # registered_task: so that a contradicting task= argument is refused
            kwargs: dict[str, object] = {"task": name, "registered_task": name}
            if version:
                kwargs["observation_version"] = version
            # max_episode_steps: the env truncates itself after task.episode_steps (2000 at
            # the defaults); registering the same number sets spec.max_episode_steps (for
            # TimeAwareObservation and other clients) and gym.make's TimeLimit agrees
            gym.register(id=env_id, entry_point="ride_env.envs.gym_env:RideEnv",
                         vector_entry_point="ride_env.envs.gym_env:RideVectorEnv",
                         kwargs=kwargs, disable_env_checker=False,
                         max_episode_steps=task.episode_steps)
