"""Stable-Baselines3 glue: the algorithm classes and constructor arguments of a config,
the VecNormalize wrapping, validation of a model on the validation roads and the
loading of a finished run (part of :mod:`ride_env_agents.train`; torch and SB3 are imported
only inside the functions).
"""

from __future__ import annotations

import io
import pickle
from collections.abc import Mapping
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from ride_env.envs.core import RideBatch
from ride_env.envs.scenarios import validation_scenarios
from ride_env.envs.tasks import RideTask
from ride_env.metrics import REWARD
from ride_env_agents.policies import ModelPolicy
from ride_env_agents.train.checks import ACTIVATIONS, CONTRIB_ALGOS, METRICS
from ride_env_agents.train.config import TrainConfig, load_train_config

if TYPE_CHECKING:
    from stable_baselines3.common.base_class import BaseAlgorithm
    from stable_baselines3.common.vec_env import VecNormalize

    from ride_env_agents.constrained import StrokeConstraint


class LinearDecay:
    """A learning-rate (or clip-range) schedule: ``value`` × progress remaining (1 -> 0)."""

    def __init__(self, value: float) -> None:
        self.value = float(value)

    def __call__(self, progress_remaining: float) -> float:
        return self.value * float(progress_remaining)

    def __repr__(self) -> str:
        return f"LinearDecay({self.value!r})"


def _algo_class(algo: str) -> type[BaseAlgorithm]:
    """The algorithm class of ``algo`` (``tqc`` and ``recurrent_ppo`` from sb3-contrib)."""
    if algo in CONTRIB_ALGOS:
        try:
            from sb3_contrib import TQC, RecurrentPPO
        except ImportError:
            raise ImportError(f"algo {algo!r} needs sb3-contrib (pip install "
                              "'ride_env[train]', which pins it to the locked "
                              "stable-baselines3)") from None
        return {"tqc": TQC, "recurrent_ppo": RecurrentPPO}[algo]
    from stable_baselines3 import PPO, SAC, TD3

    return {"ppo": PPO, "sac": SAC, "td3": TD3}[algo]


def is_recurrent(model: Any) -> bool:
    """Whether an SB3 model (or policy) has a recurrent (LSTM) policy."""
    policy = getattr(model, "policy", model)
    return hasattr(policy, "lstm_actor")


class RecurrentModelPolicy(ModelPolicy):
    """A recurrent SB3 model (RecurrentPPO) as a batched controller: a
    :class:`ride_env_agents.policies.ModelPolicy` (deterministic actions on observations
    normalised by frozen VecNormalize statistics), which carries the LSTM states per member
    with ``episode_start`` true on a member's first step after ``reset`` — the same action
    path as a loaded policy directory of the model."""

    def __init__(self, model: Any, vecnormalize: Any = None) -> None:
        super().__init__(model, vecnormalize)
        if not self.recurrent:
            raise ValueError(f"{type(model).__name__} is not a recurrent model")


def _sb3_kwargs(cfg: TrainConfig, n_act: int) -> tuple[dict[str, Any], dict[str, Any], str]:
    """(algorithm kwargs, policy kwargs, device) of a config."""
    import torch.nn as nn

    hp = dict(cfg.hyperparams)
    device = hp.pop("device", "cpu")
    for key in ("learning_rate", "clip_range"):
        if isinstance(hp.get(key), str):
            hp[key] = LinearDecay(float(hp[key][4:]))
    std = hp.pop("action_noise_std", None)
    if std is not None:
        from stable_baselines3.common.noise import NormalActionNoise

        hp["action_noise"] = NormalActionNoise(mean=np.zeros(n_act), sigma=std * np.ones(n_act))
    pk = {k: (dict(v) if isinstance(v, Mapping) else v) for k, v in cfg.policy_kwargs.items()}
    if "activation_fn" in pk:
        pk["activation_fn"] = getattr(nn, ACTIVATIONS[pk["activation_fn"]])
    return hp, pk, device


def _build_model_policy(core: RideBatch, model: Any, vecnorm: Any,
                        residual: Mapping[str, Any] | None) -> Any:
    from ride_env_agents.policies import ModelPolicy

    res = None
    if residual:
        from ride_env_agents.residual import ResidualAction

        res = ResidualAction(core, residual)
    return ModelPolicy(model, vecnorm, res)


