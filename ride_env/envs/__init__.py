"""Gymnasium environments for semi-active damping (registered on ``import ride_env``).

* :class:`RideEnv`: one environment (a batch of one of the shared core);
* :class:`RideVectorEnv`: the native Gymnasium ``VectorEnv`` (``gym.make_vec``);
* ``ride_env.envs.sb3.RideSB3VecEnv``: the native Stable-Baselines3 ``VecEnv``
  (imported on use, it needs stable-baselines3);
* :class:`RideTask`, :data:`TASKS`: the presets; :func:`evaluation_scenarios`: held-out
  evaluation episodes.
"""

from ride_env.envs.core import (
    EVAL_SEED_BASE,
    VALIDATION_SEED_BASE,
    RideBatch,
    evaluation_scenarios,
    observation_table,
    validation_scenarios,
)
from ride_env.envs.gym_env import RideEnv, RideVectorEnv
from ride_env.envs.tasks import DEFAULT_DAMPERS, TASKS, DamperSpec, RideTask, make_task

__all__ = [
    "DEFAULT_DAMPERS",
    "EVAL_SEED_BASE",
    "TASKS",
    "VALIDATION_SEED_BASE",
    "DamperSpec",
    "RideBatch",
    "RideEnv",
    "RideTask",
    "RideVectorEnv",
    "evaluation_scenarios",
    "make_task",
    "observation_table",
    "register_envs",
    "validation_scenarios",
]

#: Registered ids, one per task: ``ride_env/<task>-v0``.
ENV_IDS = tuple(f"ride_env/{name}-v0" for name in TASKS)


def register_envs() -> None:
    """Register every task with Gymnasium (idempotent)."""
    import gymnasium as gym

    for name in TASKS:
        env_id = f"ride_env/{name}-v0"
        if env_id in gym.registry:
            continue
        gym.register(id=env_id, entry_point="ride_env.envs.gym_env:RideEnv",
                     vector_entry_point="ride_env.envs.gym_env:RideVectorEnv",
                     kwargs={"task": name}, disable_env_checker=False)