def evaluate_on_validation(model: Any, vecnorm: VecNormalize | None, task: RideTask,
                           episodes: int, residual: Mapping[str, Any] | None = None,
                           reference: Mapping[str, Any] | None = None
                           ) -> dict[str, float]:
    """Mean ISO 2631-1 metrics (m/s²) and return of ``episodes`` validation episodes.

    The episodes are :func:`~ride_env.envs.validation_scenarios` (seeds from
    ``VALIDATION_SEED_BASE``), run in one batch by :func:`ride_env_agents.evaluation.rollout` with
    the deterministic policy (:class:`ride_env_agents.policies.ModelPolicy`: observations
    normalised by ``vecnorm``'s statistics, not updated; with ``residual``, a correction
    of that base law; a recurrent model: :class:`RecurrentModelPolicy`; sensor noise off),
    so training validates as the benchmark evaluates.
    Returns
    ``{metric: mean}`` for :data:`METRICS` and ``return`` (mean undiscounted episode return,
    unnormalised), ``target`` (the mean of ``task.target_metric``) and ``exceedance`` (the
    largest mean fraction of physics samples a damper spends beyond its usable stroke);
    with ``reference`` (:func:`ride_env_agents.oracle.ceiling_reference` of these episodes)
    also ``score``, the mean normalised score (0 passive, 100 the clairvoyant ceiling).
    """
    from ride_env_agents.evaluation import ControllerSpec, rollout

    if is_recurrent(model):
        if residual:
            raise ValueError("a recurrent policy cannot be a residual (no residual wrapper "
                             "carries its LSTM state)")

        def build(core: RideBatch) -> Any:
            return RecurrentModelPolicy(model, vecnorm)
    else:
        def build(core: RideBatch) -> Any:
            return _build_model_policy(core, model, vecnorm, residual)

    spec = ControllerSpec("validation", build, full_state=task.full_state, kind="learned",
                          observation_version=task.observation_version)
    r = rollout(task, spec, validation_scenarios(episodes, task))
    out = {k: float(np.mean(r.metrics[k])) for k in METRICS}
    out["exceedance"] = max(float(np.mean(r.metrics[f"{e}_exceedance"])) for e in r.elements)
    out["return"] = float(np.mean(r.metrics[REWARD.key]) * task.episode_steps)
    out["target"] = out[task.target_metric]
    if reference is not None:
        from ride_env_agents.evaluation import normalised_score

        sc = normalised_score(r.metrics[task.target_metric], reference["passive"],
                              reference["oracle"])
        if sc is not None:
            out["score"] = sc["mean"]
    return out


def _model_bytes(model: Any) -> bytes:
    buf = io.BytesIO()
    model.save(buf)
    return buf.getvalue()


def _load_vecnormalize(path: Path, venv: Any) -> VecNormalize:
    vn = pickle.loads(path.read_bytes())
    vn.set_venv(venv)
    return vn


def _wrap(venv: Any, cfg: TrainConfig, constraint: StrokeConstraint | None = None) -> Any:
    """The training env of a config: the batched env, inside the residual wrapper if any,
    inside the stroke-cost wrapper if ``constraint`` (training only; VecNormalize goes
    around the result, so its reward normaliser sees the shaped reward while the cost is
    computed from the raw physics)."""
    if cfg.residual:
        from ride_env_agents.residual import ResidualVecEnv

        venv = ResidualVecEnv(venv, cfg.residual)
    if constraint is not None:
        from ride_env_agents.constrained import StrokeCostVecEnv

        venv = StrokeCostVecEnv(venv, constraint)
    return venv


def load_run(run_dir: str | Path, which: str = "model", n_envs: int = 1
             ) -> tuple[BaseAlgorithm, VecNormalize, TrainConfig]:
    """Reload a trained run: ``(model, vecnormalize, config)``.

    ``which``: ``model`` (the shipped best validation model), ``last_model`` (the end of
    training) or ``best/model``. The VecNormalize wraps a fresh ``RideSB3VecEnv`` of
    ``n_envs`` and is set for evaluation (``training=False``, ``norm_reward=False``).
    It unpickles the run's SB3 zip and VecNormalize pickle: trusted files only (a policy
    from elsewhere: :func:`ride_env_agents.policies.load_policy`, which unpickles nothing).
    """
    from ride_env.envs.sb3 import RideSB3VecEnv

    run = Path(run_dir)
    cfg = load_train_config(run / "train_config.yaml")
    stem = {"model": "vecnormalize", "last_model": "last_vecnormalize",
            "best/model": "best/vecnormalize"}
    if which not in stem:
        raise ValueError(f"which={which!r} is not allowed; allowed: {', '.join(stem)}")
    venv = _wrap(RideSB3VecEnv(n_envs, cfg.make_task()), cfg)
    vn = _load_vecnormalize(run / f"{stem[which]}.pkl", venv)
    vn.training = False
    vn.norm_reward = False
    model = _algo_class(cfg.algo).load(run / f"{which}.zip", env=vn, device="cpu")
    return model, vn, cfg
